// Deep Q-learning as the front ends use it: a replication trained game by game (the page), or
// whole (a unit); shown games play the network greedily (DqnPolicy, a copy of the network as it
// is when the game moves). A replication that stops at its first win (reference profile) is a
// trial of that many epochs.
#include <cmath>

#include "casevac/learn/dqn.h"
#include "casevac/methods/json_forms.h"
#include "casevac/methods/method_adaptor.h"

namespace casevac {
namespace {

using nlohmann::json;

std::string_view exploration_name(Exploration e) {
  switch (e) {
    case Exploration::kWinDecay:
      return "win_decay";
    case Exploration::kConstant:
      return "constant";
    case Exploration::kLinear:
      return "linear";
  }
  return "";
}

// The switches the reference and paper profiles leave off, printed when on (so that those
// profiles' outputs stay as they were).
void add_improvements(const DqnConfig& c, json& out) {
  const DqnConfig off;
  if (c.observation != off.observation) out["observation"] = "planes";
  if (c.loss != off.loss) out["loss"] = "huber";
  if (c.target_sync_steps != off.target_sync_steps) out["target_sync_steps"] = c.target_sync_steps;
  if (c.double_dqn != off.double_dqn) out["double_dqn"] = c.double_dqn;
  if (c.value_scale != off.value_scale) out["value_scale"] = c.value_scale;
  if (c.train_start != off.train_start) out["train_start"] = c.train_start;
  if (c.exploration == Exploration::kLinear) {
    out["epsilon_start"] = c.epsilon_start;
    out["epsilon_anneal_steps"] = c.epsilon_anneal_steps;
  }
  if (c.unit_score != off.unit_score) out["unit_score"] = "greedy_policy";
}

json to_json(const DqnConfig& c) {
  json out = {
      {"hidden_layers", c.hidden_layers},
      {"hidden_width", c.hidden_width},
      {"leaky_alpha", float_json(c.leaky_alpha)},
      {"learning_rate", c.adam.learning_rate},
      {"memory_capacity", c.memory_capacity},
      {"data_size", c.data_size},
      {"discount", c.discount},
      {"bootstrap_over_all_actions", c.bootstrap_over_all_actions},
      {"fit_epochs", c.fit_epochs},
      {"batch_size", c.batch_size},
      {"draw_collected_rewards", c.draw_collected_rewards},
      {"action_set", c.action_set == ActionSet::kFrozenAtStart ? "frozen_at_start" : "legal"},
      {"exploration", exploration_name(c.exploration)},
      {"epsilon", c.epsilon},
      {"epochs", c.epochs},
      {"stop_at_first_win", c.stop_at_first_win},
      {"carry_over_adversaries", c.carry_over_adversaries},
      {"capture_fails_replication", c.capture_fails_replication},
      {"rules", casevac::to_json(c.rules)}};
  add_improvements(c, out);
  return out;
}

// The greedy network as a stationary policy of the exact model, scored exactly; none when it
// chooses an illegal move somewhere (D1's random substitute), which a policy cannot express.
Result<std::optional<PolicyEvaluation>> evaluate_greedy(const ExactModel& model,
                                                        DqnPolicy& player) {
  const std::optional<std::vector<Action>> policy = player.stationary_policy(model);
  if (!policy) return std::optional<PolicyEvaluation>();
  CASEVAC_TRY(PolicyEvaluation e, evaluate_policy(model, *policy));
  return std::optional<PolicyEvaluation>(e);
}

// A replication without its network.
json to_json(const DqnReplication& r) {
  return {{"outcome", r.success ? "success" : "failure"},
          {"best_total_reward", r.best_total_reward},
          {"epochs", r.epochs},
          {"wins", r.wins},
          {"captures", r.captures},
          {"steps", r.steps},
          {"training_steps", r.training_steps}};
}

class DqnSessionMethod final : public MethodAdaptor {
 public:
  DqnSessionMethod(const Scenario& scenario, const DqnConfig& config, uint64_t seed,
                   const ExactOptimum& optimum)
      : MethodAdaptor(scenario),
        config_(config),
        training_(scenario, config, seed),
        exact_(optimum.for_rules(exact_rules(config))) {}

  const Rules& rules() const override { return config_.rules; }
  std::string config_json() const override { return dump(to_json(config_)); }
  Result<std::optional<double>> unit_optimum() const override { return exact_->expected_return(); }

  // As a column of Tables 2 and 6: success = a won game; reward = the best game's return. After
  // training the network plays one greedy game without learning, which shows what it learned.
  Result<UnitOutcome> run_unit(uint64_t seed, const UnitHooks& hooks) const override {
    int64_t steps = 0;
    const DqnEpochObserver on_epoch = [&](int epoch, const State& start, const State& end) {
      steps += end.t;
      if (hooks.trace) {
        hooks.trace(dump({{"epoch", epoch},
                          {"start_adversaries", start.adversaries},
                          {"steps", end.t},
                          {"return", end.score},
                          {"outcome", status_name(end.status)}}));
      }
      if (hooks.progress) hooks.progress({epoch + 1, config_.epochs, steps});
    };
    CASEVAC_TRY(const DqnReplication r, run_dqn_replication(scenario(), config_, seed, on_epoch));
    if (hooks.network) hooks.network(save_mlp(r.network));
    const State greedy = play_dqn_greedy(scenario(), config_, r.network, seed);
    const json greedy_game = {
        {"outcome", status_name(greedy.status)}, {"reward", greedy.score}, {"steps", greedy.t}};
    CASEVAC_TRY(const std::optional<double> optimum, exact_->expected_return());
    UnitOutcome unit;
    unit.seed = seed;
    unit.success = r.success;
    unit.reward = r.best_total_reward;
    unit.optimum = optimum;
    unit.steps = r.steps;
    unit.training_games = r.epochs;
    json record = to_json(r);
    json report = {{"config", to_json(config_)}};
    if (config_.unit_score == UnitScore::kGreedyPolicy) {
      CASEVAC_TRY(record["greedy_policy"], score_unit(r.network, greedy, unit));
      record["outcome"] = outcome_name(unit);
      report["exact_optimum"] = optional_json(optimum);
    }
    report["replication"] = record;
    report["greedy_game"] = greedy_game;
    unit.report = dump(report);
    record["greedy_game"] = greedy_game;
    unit.record = dump(record);
    return unit;
  }

  int epochs() const override {
    return training_.finished() || loaded_ ? epochs_done() : config_.epochs;
  }
  int epochs_done() const override { return training_.replication().epochs; }
  TrainingEpisode train_epoch(const StepObserver& on_step) override {
    const int epoch = epochs_done();
    const double epsilon = training_.agent().epsilon();
    const State end = training_.run_epoch(on_step);
    return {epoch, epsilon, end.t, end.score, end.status};
  }
  Result<Ok> prepare() override {
    if (loaded_) return Ok{};  // load_network made its player
    if (!policy_ || policy_steps_ != training_.agent().training_steps()) {
      policy_ = std::make_unique<DqnPolicy>(scenario(), config_, training_.agent().network());
      policy_steps_ = training_.agent().training_steps();
    }
    return Ok{};
  }
  Method* player() override { return policy_.get(); }

  Result<std::optional<ActionValues>> action_values(const State& state) override {
    CASEVAC_CHECK_OK(prepare());
    return std::optional<ActionValues>(action_values_around(
        scenario(), state,
        [&](const State& s, Action a) { return double{policy_->q_values(s)[static_cast<int>(a)]}; },
        [&](const State& s) { return policy_->choose(s); }));
  }

  Result<std::optional<PolicyEvaluation>> evaluation() override {
    CASEVAC_CHECK_OK(prepare());
    CASEVAC_CHECK_OK(exact_->ensure());
    return evaluate_greedy(exact_->model(), *policy_);
  }

  Result<std::string> network_json() const override {
    return save_mlp(loaded_ ? *loaded_ : training_.agent().network());
  }

  Result<Ok> load_network(std::string_view text) override {
    CASEVAC_TRY(Mlp network, load_mlp(text));
    const int inputs = dqn_input_size(scenario(), config_);
    if (network.input_size() != inputs || network.output_size() != kActionCount) {
      return invalid_input("network: has " + std::to_string(network.input_size()) + " inputs and " +
                           std::to_string(network.output_size()) + " outputs; this scenario and " +
                           "profile need " + std::to_string(inputs) + " and " +
                           std::to_string(kActionCount));
    }
    loaded_ = std::move(network);
    policy_ = std::make_unique<DqnPolicy>(scenario(), config_, *loaded_);
    return Ok{};
  }

 private:
  // Scores `unit` by the trained network's greedy policy, evaluated exactly (check_dqn_config
  // makes kGreedyPolicy units choose among the legal moves only): success = success
  // probability >= 0.99, reward = its expected return. A policy whose evaluation does not
  // converge (it can circle for very long before it ends) is a failure without a reward, and
  // says why. Beyond the exact model's limit the policy cannot be evaluated: the unit is then
  // scored by its one greedy game, as a planner's game is (success = that game won, reward = its
  // score, outcome = how it ended). Returns the record's greedy_policy.
  Result<json> score_unit(const Mlp& network, const State& greedy, UnitOutcome& unit) const {
    const auto exact = exact_->ensure();
    if (!exact && exact.error().code == ErrorCode::kLimitExceeded) {
      score_by_game(greedy, unit);
      return json{{"evaluation", nullptr},
                  {"scored_by", "greedy_game"},
                  {"message", exact.error().message}};
    }
    CASEVAC_CHECK_OK(exact);
    DqnPolicy player(scenario(), config_, network);
    const auto e = evaluate_greedy(exact_->model(), player);
    if (!e && e.error().code == ErrorCode::kNotConverged) {
      unit.success = false;
      unit.reward.reset();
      unit.ending.reset();
      return json{{"evaluation", nullptr}, {"successful", false}, {"message", e.error().message}};
    }
    CASEVAC_CHECK_OK(e);
    CASEVAC_ASSERT(e->has_value());
    const PolicyEvaluation& evaluation = **e;
    score_by_policy(evaluation, unit);
    return json{{"evaluation", casevac::to_json(evaluation)}, {"successful", unit.success}};
  }

  static Rules exact_rules(const DqnConfig& config) {  // the game, without the trainer's cutoff
    Rules rules = uncapped(config.rules);
    rules.lose_below_score.reset();
    return rules;
  }

  DqnConfig config_;
  DqnTraining training_;
  std::unique_ptr<ExactOptimum> exact_;
  std::unique_ptr<DqnPolicy> policy_;
  int64_t policy_steps_ = -1;
  std::optional<Mlp> loaded_;  ///< a saved network, played instead of the trained one
};

}  // namespace

std::span<const RecordField> dqn_record_fields() {
  using F = RecordField;
  static constexpr RecordField kFields[] = {
      {"/outcome", F::kString},
      {"/greedy_game/outcome", F::kString},
      {"/best_total_reward", F::kNumber},
      {"/epochs", F::kNumber},
      {"/captures", F::kNumber},
      {"/training_steps", F::kNumber},
      // The improved profile's exact score of the greedy policy.
      {"/greedy_policy", F::kObject, F::kOptional},
      {"/greedy_policy/successful", F::kBoolean, F::kWithParent},
      {"/greedy_policy/evaluation", F::kObject, F::kWithParent, true},
      {"/greedy_policy/evaluation/success_probability", F::kNumber, F::kWithParent},
      {"/greedy_policy/evaluation/expected_return", F::kNumber, F::kWithParent, true}};
  return kFields;
}

int dqn_default_epochs(Profile profile, const Scenario& scenario) {
  return dqn_config(profile, scenario).epochs;
}

Result<std::unique_ptr<MethodAdaptor>> make_dqn_method(const MethodContext& c) {
  DqnConfig config = dqn_config(c.params.profile, c.scenario);
  if (c.params.epochs) config.epochs = *c.params.epochs;
  if (c.params.all_epochs) {
    config.stop_at_first_win = false;
    config.capture_fails_replication = false;
  }
  CASEVAC_CHECK_OK(check_dqn_config(c.scenario, config));
  // The adaptor holds the shown trial's training while a unit trains its own: two at once.
  CASEVAC_CHECK_OK(check_dqn_cost(c.scenario, config, c.optimum.options().max_bytes / 2));
  return std::unique_ptr<MethodAdaptor>(
      std::make_unique<DqnSessionMethod>(c.scenario, config, c.seed, c.optimum));
}

}  // namespace casevac
