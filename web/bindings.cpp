// embind bindings of casevac::Session for the web page: a table over the core's plain value
// structs, with no logic of their own. One convention for every call of the JS surface: it
// returns a reply {error, value}; `error` is "" when the call worked, and then `value` holds the
// result (null for "none"), else the core's one-line message. web/static/replies.mjs turns a reply
// into plain data (bound vectors into arrays, NaN and infinities into null) or a thrown Error
// carrying the message; the worker and the node tests both use it. Cells are [row, col]; actions
// 0-3 are up, right, down, left; 64-bit seeds travel as decimal strings; a negative epochs, k or
// phi in the page's parameters means "unset" (the profile's own value).
#include <cmath>

#include <emscripten/bind.h>
#include <emscripten/val.h>

#include "casevac/game/exact.h"
#include "casevac/game/input_limits.h"
#include "casevac/game/rng.h"
#include "casevac/session/session.h"
#include "casevac/session/share.h"

namespace {

using emscripten::val;
using namespace casevac;

// ---- the reply envelope ------------------------------------------------------------------------

template <class T>
val to_val(const T& value) { return val(value); }
template <class T>
val to_val(const std::optional<T>& value) { return value ? val(*value) : val::null(); }
val to_val(const Ok&) { return val::null(); }

template <class T>
val reply(const Result<T>& result) {
  val out = val::object();
  out.set("error", result ? std::string() : result.error().message);
  out.set("value", result ? to_val(*result) : val::null());
  return out;
}

// ---- field getters: the conversions embind cannot make itself ---------------------------------

template <class T, uint64_t T::*Member>
std::string seed_text(const T& value) { return std::to_string(value.*Member); }
template <class T, std::optional<double> T::*Member>
double number_or_nan(const T& value) { return (value.*Member).value_or(std::nan("")); }
template <class T, class N, std::optional<N> T::*Member>
val number_or_null(const T& value) { return to_val(value.*Member); }
template <class T>
std::string status_text(const T& value) { return std::string(status_name(value.status)); }
template <class T, class V>
void read_only(T&, V) {}
// A unit's policy score: null, or {success_probability, expected_return (NaN: none)}.
val policy_score(const UnitOutcome& u) {
  if (!u.policy) return val::null();
  val out = val::object();
  out.set("success_probability", u.policy->success_probability);
  out.set("expected_return", u.policy->expected_return.value_or(std::nan("")));
  return out;
}
// A vector<bool> is not a container embind can bind: booleans go out as a JS array.
val booleans(const Snapshot& s) {
  val out = val::array();
  for (bool b : s.collected) out.call<void>("push", b);
  return out;
}

/// The page's method parameters: every field always given (the methods read what they use), a
/// negative number for "unset".
struct PageParams {
  std::string profile;
  int epochs = 0;
  int observations = 0;
  double phi = 0;
};

Result<MethodParams> method_params(const PageParams& page) {
  const auto profile = parse_profile(page.profile);
  if (!profile) return invalid_input("profile: unknown profile " + in_quotes(page.profile));
  MethodParams params;
  params.profile = *profile;
  if (page.epochs >= 0) params.epochs = page.epochs;
  if (page.observations >= 0) params.observations = page.observations;
  if (page.phi >= 0) params.phi = page.phi;
  return params;
}

/// A registry entry as the page's menus use it.
struct MethodInfo {
  std::string name;
  std::string label;
  std::string help;
  std::vector<std::string> profiles;
  bool learns = false;
  bool uses_profile = false;
  bool uses_observations = false;
  bool has_cli = false;
};

std::vector<MethodInfo> methods() {
  std::vector<MethodInfo> out;
  for (const MethodEntry& e : method_registry()) {
    MethodInfo info{std::string(e.name), std::string(e.label), std::string(e.help), {},
                    e.learns, !e.profiles.empty(), e.uses(Param::kObservations), e.has_cli};
    for (Profile p : e.profiles) info.profiles.emplace_back(profile_name(p));
    out.push_back(std::move(info));
  }
  return out;
}

Result<Ok> set_method(Session& s, const std::string& name, const PageParams& page) {
  CASEVAC_TRY(const MethodParams params, method_params(page));
  return s.set_method(name, params);
}

Result<Ok> set_adversary(Session& s, const std::string& keyword) {
  CASEVAC_TRY(const std::optional<Movement> movement, parse_adversary(keyword));
  return s.set_adversary(movement);
}

Result<Ok> reset(Session& s, const std::string& seed) {
  CASEVAC_TRY(const uint64_t parsed, parse_seed(seed));
  return s.reset(parsed);
}

Result<Ok> step(Session& s, int action) {
  if (action < -1 || action >= kActionCount) {
    return invalid_input("action: must be -1 (the method's move) or 0-3");
  }
  return s.step(action < 0 ? std::nullopt : std::optional<Action>(static_cast<Action>(action)));
}

Result<UnitOutcome> run_unit(const Session& s, const std::string& seed) {
  CASEVAC_TRY(const uint64_t parsed, parse_seed(seed));
  return s.run_unit(parsed);
}

// The epochs a unit of the current method and profile trains for on the scenario when none are
// given (null: the method does not learn).
Result<std::optional<int>> default_epochs(const Session& s) {
  if (!s.loaded()) return invalid_input("no scenario loaded");
  return casevac::default_epochs(s.method(), s.params().profile, s.scenario());
}

// The planner's phi when none is given: the profile's own (null: the method has no phi).
Result<std::optional<double>> default_phi(const Session& s) {
  if (!s.loaded()) return invalid_input("no scenario loaded");
  return casevac::default_phi(s.method(), s.params().profile, s.scenario());
}

// The seed of unit `index` of `casevac compare`'s column (scenario, adversary keyword, method,
// profile) under root seed `root`.
Result<std::string> compare_unit_seed(const std::string& root, const std::string& scenario,
                                      const std::string& adversary, const std::string& method,
                                      const std::string& profile, int index) {
  CASEVAC_TRY(const uint64_t root_seed, parse_seed(root));
  CASEVAC_CHECK_OK(parse_adversary(adversary));
  CASEVAC_TRY(const MethodEntry* entry, find_method(method));
  CASEVAC_TRY(const MethodParams params, method_params({profile, -1, -1, -1}));
  CASEVAC_CHECK_OK(check_params(*entry, params));
  const std::string name = compare_unit_name(compare_column_key(scenario, adversary, *entry, params.profile), index);
  return std::to_string(derive_seed(root_seed, name));
}

// The run request (run_spec_json's JSON) on the scenario `json`: the page's whole setting.
Result<Ok> configure(Session& s, const std::string& spec, const std::string& json) {
  CASEVAC_TRY(const RunSpec run, parse_run_spec_json(spec));
  return s.configure(run, json);
}

// A share link's run as shared_run_json's JSON (null for a hash without one).
Result<std::optional<std::string>> shared_run_text(const Result<std::optional<SharedRun>>& run) {
  if (!run) return run.error();
  if (!*run) return std::optional<std::string>();
  return std::optional<std::string>(shared_run_json(**run));
}

Result<std::string> share_hash_of(const std::string& shared) {
  CASEVAC_TRY(const SharedRun run, parse_shared_run_json(shared));
  return share_hash(run);
}

Result<std::string> command_line_of(const std::string& spec, const std::string& scenario_file) {
  CASEVAC_TRY(const RunSpec run, parse_run_spec_json(spec));
  return command_line(run, scenario_file);
}

Result<Ok> validate(const std::string& json) {
  CASEVAC_TRY(const Scenario scenario, parse_scenario(json));
  return Ok{};
}

Result<std::string> scenario_json(const Session& s) {
  if (!s.loaded()) return invalid_input("no scenario loaded");
  return scenario_to_json(s.scenario().spec());
}

// The loaded scenario's exact model size in states, counted without building it (a double: it
// can exceed 2^53 only where the count saturates).
Result<double> exact_states(const Session& s) {
  if (!s.loaded()) return invalid_input("no scenario loaded");
  return static_cast<double>(game_state_count(s.scenario()));
}

Result<std::vector<double>> visits(const Session& s) {
  return std::vector<double>(s.visits().begin(), s.visits().end());
}

}  // namespace

EMSCRIPTEN_BINDINGS(casevac) {
  using emscripten::class_;
  using emscripten::register_vector;
  using emscripten::value_array;
  using emscripten::value_object;

  value_array<Cell>("Cell").element(&Cell::row).element(&Cell::col);
  value_array<std::array<double, kActionCount>>("ActionValuesOfCell")
      .element(emscripten::index<0>()).element(emscripten::index<1>())
      .element(emscripten::index<2>()).element(emscripten::index<3>());
  register_vector<Cell>("CellVector");
  register_vector<int>("IntVector");
  register_vector<double>("DoubleVector");
  register_vector<std::vector<double>>("DoubleMatrix");
  register_vector<std::string>("StringVector");
  register_vector<std::array<double, kActionCount>>("ActionValuesVector");

  value_object<PageParams>("PageParams")
      .field("profile", &PageParams::profile).field("epochs", &PageParams::epochs)
      .field("observations", &PageParams::observations).field("phi", &PageParams::phi);
  value_object<MethodInfo>("MethodInfo")
      .field("name", &MethodInfo::name).field("label", &MethodInfo::label)
      .field("help", &MethodInfo::help).field("profiles", &MethodInfo::profiles)
      .field("learns", &MethodInfo::learns).field("usesProfile", &MethodInfo::uses_profile)
      .field("usesObservations", &MethodInfo::uses_observations)
      .field("hasCli", &MethodInfo::has_cli);
  register_vector<MethodInfo>("MethodInfoVector");

  value_object<Snapshot>("Snapshot")
      .field("size", &Snapshot::size).field("t", &Snapshot::t).field("score", &Snapshot::score)
      .field("status", &Snapshot::status).field("message", &Snapshot::message)
      .field("agent", &Snapshot::agent).field("adversaries", &Snapshot::adversaries)
      .field("collected", &booleans, &read_only<Snapshot, val>)
      .field("seed", &seed_text<Snapshot, &Snapshot::seed>, &read_only<Snapshot, std::string>)
      .field("method", &Snapshot::method).field("epochs", &Snapshot::epochs)
      .field("epochsDone", &Snapshot::epochs_done);
  value_object<TrainingEpisode>("TrainingEpisode")
      .field("epoch", &TrainingEpisode::epoch).field("epsilon", &TrainingEpisode::epsilon)
      .field("steps", &TrainingEpisode::steps).field("score", &TrainingEpisode::score)
      .field("status", &status_text<TrainingEpisode>, &read_only<TrainingEpisode, std::string>);
  register_vector<TrainingEpisode>("TrainingEpisodeVector");
  value_object<TrainingSlice>("TrainingSlice")
      .field("episodes", &TrainingSlice::episodes).field("epochs", &TrainingSlice::epochs)
      .field("epochsDone", &TrainingSlice::epochs_done);
  value_object<ActionValues>("ActionValues")
      .field("values", &ActionValues::values).field("greedy", &ActionValues::greedy);
  value_object<PlannedStep>("PlannedStep").field("t", &PlannedStep::t).field("cell", &PlannedStep::cell);
  register_vector<PlannedStep>("PlannedStepVector");
  value_object<TransitionView>("TransitionView")
      .field("territory", &TransitionView::territory).field("estimated", &TransitionView::estimated)
      .field("truth", &TransitionView::truth).field("observations", &TransitionView::observations);
  register_vector<TransitionView>("TransitionViewVector");
  value_object<PolicyEvaluation>("PolicyEvaluation")
      .field("expected_return", &PolicyEvaluation::expected_return)
      .field("success_probability", &PolicyEvaluation::success_probability)
      .field("reward_probability", &PolicyEvaluation::reward_probability)
      .field("termination_probability", &PolicyEvaluation::termination_probability)
      .field("always_terminates", &PolicyEvaluation::always_terminates);
  value_object<OptimumSummary>("OptimumSummary")
      .field("expected_return", &OptimumSummary::expected_return)
      .field("success_probability", &OptimumSummary::success_probability)
      .field("states", &OptimumSummary::states);
  value_object<UnitOutcome>("UnitOutcome")
      .field("seed", &seed_text<UnitOutcome, &UnitOutcome::seed>, &read_only<UnitOutcome, std::string>)
      .field("success", &UnitOutcome::success)
      .field("outcome", +[](const UnitOutcome& u) { return std::string(outcome_name(u)); },
             &read_only<UnitOutcome, std::string>)
      .field("reward", &number_or_nan<UnitOutcome, &UnitOutcome::reward>, &read_only<UnitOutcome, double>)
      .field("optimum", &number_or_nan<UnitOutcome, &UnitOutcome::optimum>, &read_only<UnitOutcome, double>)
      .field("steps", +[](const UnitOutcome& u) { return static_cast<double>(u.steps); },
             &read_only<UnitOutcome, double>)
      .field("training_games", +[](const UnitOutcome& u) { return static_cast<double>(u.training_games); },
             &read_only<UnitOutcome, double>)
      .field("policy", &policy_score, &read_only<UnitOutcome, val>)
      .field("decision_seconds_mean", &number_or_nan<UnitOutcome, &UnitOutcome::decision_seconds_mean>,
             &read_only<UnitOutcome, double>)
      .field("decision_seconds_max", &number_or_nan<UnitOutcome, &UnitOutcome::decision_seconds_max>,
             &read_only<UnitOutcome, double>);
  value_object<UnitSummary>("UnitSummary")
      .field("replications", &UnitSummary::units).field("successes", &UnitSummary::successes)
      .field("mean_reward", &number_or_nan<UnitSummary, &UnitSummary::mean_reward>, &read_only<UnitSummary, double>)
      .field("mean_regret", &number_or_nan<UnitSummary, &UnitSummary::mean_regret>, &read_only<UnitSummary, double>);

  class_<Session>("Session")
      .constructor<>()
      .class_function("methods", +[] { return reply(Result<std::vector<MethodInfo>>(methods())); })
      .class_function("inputLimits", +[] {  // the longest uploads, checked before they are read
        val limits = val::object();
        limits.set("scenarioBytes", static_cast<double>(kMaxInputBytes));
        limits.set("networkBytes", static_cast<double>(kMaxNetworkBytes));
        return limits;
      })
      .class_function("validate", +[](std::string json) { return reply(validate(json)); })
      .class_function("compareUnitSeed", +[](std::string root, std::string scenario, std::string adversary,
                                             std::string method, std::string profile, int index) {
        return reply(compare_unit_seed(root, scenario, adversary, method, profile, index));
      })
      .class_function("registryJson", +[] { return reply(Result<std::string>(registry_json())); })
      .class_function("parseShareHash", +[](std::string hash, std::vector<std::string> scenarios) {
        return reply(shared_run_text(parse_share_hash(hash, scenarios)));
      })
      .class_function("shareHash", +[](std::string shared) { return reply(share_hash_of(shared)); })
      .class_function("commandLine", +[](std::string spec, std::string scenario_file) {
        return reply(command_line_of(spec, scenario_file));
      })
      .function("configure", +[](Session& s, std::string spec, std::string json) {
        return reply(configure(s, spec, json));
      })
      .function("load", +[](Session& s, std::string json) { return reply(s.load(json)); })
      .function("scenarioJson", +[](const Session& s) { return reply(scenario_json(s)); })
      .function("setAdversary", +[](Session& s, std::string keyword) { return reply(set_adversary(s, keyword)); })
      .function("setMethod", +[](Session& s, std::string name, PageParams p) { return reply(set_method(s, name, p)); })
      .function("reset", +[](Session& s, std::string seed) { return reply(reset(s, seed)); })
      .function("newGame", +[](Session& s) { s.new_game(); return reply(Result<Ok>(Ok{})); })
      .function("train", +[](Session& s, int epochs) { return reply(s.train(epochs)); })
      .function("step", +[](Session& s, int action) { return reply(step(s, action)); })
      .function("snapshot", +[](const Session& s) { return reply(Result<Snapshot>(s.snapshot())); })
      .function("optimum", +[](Session& s) { return reply(s.optimum()); })
      .function("exactStates", +[](const Session& s) { return reply(exact_states(s)); })
      .function("actionValues", +[](Session& s) { return reply(s.action_values()); })
      .function("forecast", +[](const Session& s, int steps) { return reply(Result<std::vector<std::vector<double>>>(s.forecast(steps))); })
      .function("plannedPath", +[](const Session& s) { return reply(Result<std::vector<PlannedStep>>(s.planned_path())); })
      .function("transitions", +[](const Session& s) { return reply(Result<std::vector<TransitionView>>(s.transitions())); })
      .function("visits", +[](const Session& s) { return reply(visits(s)); })
      .function("evaluation", +[](Session& s) { return reply(s.evaluation()); })
      .function("replicationSeed", +[](const Session& s, int i) { return reply(Result<std::string>(std::to_string(s.replication_seed(i)))); })
      .function("runUnit", +[](const Session& s, std::string seed) { return reply(run_unit(s, seed)); })
      .function("unitOptimum", +[](const Session& s) { return reply(s.unit_optimum()); })
      .function("defaultEpochs", +[](const Session& s) { return reply(default_epochs(s)); })
      .function("defaultPhi", +[](const Session& s) { return reply(default_phi(s)); })
      .function("replicateNext", +[](Session& s) { return reply(s.replicate_next()); })
      .function("replicationSummary", +[](const Session& s) { return reply(Result<UnitSummary>(s.replication_summary())); })
      .function("networkJson", +[](const Session& s) { return reply(s.network_json()); })
      .function("loadNetwork", +[](Session& s, std::string json) { return reply(s.load_network(json)); });
}
