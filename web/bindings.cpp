// embind bindings of casevac::Session for the web page: mechanical conversions only (errors to
// strings, states to plain JS objects). The page runs this module in a Web Worker.
#include <emscripten/bind.h>
#include <emscripten/val.h>

#include "casevac/session.h"

namespace {

using emscripten::val;

val cell_value(const casevac::Grid& grid, int index) {
  const casevac::Cell cell = grid.cell(index);
  val pair = val::array();
  pair.call<void>("push", cell.row);
  pair.call<void>("push", cell.col);
  return pair;
}

class WebSession {
 public:
  /// "" on success, else the validator's message.
  std::string load(const std::string& scenario_json) {
    auto loaded = session_.load(scenario_json);
    return loaded ? "" : loaded.error().message;
  }

  /// The scenario as JSON (territories as explicit cells); "" when none is loaded.
  std::string scenario_json() const {
    return session_.loaded() ? casevac::scenario_to_json(session_.scenario().spec()) : "";
  }

  void reset(double seed) { session_.reset(static_cast<uint64_t>(seed)); }

  /// Plays action 0-3 (up, right, down, left) or, for -1, the optimal move. "" or the error.
  std::string step(int action) {
    if (action < -1 || action > 3) return "action: must be -1 (optimal) or 0-3";
    std::optional<casevac::Action> chosen;
    if (action >= 0) chosen = static_cast<casevac::Action>(action);
    auto result = session_.step(chosen);
    return result ? "" : result.error().message;
  }

  val snapshot() const {
    val out = val::object();
    if (!session_.loaded()) return out;
    const casevac::Scenario& scenario = session_.scenario();
    const casevac::State& state = session_.state();
    out.set("size", scenario.size());
    out.set("t", state.t);
    out.set("score", state.score);
    out.set("status", std::string(casevac::status_name(state.status)));
    out.set("agent", cell_value(scenario.grid(), state.agent));
    val adversaries = val::array();
    for (int k = 0; k < scenario.adversary_count(); ++k) {
      adversaries.call<void>("push", cell_value(scenario.grid(), state.adversaries[k]));
    }
    out.set("adversaries", adversaries);
    val collected = val::array();
    for (int r = 0; r < scenario.reward_count(); ++r) {
      collected.call<void>("push", bool((state.collected >> r) & 1));
    }
    out.set("collected", collected);
    out.set("seed", static_cast<double>(session_.seed()));
    return out;
  }

  /// {expected_return, success_probability, states} or {error}.
  val optimum() {
    val out = val::object();
    auto optimum = session_.optimum();
    if (!optimum) {
      out.set("error", optimum.error().message);
      return out;
    }
    out.set("expected_return", optimum->expected_return);
    out.set("success_probability", optimum->success_probability);
    out.set("states", optimum->states);
    return out;
  }

 private:
  casevac::Session session_;
};

}  // namespace

EMSCRIPTEN_BINDINGS(casevac) {
  emscripten::class_<WebSession>("Session")
      .constructor<>()
      .function("load", &WebSession::load)
      .function("scenarioJson", &WebSession::scenario_json)
      .function("reset", &WebSession::reset)
      .function("step", &WebSession::step)
      .function("snapshot", &WebSession::snapshot)
      .function("optimum", &WebSession::optimum);
}
