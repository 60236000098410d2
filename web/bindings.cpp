// embind bindings of casevac::Session for the web page: mechanical conversions only (errors to
// strings, values to plain JS objects and arrays, seeds to decimal strings because 64-bit seeds
// do not fit JS numbers). The page runs this module in a Web Worker. JSON shapes (cells are
// [row, col], actions 0-3 = up, right, down, left, NaN and infinities become null):
//   methods()        [{name, label, available, learns, usesProfile, usesObservations, hasCli}]
//   snapshot()       {size, t, score, status, agent, adversaries, collected, seed, method,
//                     epochs, epochsDone}
//   train(n)         {epoch[], epsilon[], steps[], score[], status[], epochs, epochsDone} | {error}
//   actionValues()   null | {values: [[q_up, q_right, q_down, q_left] per cell], greedy: [a]}
//   forecast(s)      [[p_cell...] for 1..s moves ahead]
//   plannedPath()    [{t, cell}]
//   transitions()    [{territory: [cell], estimated: [[...]], truth: [[...]], observations}]
//   evaluation()     null | {expected_return, success_probability, reward_probability,
//                     termination_probability, always_terminates} | {error}
//   replicateNext()  {seed, success, reward, optimum, steps, outcome} | {error}
//   networkJson()    {json} | {error}           (the DQN's network, core/casevac/learn/mlp.h)
//   loadNetwork(s)   "" | the error
#include <charconv>
#include <cmath>

#include <emscripten/bind.h>
#include <emscripten/val.h>

#include "casevac/session/session.h"

namespace {

using emscripten::val;

val number(double x) { return std::isfinite(x) ? val(x) : val::null(); }

val cell_value(const casevac::Grid& grid, int index) {
  const casevac::Cell cell = grid.cell(index);
  val pair = val::array();
  pair.call<void>("push", cell.row);
  pair.call<void>("push", cell.col);
  return pair;
}

template <class T, class Convert>
val array_of(const std::vector<T>& items, Convert convert) {
  val out = val::array();
  for (const T& item : items) out.call<void>("push", convert(item));
  return out;
}

val error_object(const casevac::Error& error) {
  val out = val::object();
  out.set("error", error.message);
  return out;
}

template <class T>
std::string error_or_empty(const casevac::Result<T>& result) {
  return result ? "" : result.error().message;
}

val evaluation_value(const casevac::PolicyEvaluation& e) {
  val out = val::object();
  out.set("expected_return", number(e.expected_return));
  out.set("success_probability", e.success_probability);
  out.set("reward_probability", e.reward_probability);
  out.set("termination_probability", e.termination_probability);
  out.set("always_terminates", e.always_terminates);
  return out;
}

class WebSession {
 public:
  static val methods() {
    val out = val::array();
    for (const casevac::MethodEntry& entry : casevac::method_registry()) {
      val m = val::object();
      m.set("name", std::string(entry.name));
      m.set("label", std::string(entry.label));
      m.set("available", entry.create != nullptr);
      m.set("learns", entry.learns);
      m.set("usesProfile", entry.uses_profile);
      m.set("usesObservations", entry.uses_observations);
      m.set("hasCli", entry.has_cli);
      out.call<void>("push", m);
    }
    return out;
  }

  /// "" when `scenario_json` is a valid scenario, else the validator's message.
  static std::string validate(const std::string& scenario_json) {
    return error_or_empty(casevac::parse_scenario(scenario_json));
  }

  /// "" on success, else the validator's message.
  std::string load(const std::string& scenario_json) {
    return error_or_empty(session_.load(scenario_json));
  }

  val network_json() const {
    val out = val::object();
    const auto json = session_.network_json();
    if (json) {
      out.set("json", *json);
    } else {
      out.set("error", json.error().message);
    }
    return out;
  }

  std::string load_network(const std::string& json) {
    return error_or_empty(session_.load_network(json));
  }

  /// The scenario played (the adversary override applied) as JSON; "" when none is loaded.
  std::string scenario_json() const {
    return session_.loaded() ? casevac::scenario_to_json(session_.scenario().spec()) : "";
  }

  /// "scenario" (each adversary's own), "clockwise", "counterclockwise" or "random".
  std::string set_adversary(const std::string& name) {
    if (name == "scenario") return error_or_empty(session_.set_adversary(std::nullopt));
    const auto movement = casevac::parse_movement(name);
    if (!movement) return "adversary: unknown movement '" + name + "'";
    return error_or_empty(session_.set_adversary(*movement));
  }

  /// params: {profile: "reference" | "paper", epochs, observations, phi}.
  std::string set_method(const std::string& name, val params) {
    casevac::MethodParams p;
    const auto profile = casevac::parse_profile(params["profile"].as<std::string>());
    if (!profile) return "profile: must be reference or paper";
    p.profile = *profile;
    p.epochs = params["epochs"].as<int>();
    p.observations = params["observations"].as<int>();
    p.phi = params["phi"].as<double>();
    return error_or_empty(session_.set_method(name, p));
  }

  /// A new trial with the seed (a decimal string, any 64-bit value).
  std::string reset(const std::string& seed_text) {
    uint64_t seed = 0;
    const char* end = seed_text.data() + seed_text.size();
    const auto [stop, ec] = std::from_chars(seed_text.data(), end, seed);
    if (ec != std::errc() || stop != end || seed_text.empty()) {
      return "seed: must be an integer 0.." + std::to_string(UINT64_MAX);
    }
    return error_or_empty(session_.reset(seed));
  }

  void new_game() { session_.new_game(); }

  val train(int max_epochs) {
    auto episodes = session_.train(max_epochs);
    if (!episodes) return error_object(episodes.error());
    val out = val::object();
    out.set("epoch", array_of(*episodes, [](const auto& e) { return e.epoch; }));
    out.set("epsilon", array_of(*episodes, [](const auto& e) { return e.epsilon; }));
    out.set("steps", array_of(*episodes, [](const auto& e) { return e.steps; }));
    out.set("score", array_of(*episodes, [](const auto& e) { return e.score; }));
    out.set("status", array_of(*episodes, [](const auto& e) {
              return std::string(casevac::status_name(e.status));
            }));
    out.set("epochs", session_.epochs());
    out.set("epochsDone", session_.epochs_done());
    return out;
  }

  /// Plays action 0-3 (up, right, down, left) or, for -1, the method's move. "" or the error.
  std::string step(int action) {
    if (action < -1 || action > 3) return "action: must be -1 (the method's move) or 0-3";
    std::optional<casevac::Action> chosen;
    if (action >= 0) chosen = static_cast<casevac::Action>(action);
    return error_or_empty(session_.step(chosen));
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
    out.set("seed", std::to_string(session_.seed()));
    out.set("method", std::string(session_.method().name));
    out.set("epochs", session_.epochs());
    out.set("epochsDone", session_.epochs_done());
    return out;
  }

  /// {expected_return, success_probability, states} or {error}.
  val optimum() {
    auto optimum = session_.optimum();
    if (!optimum) return error_object(optimum.error());
    val out = val::object();
    out.set("expected_return", optimum->expected_return);
    out.set("success_probability", optimum->success_probability);
    out.set("states", optimum->states);
    return out;
  }

  val action_values() {
    auto values = session_.action_values();
    if (!values) return error_object(values.error());
    if (!values->has_value()) return val::null();
    val out = val::object();
    out.set("values", array_of((*values)->values, [](const auto& q) {
              val four = val::array();
              for (double x : q) four.call<void>("push", number(x));
              return four;
            }));
    out.set("greedy", array_of((*values)->greedy, [](casevac::Action a) { return static_cast<int>(a); }));
    return out;
  }

  val forecast(int steps) const {
    const std::vector<double> flat = session_.forecast(steps);
    val out = val::array();
    if (!session_.loaded()) return out;
    const std::size_t cells = static_cast<std::size_t>(session_.scenario().grid().cell_count());
    for (std::size_t s = 0; s * cells < flat.size(); ++s) {
      val row = val::array();
      for (std::size_t c = 0; c < cells; ++c) row.call<void>("push", flat[s * cells + c]);
      out.call<void>("push", row);
    }
    return out;
  }

  val planned_path() const {
    const casevac::Grid grid = session_.loaded() ? session_.scenario().grid() : casevac::Grid();
    return array_of(session_.planned_path(), [&](const casevac::PlannedStep& step) {
      val out = val::object();
      out.set("t", step.t);
      out.set("cell", cell_value(grid, step.cell));
      return out;
    });
  }

  val transitions() const {
    const casevac::Grid grid = session_.loaded() ? session_.scenario().grid() : casevac::Grid();
    return array_of(session_.transitions(), [&](const casevac::TransitionView& view) {
      const std::size_t n = view.territory.size();
      auto rows = [n](const std::vector<double>& flat) {
        val out = val::array();
        for (std::size_t r = 0; r < n; ++r) {
          val row = val::array();
          for (std::size_t c = 0; c < n; ++c) row.call<void>("push", number(flat[r * n + c]));
          out.call<void>("push", row);
        }
        return out;
      };
      val out = val::object();
      out.set("territory", array_of(view.territory, [&](int cell) { return cell_value(grid, cell); }));
      out.set("estimated", rows(view.estimated));
      out.set("truth", rows(view.truth));
      out.set("observations", view.observations);
      return out;
    });
  }

  val visits() const {
    return array_of(session_.visits(), [](int64_t v) { return static_cast<double>(v); });
  }

  val evaluation() {
    auto evaluation = session_.evaluation();
    if (!evaluation) return error_object(evaluation.error());
    return evaluation->has_value() ? evaluation_value(**evaluation) : val::null();
  }

  std::string replication_seed(int index) const {
    return std::to_string(session_.replication_seed(index));
  }

  val replicate_next() {
    auto unit = session_.replicate_next();
    if (!unit) return error_object(unit.error());
    val out = val::object();
    out.set("seed", std::to_string(unit->seed));
    out.set("success", unit->success);
    out.set("reward", number(unit->reward));
    out.set("optimum", unit->optimum);
    out.set("steps", static_cast<double>(unit->steps));
    out.set("outcome", unit->outcome);
    return out;
  }

  val replication_summary() const {
    const casevac::ReplicationSummary summary = session_.replication_summary();
    val out = val::object();
    out.set("replications", summary.replications);
    out.set("successes", summary.successes);
    out.set("mean_reward", number(summary.mean_reward));
    out.set("mean_regret", number(summary.mean_regret));
    return out;
  }

 private:
  casevac::Session session_;
};

}  // namespace

EMSCRIPTEN_BINDINGS(casevac) {
  emscripten::class_<WebSession>("Session")
      .constructor<>()
      .class_function("methods", &WebSession::methods)
      .class_function("validate", &WebSession::validate)
      .function("load", &WebSession::load)
      .function("scenarioJson", &WebSession::scenario_json)
      .function("setAdversary", &WebSession::set_adversary)
      .function("setMethod", &WebSession::set_method)
      .function("reset", &WebSession::reset)
      .function("newGame", &WebSession::new_game)
      .function("train", &WebSession::train)
      .function("step", &WebSession::step)
      .function("snapshot", &WebSession::snapshot)
      .function("optimum", &WebSession::optimum)
      .function("actionValues", &WebSession::action_values)
      .function("forecast", &WebSession::forecast)
      .function("plannedPath", &WebSession::planned_path)
      .function("transitions", &WebSession::transitions)
      .function("visits", &WebSession::visits)
      .function("evaluation", &WebSession::evaluation)
      .function("replicationSeed", &WebSession::replication_seed)
      .function("replicateNext", &WebSession::replicate_next)
      .function("replicationSummary", &WebSession::replication_summary)
      .function("networkJson", &WebSession::network_json)
      .function("loadNetwork", &WebSession::load_network);
}
