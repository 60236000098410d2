// Tabular Q-learning as the front ends use it: a trial trained epoch by epoch (the page), or
// whole (a unit); shown games play its greedy policy.
#include <cmath>

#include "casevac/learn/tabular.h"
#include "casevac/methods/json_forms.h"
#include "casevac/methods/method_adaptor.h"

namespace casevac {
namespace {

using nlohmann::json;

// The table criteria's keys are null where they do not apply (a table over game states).
json to_json(const GreedyAssessment& a) {
  auto criterion = [&](bool TableCriteria::*field) {
    return a.table ? json(*a.table.*field) : json(nullptr);
  };
  return {{"evaluation", casevac::to_json(a.evaluation)},
          {"successful", a.successful},
          {"optimal", a.optimal},
          {"single_award", a.single_award},
          {"one_away_from_successful", criterion(&TableCriteria::one_away_from_successful)},
          {"one_away_from_optimal", criterion(&TableCriteria::one_away_from_optimal)},
          {"one_away_from_single_award", criterion(&TableCriteria::one_away_from_single_award)},
          {"printed_successful", criterion(&TableCriteria::printed_successful)},
          {"printed_single_award", criterion(&TableCriteria::printed_single_award)}};
}

// The improved profile's switches appear only when it is on, so that the reference and paper
// profiles' JSON stays as it was; epsilon_beta only when the harmonic decay it shapes is used.
json to_json(const TabularConfig& c) {
  json out{{"epochs", c.epochs},
           {"alpha", c.alpha},
           {"gamma", c.gamma},
           {"epsilon_start", c.epsilon_start},
           {"bootstrap_with_pre_step_level", c.bootstrap_with_pre_step_level},
           {"bootstrap_over_illegal_actions", c.bootstrap_over_illegal_actions},
           {"bootstrap_row_union", c.bootstrap_row_union},
           {"bootstrap_terminal_steps", c.bootstrap_terminal_steps},
           {"shared_random_coin", c.shared_random_coin},
           {"step_cap", optional_json(c.step_cap)}};
  if (!c.epsilon_linear_fraction) out["epsilon_beta"] = c.epsilon_beta;
  if (c.full_game_state) {
    out["full_game_state"] = true;
    out["alpha_decay"] = c.alpha_decay;
    out["epsilon_linear_fraction"] = optional_json(c.epsilon_linear_fraction);
  }
  return out;
}

// A trial without its episode log.
json to_json(const TabularTrial& t) {
  return {{"wins", t.wins},         {"optimal_wins", t.optimal_wins},
          {"captures", t.captures}, {"truncations", t.truncations},
          {"steps", t.steps},       {"greedy", t.greedy ? to_json(*t.greedy) : json(nullptr)}};
}

// One line of the trace.
json to_json(const TrainingEpisode& e) {
  return {{"epoch", e.epoch},
          {"epsilon", e.epsilon},
          {"steps", e.steps},
          {"return", e.score},
          {"outcome", status_name(e.status)}};
}

class TabularGreedyPlayer final : public Method {
 public:
  explicit TabularGreedyPlayer(const TabularLearner& learner) : learner_(&learner) {}
  Action act(const State& state, Rng& /*rng*/) override { return learner_->greedy_action(state); }

 private:
  const TabularLearner* learner_;
};

class TabularSessionMethod final : public MethodAdaptor {
 public:
  TabularSessionMethod(const Scenario& scenario, const TabularConfig& config, uint64_t seed,
                       const ExactOptimum& optimum)
      : MethodAdaptor(scenario),
        config_(config),
        seed_(seed),
        rules_(tabular_rules(scenario, config)),
        exact_(optimum.for_rules(uncapped(rules_))) {}

  const Rules& rules() const override { return rules_; }
  std::string config_json() const override { return dump(to_json(config_)); }

  Result<std::optional<double>> unit_optimum() const override { return exact_->expected_return(); }

  // A trial, its greedy policy scored exactly on the game without the safety step cap. Beyond the
  // exact model's limit the trial is unscored and the unit scored by one greedy game (success =
  // that game won, reward = its score), as an improved DQN unit is. The trace has a line per epoch,
  // and on the learning curve's epochs of a scored trial the greedy policy's exact evaluation
  // ("greedy": null when its sweeps did not converge within kCurveSweeps).
  Result<UnitOutcome> run_unit(uint64_t seed, const UnitHooks& hooks) const override {
    const auto exact = exact_->ensure();
    if (!exact && exact.error().code != ErrorCode::kLimitExceeded) return exact.error();
    const TabularEpochObserver on_epoch = [&](const TabularTraining& training) {
      const TrainingEpisode& episode = training.last_episode();
      if (hooks.trace) {
        json line = to_json(episode);
        if (exact && is_curve_epoch(training)) {
          ExactOptions options;
          options.max_sweeps = kCurveSweeps;
          const auto greedy = evaluate_greedy(training.learner(), exact_->model(), options);
          line["greedy"] = greedy.ok() ? casevac::to_json(*greedy) : json(nullptr);
        }
        hooks.trace(dump(line));
      }
      if (hooks.progress) {
        hooks.progress({episode.epoch + 1, config_.epochs, training.trial().steps});
      }
    };
    TabularTrial trial;
    std::optional<State> greedy_game;  // beyond the exact model: the trial's one greedy game
    if (exact) {
      CASEVAC_TRY(trial, run_tabular_trial(scenario(), config_, seed, exact_->model(),
                                           exact_->solution().expected_return, on_epoch));
    } else {
      CASEVAC_TRY(const TabularTraining training,
                  train_tabular_trial(scenario(), config_, seed, on_epoch));
      trial = training.trial();
      greedy_game = play_greedy_game(training.learner(), seed);
    }
    UnitOutcome unit;
    unit.seed = seed;
    unit.steps = trial.steps;
    unit.training_games = config_.epochs;
    const json record = to_json(trial);
    unit.record = dump(record);
    json report = {{"config", to_json(config_)}, {"exact_optimum", nullptr}, {"trial", record}};
    if (!trial.greedy) {  // scored by its greedy game: success = won, reward = its score
      score_by_game(*greedy_game, unit);
      report["unscored"] = exact.error().message;
      report["greedy_game"] = {{"outcome", outcome_name(unit)},
                               {"reward", greedy_game->score},
                               {"steps", greedy_game->t}};
      unit.report = dump(report);
      return unit;
    }
    score_by_policy(trial.greedy->evaluation, unit);
    unit.optimum = exact_->solution().expected_return;
    report["exact_optimum"] = *unit.optimum;
    unit.report = dump(report);
    return unit;
  }

  int epochs() const override { return config_.epochs; }
  int epochs_done() const override { return shown_ ? shown_->training.learner().epochs_done() : 0; }
  TrainingEpisode train_epoch(const StepObserver& on_step) override {
    return shown().training.run_epoch(on_step);
  }
  Method* player() override { return &shown().player; }

  Result<std::optional<ActionValues>> action_values(const State& state) override {
    const TabularLearner& learner = shown().training.learner();
    return std::optional<ActionValues>(action_values_around(
        scenario(), state, [&](const State& s, Action a) { return learner.q(s, a); },
        [&](const State& s) { return learner.greedy_action(s); }));
  }

  Result<std::optional<PolicyEvaluation>> evaluation() override {
    const auto exact = exact_->ensure();
    if (!exact && exact.error().code == ErrorCode::kLimitExceeded) {
      return std::optional<PolicyEvaluation>();
    }
    CASEVAC_CHECK_OK(exact);
    CASEVAC_TRY(PolicyEvaluation e, evaluate_greedy(shown().training.learner(), exact_->model()));
    return std::optional<PolicyEvaluation>(e);
  }

 private:
  // One game of the learner's greedy policy from the initial state, adversaries from stream
  // "greedy/adversary" of the unit seed, under the trial's rules (capped as a shown game is).
  State play_greedy_game(const TabularLearner& learner, uint64_t seed) const {
    TabularGreedyPlayer player(learner);
    Rng adversary = Rng::stream(seed, "greedy/adversary");
    Rng unused = Rng::stream(seed, "greedy/method");
    return play_episode(scenario(), shown_game_rules(scenario(), rules_), player, adversary, unused)
        .final_state;
  }

  // The shown trial (the page's: trained epoch by epoch, played greedily), made when first used:
  // replicate's units train tables of their own, and a table of a large game takes gigabytes.
  struct ShownTrial {
    ShownTrial(const Scenario& scenario, const TabularConfig& config, uint64_t seed)
        : training(scenario, config, seed), player(training.learner()) {}
    TabularTraining training;
    TabularGreedyPlayer player;
  };
  ShownTrial& shown() {
    if (!shown_) shown_ = std::make_unique<ShownTrial>(scenario(), config_, seed_);
    return *shown_;
  }

  TabularConfig config_;
  uint64_t seed_;
  Rules rules_;
  std::unique_ptr<ExactOptimum> exact_;
  std::unique_ptr<ShownTrial> shown_;
};

}  // namespace

std::span<const RecordField> tabular_record_fields() {
  using F = RecordField;
  static constexpr RecordField kFields[] = {
      {"/wins", F::kNumber},
      {"/optimal_wins", F::kNumber},
      {"/steps", F::kNumber},
      {"/greedy/evaluation/success_probability", F::kNumber},
      {"/greedy/evaluation/reward_probability", F::kNumber},
      {"/greedy/evaluation/expected_return", F::kNumber, F::kRequired, true},
      {"/greedy/successful", F::kBoolean},
      {"/greedy/optimal", F::kBoolean},
      {"/greedy/single_award", F::kBoolean},
      // The table's criteria of the reference and paper profiles: null in the improved profile,
      // whose table is over whole game states (README, Tables 1 and 5).
      {"/greedy/one_away_from_successful", F::kBoolean, F::kRequired, true},
      {"/greedy/one_away_from_optimal", F::kBoolean, F::kRequired, true},
      {"/greedy/one_away_from_single_award", F::kBoolean, F::kRequired, true},
      {"/greedy/printed_successful", F::kBoolean, F::kRequired, true},
      {"/greedy/printed_single_award", F::kBoolean, F::kRequired, true}};
  return kFields;
}

int tabular_default_epochs(Profile profile, const Scenario& scenario) {
  return profile == Profile::kImproved ? improved_tabular_epochs(scenario) : 1000;
}

Result<std::unique_ptr<MethodAdaptor>> make_tabular_method(const MethodContext& c) {
  const int epochs = c.params.epochs.value_or(tabular_default_epochs(c.params.profile, c.scenario));
  const TabularConfig config = tabular_config(c.params.profile, c.scenario, epochs);
  CASEVAC_CHECK_OK(check_rules(c.scenario, tabular_rules(c.scenario, config)));
  // The adaptor may hold two Q tables at once (the shown trial's and a unit's).
  const uint64_t rows = tabular_table_rows(c.scenario, config);
  const uint64_t per_row = tabular_bytes_per_row(config);
  const uint64_t limit = c.optimum.options().max_bytes;
  if (rows > limit / (2 * per_row)) {
    const std::string shape = config.full_game_state ? "game states" : "2^rewards x cells";
    return Error{ErrorCode::kLimitExceeded,
                 "tabular: a Q table of " + in_quotes(c.scenario.name()) + " has " +
                     std::to_string(rows) + " rows (" + shape + ") of " + std::to_string(per_row) +
                     " bytes, and two (the shown trial's and a unit's) exceed the limit of " +
                     memory_text(limit) + ": use fewer rewards or adversaries, or a smaller grid"};
  }
  return std::unique_ptr<MethodAdaptor>(
      std::make_unique<TabularSessionMethod>(c.scenario, config, c.seed, c.optimum));
}

}  // namespace casevac
