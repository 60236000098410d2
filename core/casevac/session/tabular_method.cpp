// Tabular Q-learning as the front ends use it: a trial trained epoch by epoch (the page), or
// whole (a unit); shown games play its greedy policy.
#include <cmath>

#include "casevac/learn/tabular.h"
#include "casevac/session/json_forms.h"
#include "casevac/session/session_method.h"

namespace casevac {
namespace {

using nlohmann::json;

json to_json(const GreedyAssessment& a) {
  return {{"evaluation", casevac::to_json(a.evaluation)},
          {"successful", a.successful},
          {"optimal", a.optimal},
          {"single_award", a.single_award},
          {"one_away_from_successful", a.one_away_from_successful},
          {"one_away_from_optimal", a.one_away_from_optimal},
          {"one_away_from_single_award", a.one_away_from_single_award},
          {"printed_successful", a.printed_successful},
          {"printed_single_award", a.printed_single_award}};
}

json to_json(const TabularConfig& c) {
  return {{"epochs", c.epochs},
          {"alpha", c.alpha},
          {"gamma", c.gamma},
          {"epsilon_start", c.epsilon_start},
          {"epsilon_beta", c.epsilon_beta},
          {"bootstrap_with_pre_step_level", c.bootstrap_with_pre_step_level},
          {"bootstrap_over_illegal_actions", c.bootstrap_over_illegal_actions},
          {"bootstrap_row_union", c.bootstrap_row_union},
          {"bootstrap_terminal_steps", c.bootstrap_terminal_steps},
          {"shared_random_coin", c.shared_random_coin},
          {"step_cap", optional_json(c.step_cap)}};
}

// A trial without its episode log.
json to_json(const TabularTrial& t) {
  return {{"wins", t.wins},
          {"optimal_wins", t.optimal_wins},
          {"captures", t.captures},
          {"truncations", t.truncations},
          {"steps", t.steps},
          {"greedy", t.greedy ? to_json(*t.greedy) : json(nullptr)}};
}

// One line of the trace.
json to_json(const TabularEpisode& e) {
  return {{"epoch", e.epoch},
          {"epsilon", e.epsilon},
          {"steps", e.steps},
          {"return", e.score},
          {"outcome", status_name(e.status)}};
}

class TabularGreedyPlayer final : public Method {
 public:
  explicit TabularGreedyPlayer(const TabularLearner& learner) : learner_(&learner) {}
  Action act(const State& state, Rng& /*rng*/) override {
    return learner_->greedy_action(state);
  }

 private:
  const TabularLearner* learner_;
};

class TabularSessionMethod final : public SessionMethod {
 public:
  TabularSessionMethod(const Scenario& scenario, const TabularConfig& config, uint64_t seed,
                       const ExactOptions& exact)
      : SessionMethod(scenario),
        config_(config),
        training_(scenario, config, seed),
        player_(training_.learner()),
        exact_(std::make_unique<ExactOptimum>(scenario, uncapped(training_.rules()), exact)) {}

  const Rules& rules() const override { return training_.rules(); }
  std::string config_json() const override { return dump(to_json(config_)); }

  Result<std::optional<double>> unit_optimum() const override { return exact_->expected_return(); }

  // A trial, its greedy policy scored exactly on the game without the safety step cap; unscored
  // when that game's exact model is beyond the limit.
  Result<UnitOutcome> run_unit(uint64_t seed, const UnitHooks& hooks) const override {
    const auto exact = exact_->ensure();
    if (!exact && exact.error().code != ErrorCode::kLimitExceeded) return exact.error();
    int64_t steps = 0;
    const TabularEpochObserver on_epoch = [&](const TabularEpisode& episode) {
      steps += episode.steps;
      if (hooks.trace) hooks.trace(dump(to_json(episode)));
      if (hooks.progress) hooks.progress({episode.epoch + 1, config_.epochs, steps});
    };
    TabularTrial trial;
    if (exact) {
      CASEVAC_TRY(trial, run_tabular_trial(scenario(), config_, seed, exact_->model(),
                                           exact_->solution().expected_return, on_epoch));
    } else {
      CASEVAC_TRY(const TabularTraining training,
                  train_tabular_trial(scenario(), config_, seed, on_epoch));
      trial = training.trial();
    }
    UnitOutcome unit;
    unit.seed = seed;
    unit.steps = trial.steps;
    const json record = to_json(trial);
    unit.record = dump(record);
    json report = {{"config", to_json(config_)}, {"exact_optimum", nullptr}, {"trial", record}};
    if (!trial.greedy) {
      unit.outcome = "unscored";
      report["unscored"] = exact.error().message;
      unit.report = dump(report);
      return unit;
    }
    const double expected = trial.greedy->evaluation.expected_return;
    unit.success = trial.greedy->successful;
    if (std::isfinite(expected)) unit.reward = expected;
    unit.optimum = exact_->solution().expected_return;
    unit.outcome = unit.success ? "success" : "failure";
    report["exact_optimum"] = *unit.optimum;
    unit.report = dump(report);
    return unit;
  }

  int epochs() const override { return config_.epochs; }
  int epochs_done() const override { return training_.learner().epochs_done(); }
  TrainingEpisode train_epoch(const StepObserver& on_step) override {
    const TabularEpisode& e = training_.run_epoch(on_step);
    return {e.epoch, e.epsilon, e.steps, e.score, e.status};
  }
  Method* player() override { return &player_; }

  Result<std::optional<ActionValues>> action_values(const State& state) override {
    const TabularLearner& learner = training_.learner();
    return std::optional<ActionValues>(action_values_around(
        scenario(), state,
        [&](const State& s, Action a) { return learner.q(s, a); },
        [&](const State& s) { return learner.greedy_action(s); }));
  }

  Result<std::optional<PolicyEvaluation>> evaluation() override {
    const auto exact = exact_->ensure();
    if (!exact && exact.error().code == ErrorCode::kLimitExceeded) {
      return std::optional<PolicyEvaluation>();
    }
    CASEVAC_CHECK_OK(exact);
    CASEVAC_TRY(PolicyEvaluation e, evaluate_policy(exact_->model(),
                                                    greedy_policy(training_.learner(), exact_->model())));
    return std::optional<PolicyEvaluation>(e);
  }

 private:
  TabularConfig config_;
  TabularTraining training_;
  TabularGreedyPlayer player_;
  std::unique_ptr<ExactOptimum> exact_;
};

}  // namespace

Result<std::unique_ptr<SessionMethod>> make_tabular_method(const MethodContext& c) {
  const TabularConfig config =
      tabular_config(c.params.profile, c.scenario, c.params.epochs.value_or(1000));
  CASEVAC_CHECK_OK(check_rules(c.scenario, tabular_rules(c.scenario, config)));
  // The adaptor holds two Q tables (the shown trial's and a unit's), allocated up front.
  const uint64_t table = (uint64_t{c.scenario.all_rewards()} + 1) *
                         static_cast<uint64_t>(c.scenario.grid().cell_count()) * kActionCount *
                         sizeof(double);
  if (2 * table > c.optimum.options().max_bytes) {
    return Error{ErrorCode::kLimitExceeded,
                 "tabular: a Q table of " + in_quotes(c.scenario.name()) + " takes " +
                     memory_text(table) + " (2^rewards x cells x 4 values), and two (the shown "
                     "trial's and a unit's) exceed the limit of " +
                     memory_text(c.optimum.options().max_bytes) + ": use fewer rewards or a smaller grid"};
  }
  return std::unique_ptr<SessionMethod>(
      std::make_unique<TabularSessionMethod>(c.scenario, config, c.seed, c.optimum.options()));
}

}  // namespace casevac
