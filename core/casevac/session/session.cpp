#include "casevac/session/session.h"

#include <cmath>
#include <limits>

#include "casevac/learn/dqn.h"
#include "casevac/plan/online.h"
#include "casevac/plan/optimal_method.h"

namespace casevac {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kMaxEpochs = 10'000'000;  // as `casevac run --epochs`

// A shown game without a step cap stops after 10 n^2 steps (the header explains why).
Rules shown_game_rules(const Scenario& scenario, Rules rules) {
  if (!rules.step_cap) rules.step_cap = 10 * scenario.size() * scenario.size();
  return rules;
}

// The game itself, without a method's safety step cap: trials are scored and optima computed on
// it (as `casevac run`).
Rules uncapped(Rules rules) {
  rules.step_cap.reset();
  return rules;
}

// The UAV of `state` moved to every cell in turn: values[a] from `value_of(placed, a)` for legal
// moves, NaN otherwise; greedy from `choose(placed)`.
template <class ValueOf, class Choose>
ActionValues action_values_around(const Scenario& scenario, const State& state, ValueOf value_of,
                                  Choose choose) {
  const int cells = scenario.grid().cell_count();
  ActionValues out;
  out.values.resize(cells);
  out.greedy.resize(cells);
  for (int cell = 0; cell < cells; ++cell) {
    State placed = state;
    placed.agent = static_cast<int16_t>(cell);
    for (Action a : kActions) {
      const bool legal = has_action(scenario.legal_actions(cell), a);
      out.values[cell][static_cast<int>(a)] = legal ? value_of(placed, a) : kNaN;
    }
    out.greedy[cell] = choose(placed);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Tabular Q-learning: a trial trained epoch by epoch; shown games play its greedy policy.

class TabularGreedyPlayer final : public Method {
 public:
  explicit TabularGreedyPlayer(const TabularLearner& learner) : learner_(&learner) {}
  Action act(const State& state, Rng& /*rng*/) override {
    return learner_->greedy_action(state.collected, state.agent);
  }

 private:
  const TabularLearner* learner_;
};

class TabularSessionMethod final : public SessionMethod {
 public:
  TabularSessionMethod(const Scenario& scenario, const TabularConfig& config, uint64_t seed)
      : SessionMethod(scenario),
        config_(config),
        training_(scenario, config, seed),
        player_(training_.learner()),
        exact_(scenario, uncapped(training_.rules())) {}

  const Rules& rules() const override { return training_.rules(); }
  int epochs() const override { return config_.epochs; }
  int epochs_done() const override { return training_.learner().epochs_done(); }
  TrainingEpisode train_epoch(const StepObserver& on_step) override {
    return training_.run_epoch(on_step);
  }
  Method* player() override { return &player_; }

  Result<std::optional<ActionValues>> action_values(const State& state) override {
    const TabularLearner& learner = training_.learner();
    return std::optional<ActionValues>(action_values_around(
        scenario(), state,
        [&](const State& s, Action a) { return learner.q(s.collected, s.agent, a); },
        [&](const State& s) { return learner.greedy_action(s.collected, s.agent); }));
  }

  Result<std::optional<PolicyEvaluation>> evaluation() override {
    CASEVAC_CHECK_OK(exact_.ensure());
    CASEVAC_TRY(PolicyEvaluation e,
                evaluate_policy(exact_.model(), greedy_policy(training_.learner(), exact_.model())));
    return std::optional<PolicyEvaluation>(e);
  }

  Result<ReplicationUnit> replicate(uint64_t seed) override {
    CASEVAC_CHECK_OK(exact_.ensure());
    const double optimum = exact_.solution().expected_return;
    CASEVAC_TRY(const TabularTrial trial,
                run_tabular_trial(scenario(), config_, seed, exact_.model(), optimum));
    const double expected = trial.greedy.evaluation.expected_return;
    ReplicationUnit unit;
    unit.seed = seed;
    unit.success = trial.greedy.successful;
    unit.reward = std::isfinite(expected) ? expected : kNaN;
    unit.optimum = optimum;
    unit.steps = trial.steps;
    unit.outcome = unit.success ? "success" : "failure";
    return unit;
  }

 private:
  TabularConfig config_;
  TabularTraining training_;
  TabularGreedyPlayer player_;
  ExactOptimum exact_;
};

Result<std::unique_ptr<SessionMethod>> make_tabular(const MethodContext& c) {
  const TabularConfig config = tabular_config(c.params.profile, c.scenario, c.params.epochs);
  CASEVAC_CHECK_OK(check_rules(c.scenario, tabular_rules(c.scenario, config)));
  return std::unique_ptr<SessionMethod>(
      std::make_unique<TabularSessionMethod>(c.scenario, config, c.seed));
}

// ---------------------------------------------------------------------------------------------
// Deep Q-learning: a replication trained game by game; shown games play the network greedily
// (DqnPolicy, a copy of the network as it is when the game moves). A replication that stops at
// its first win (reference profile) is a trial of that many epochs.

class DqnSessionMethod final : public SessionMethod {
 public:
  DqnSessionMethod(const Scenario& scenario, const DqnConfig& config, uint64_t seed)
      : SessionMethod(scenario),
        config_(config),
        training_(scenario, config, seed),
        exact_(scenario, exact_rules(config)) {}

  const Rules& rules() const override { return config_.rules; }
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

  // The greedy network is a stationary policy of the exact model's states unless it chooses an
  // illegal move somewhere (D1's random substitute), which the evaluation cannot express.
  Result<std::optional<PolicyEvaluation>> evaluation() override {
    CASEVAC_CHECK_OK(prepare());
    CASEVAC_CHECK_OK(exact_.ensure());
    const ExactModel& model = exact_.model();
    std::vector<Action> policy(model.state_count());
    for (int s = 0; s < model.state_count(); ++s) {
      const State state = model.state_at(s);
      policy[s] = policy_->choose(state);
      if (!has_action(legal_action_mask(scenario(), state), policy[s])) {
        return std::optional<PolicyEvaluation>();
      }
    }
    CASEVAC_TRY(PolicyEvaluation e, evaluate_policy(model, policy));
    return std::optional<PolicyEvaluation>(e);
  }

  Result<std::string> network_json() const override {
    return save_mlp(loaded_ ? *loaded_ : training_.agent().network());
  }

  Result<Ok> load_network(std::string_view json) override {
    CASEVAC_TRY(Mlp network, load_mlp(json));
    const int cells = scenario().grid().cell_count();
    if (network.input_size() != cells || network.output_size() != kActionCount) {
      return invalid_input("network: has " + std::to_string(network.input_size()) + " inputs and " +
                           std::to_string(network.output_size()) + " outputs; this scenario needs " +
                           std::to_string(cells) + " and " + std::to_string(kActionCount));
    }
    loaded_ = std::move(network);
    policy_ = std::make_unique<DqnPolicy>(scenario(), config_, *loaded_);
    return Ok{};
  }

  // As a column of Tables 2 and 6: success = a won game; reward = the best game's return.
  Result<ReplicationUnit> replicate(uint64_t seed) override {
    CASEVAC_CHECK_OK(exact_.ensure());
    CASEVAC_TRY(const DqnReplication r, run_dqn_replication(scenario(), config_, seed));
    ReplicationUnit unit;
    unit.seed = seed;
    unit.success = r.success;
    unit.reward = r.best_total_reward;
    unit.optimum = exact_.solution().expected_return;
    unit.steps = r.steps;
    unit.outcome = r.success ? "success" : "failure";
    return unit;
  }

 private:
  static Rules exact_rules(const DqnConfig& config) {  // the game, without the trainer's cutoff
    Rules rules = uncapped(config.rules);
    rules.lose_below_score.reset();
    return rules;
  }

  DqnConfig config_;
  DqnTraining training_;
  ExactOptimum exact_;
  std::unique_ptr<DqnPolicy> policy_;
  int64_t policy_steps_ = -1;
  std::optional<Mlp> loaded_;  ///< a saved network, played instead of the trained one
};

Result<std::unique_ptr<SessionMethod>> make_dqn(const MethodContext& c) {
  DqnConfig config = dqn_config(c.params.profile, c.scenario);
  config.epochs = c.params.epochs;
  CASEVAC_CHECK_OK(check_dqn_config(c.scenario, config));
  return std::unique_ptr<SessionMethod>(std::make_unique<DqnSessionMethod>(c.scenario, config, c.seed));
}

// ---------------------------------------------------------------------------------------------
// The exact optimum: plays the optimal policy of the scenario's game.

class OptimumSessionMethod final : public SessionMethod {
 public:
  OptimumSessionMethod(const Scenario& scenario, ExactOptimum& optimum)
      : SessionMethod(scenario), rules_(default_rules(scenario)), optimum_(&optimum) {}

  const Rules& rules() const override { return rules_; }
  Result<Ok> prepare() override {
    CASEVAC_CHECK_OK(optimum_->ensure());
    if (!player_) player_ = std::make_unique<OptimalMethod>(optimum_->model(), optimum_->solution());
    return Ok{};
  }
  Method* player() override { return player_.get(); }

  Result<std::optional<ActionValues>> action_values(const State& state) override {
    CASEVAC_CHECK_OK(prepare());
    const ExactModel& model = optimum_->model();
    const ExactSolution& solution = optimum_->solution();
    if (model.horizon()) return std::optional<ActionValues>();  // values depend on t
    return std::optional<ActionValues>(action_values_around(
        scenario(), state,
        [&](const State& s, Action a) {
          double q = 0;
          for (const auto& t : model.transitions(model.index_of(s), a)) {
            q += t.probability * (t.reward + (t.next >= 0 ? solution.values[t.next] : 0.0));
          }
          return q;
        },
        [&](const State& s) { return solution.policy.at(model.index_of(s), 0, model.state_count()); }));
  }

  Result<std::optional<PolicyEvaluation>> evaluation() override {
    CASEVAC_CHECK_OK(prepare());
    if (optimum_->solution().policy.time_dependent) return std::optional<PolicyEvaluation>();
    CASEVAC_TRY(PolicyEvaluation e,
                evaluate_policy(optimum_->model(), optimum_->solution().policy.actions));
    return std::optional<PolicyEvaluation>(e);
  }

  Result<ReplicationUnit> replicate(uint64_t seed) override {
    CASEVAC_CHECK_OK(prepare());
    OptimalMethod optimal(optimum_->model(), optimum_->solution());
    Rng adversary = Rng::stream(seed, "adversary");
    Rng own = Rng::stream(seed, "method");
    const State end = play_episode(scenario(), rules_, optimal, adversary, own).final_state;
    ReplicationUnit unit;
    unit.seed = seed;
    unit.success = end.status == Status::kSuccess;
    unit.reward = end.score;
    unit.optimum = optimum_->solution().expected_return;
    unit.steps = end.t;
    unit.outcome = std::string(status_name(end.status));
    return unit;
  }

 private:
  Rules rules_;
  ExactOptimum* optimum_;
  std::unique_ptr<OptimalMethod> player_;
};

Result<std::unique_ptr<SessionMethod>> make_optimum(const MethodContext& c) {
  return std::unique_ptr<SessionMethod>(std::make_unique<OptimumSessionMethod>(c.scenario, c.optimum));
}

// ---------------------------------------------------------------------------------------------
// Online optimization: watches the adversaries for k steps, then plans every move with GLPK.
// A shown game estimates from the seed's "observation" stream, as `casevac run --method online
// --seed S` does; the overlays show the planner's estimate, forecast and plan.

class OnlineSessionMethod final : public SessionMethod {
 public:
  OnlineSessionMethod(const Scenario& scenario, const OnlineConfig& config,
                      TransitionEstimate estimate)
      : SessionMethod(scenario),
        config_(config),
        rules_(online_rules(scenario, config)),
        estimate_(std::move(estimate)),
        exact_(scenario, uncapped(rules_)) {}

  const Rules& rules() const override { return rules_; }
  Method* player() override { return planner_.get(); }
  void new_game() override {
    planner_ = std::make_unique<OnlinePlanner>(scenario(), config_, estimate_);
  }

  std::vector<double> forecast(const State& state, int steps) const override {
    return forecast_risk(scenario(), current_estimate(), state.adversaries, steps);
  }

  std::vector<PlannedStep> planned_path() const override {
    std::vector<PlannedStep> path;
    if (!planner_) return path;
    for (const auto& [t, cell] : planner_->last_plan().path) path.push_back({t, cell});
    return path;
  }

  std::vector<TransitionView> transitions() const override {
    const TransitionEstimate& estimate = current_estimate();
    std::vector<TransitionView> views;
    for (int k = 0; k < scenario().adversary_count(); ++k) {
      const Patrol& patrol = scenario().patrol(k);
      double seen = 0;
      for (double count : estimate.counts[k].weights) seen += count;
      views.push_back({patrol.territory(), estimate.matrix(k).weights,
                       exact_transitions(patrol).weights, static_cast<int>(seen)});
    }
    return views;
  }

  Result<ReplicationUnit> replicate(uint64_t seed) override {
    CASEVAC_CHECK_OK(exact_.ensure());
    CASEVAC_TRY(const Replication game,
                run_online_replication(scenario(), config_, std::nullopt, seed));
    ReplicationUnit unit;
    unit.seed = seed;
    unit.success = game.outcome == ReplicationOutcome::kSuccess;
    unit.reward = game.total_reward;
    unit.optimum = exact_.solution().expected_return;
    unit.steps = game.steps;
    unit.outcome = std::string(replication_outcome_name(game.outcome));
    return unit;
  }

 private:
  const TransitionEstimate& current_estimate() const {
    return planner_ ? planner_->estimate() : estimate_;
  }

  OnlineConfig config_;
  Rules rules_;
  TransitionEstimate estimate_;
  ExactOptimum exact_;
  std::unique_ptr<OnlinePlanner> planner_;
};

Result<std::unique_ptr<SessionMethod>> make_online(const MethodContext& c) {
  OnlineConfig config = online_config(c.params.profile, c.scenario);
  config.observations = c.params.observations;
  config.phi = c.params.phi;
  CASEVAC_CHECK_OK(check_online_config(config));
  CASEVAC_TRY(TransitionEstimate estimate,
              estimate_transitions(c.scenario, config.observations, config.observed, c.seed));
  return std::unique_ptr<SessionMethod>(
      std::make_unique<OnlineSessionMethod>(c.scenario, config, std::move(estimate)));
}

// ---------------------------------------------------------------------------------------------
// Manual play: the user chooses every move.

class ManualSessionMethod final : public SessionMethod {
 public:
  explicit ManualSessionMethod(const Scenario& scenario)
      : SessionMethod(scenario), rules_(default_rules(scenario)) {}
  const Rules& rules() const override { return rules_; }
  Method* player() override { return nullptr; }
  Result<ReplicationUnit> replicate(uint64_t /*seed*/) override {
    return invalid_input("manual play has no replications: choose a method");
  }

 private:
  Rules rules_;
};

Result<std::unique_ptr<SessionMethod>> make_manual(const MethodContext& c) {
  return std::unique_ptr<SessionMethod>(std::make_unique<ManualSessionMethod>(c.scenario));
}

// The registry: a method joins by giving its entry a factory.
constexpr std::array<MethodEntry, 5> kRegistry{{
    {"tabular", "Tabular Q-learning", true, true, false, true, &make_tabular},
    {"dqn", "Deep Q-learning (DQN)", true, true, false, true, &make_dqn},
    {"online", "Online optimization", false, true, true, true, &make_online},
    {"optimum", "Exact optimum", false, false, false, true, &make_optimum},
    {"manual", "Manual (you fly)", false, false, false, false, &make_manual},
}};

std::string available_names() {
  std::string names;
  for (const MethodEntry& entry : kRegistry) names += (names.empty() ? "" : ", ") + std::string(entry.name);
  return names;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

TrainingEpisode SessionMethod::train_epoch(const StepObserver& /*on_step*/) {
  CASEVAC_ASSERT(false && "train_epoch on a method without training");
  return {};
}

Result<std::optional<ActionValues>> SessionMethod::action_values(const State& /*state*/) {
  return std::optional<ActionValues>();
}

std::vector<double> SessionMethod::forecast(const State& state, int steps) const {
  return forecast_risk(scenario(), exact_estimate(scenario()), state.adversaries, steps);
}

Result<std::string> SessionMethod::network_json() const {
  return invalid_input("network: only the DQN has a network");
}

Result<Ok> SessionMethod::load_network(std::string_view /*json*/) {
  return invalid_input("network: only the DQN has a network");
}

Result<Ok> ExactOptimum::ensure() {
  if (solution_) return Ok{};
  CASEVAC_TRY(ExactModel model, ExactModel::build(*scenario_, rules_));
  CASEVAC_TRY(ExactSolution solution, solve_optimum(model));
  model_ = std::make_unique<ExactModel>(std::move(model));
  solution_ = std::make_unique<ExactSolution>(std::move(solution));
  return Ok{};
}

ReplicationSummary summarize_replications(std::span<const ReplicationUnit> units) {
  ReplicationSummary summary;
  summary.replications = static_cast<int>(units.size());
  double reward = 0;
  double regret = 0;
  for (const ReplicationUnit& unit : units) {
    if (!unit.success || std::isnan(unit.reward)) continue;
    ++summary.successes;
    reward += unit.reward;
    regret += unit.optimum - unit.reward;
  }
  summary.mean_reward = summary.successes ? reward / summary.successes : kNaN;
  summary.mean_regret = summary.successes ? regret / summary.successes : kNaN;
  return summary;
}

std::span<const MethodEntry> method_registry() { return kRegistry; }

const MethodEntry* find_method(std::string_view name) {
  for (const MethodEntry& entry : kRegistry) {
    if (entry.name == name) return &entry;
  }
  return nullptr;
}

Result<Ok> Session::load(std::string_view scenario_json) {
  CASEVAC_TRY(Scenario parsed, parse_scenario(scenario_json));
  return use_scenario(std::make_unique<const Scenario>(std::move(parsed)), movement_);
}

Result<Ok> Session::set_adversary(std::optional<Movement> movement) {
  if (!loaded_) {
    movement_ = movement;
    return Ok{};
  }
  return use_scenario(std::make_unique<const Scenario>(*loaded_), movement);
}

Result<Ok> Session::use_scenario(std::unique_ptr<const Scenario> loaded,
                                 std::optional<Movement> movement) {
  std::unique_ptr<const Scenario> played;
  if (movement) {
    CASEVAC_TRY(Scenario moved, with_movement(*loaded, *movement));
    played = std::make_unique<const Scenario>(std::move(moved));
  } else {
    played = std::make_unique<const Scenario>(*loaded);
  }
  auto optimum = std::make_unique<ExactOptimum>(*played, default_rules(*played));
  CASEVAC_TRY(auto method,
              entry_->create({*played, params_, seed_, *optimum}));
  method_.reset();  // it refers to the old scenario and optimum
  loaded_ = std::move(loaded);
  scenario_ = std::move(played);
  optimum_ = std::move(optimum);
  movement_ = movement;
  install(*entry_, params_, std::move(method));
  return Ok{};
}

Result<std::unique_ptr<SessionMethod>> Session::make_method(const MethodEntry& entry,
                                                            const MethodParams& params) const {
  if (!entry.create) {
    return invalid_input("method: '" + std::string(entry.name) + "' is not in this build");
  }
  if (params.epochs < 1 || params.epochs > kMaxEpochs) {
    return invalid_input("epochs: must be 1.." + std::to_string(kMaxEpochs) + " (got " +
                         std::to_string(params.epochs) + ")");
  }
  if (params.observations < 0) return invalid_input("observations: must be at least 0");
  if (!(params.phi >= 0) || !std::isfinite(params.phi)) {
    return invalid_input("phi: must be a finite number >= 0");
  }
  if (!scenario_) return std::unique_ptr<SessionMethod>();
  return entry.create({*scenario_, params, seed_, *optimum_});
}

Result<Ok> Session::set_method(std::string_view name, const MethodParams& params) {
  const MethodEntry* entry = find_method(name);
  if (!entry) {
    return invalid_input("method: unknown method '" + std::string(name) + "' (available: " +
                         available_names() + ")");
  }
  CASEVAC_TRY(auto method, make_method(*entry, params));
  install(*entry, params, std::move(method));
  return Ok{};
}

Result<Ok> Session::reset(uint64_t seed) {
  const uint64_t previous = seed_;
  seed_ = seed;
  auto method = make_method(*entry_, params_);
  if (!method) {
    seed_ = previous;
    return method.error();
  }
  install(*entry_, params_, std::move(method).value());
  return Ok{};
}

void Session::install(const MethodEntry& entry, const MethodParams& params,
                      std::unique_ptr<SessionMethod> method) {
  entry_ = &entry;
  params_ = params;
  method_ = std::move(method);
  replications_.clear();
  if (!scenario_) return;
  shown_rules_ = shown_game_rules(*scenario_, method_->rules());
  visits_.assign(scenario_->grid().cell_count(), 0);
  new_game();
}

void Session::new_game() {
  if (!scenario_) return;
  state_ = initial_state(*scenario_);
  adversary_rng_ = Rng::stream(seed_, "adversary");
  method_rng_ = Rng::stream(seed_, "method");
  method_->new_game();
}

Result<Ok> Session::ready() const {
  if (!scenario_) return invalid_input("no scenario loaded");
  return Ok{};
}

Result<std::vector<TrainingEpisode>> Session::train(int max_epochs) {
  CASEVAC_CHECK_OK(ready());
  if (!entry_->learns) {
    return invalid_input("method '" + std::string(entry_->name) + "' does not learn: nothing to train");
  }
  std::vector<TrainingEpisode> episodes;
  const StepObserver count_visits = [this](const State& before, Action, const StepResult& r) {
    if (before.t == 0) ++visits_[before.agent];
    ++visits_[r.next.agent];
  };
  while (static_cast<int>(episodes.size()) < max_epochs &&
         method_->epochs_done() < method_->epochs()) {
    episodes.push_back(method_->train_epoch(count_visits));
  }
  return episodes;
}

Result<StepResult> Session::step(std::optional<Action> action) {
  CASEVAC_CHECK_OK(ready());
  if (state_.status != Status::kOngoing) {
    return invalid_input("the game is over (" + std::string(status_name(state_.status)) +
                         "): reset to play again");
  }
  if (!action) CASEVAC_CHECK_OK(method_->prepare());
  Method* player = method_->player();
  StepResult result;
  if (action) {
    if (!has_action(legal_action_mask(*scenario_, state_), *action)) {
      return invalid_input("action '" + std::string(action_name(*action)) +
                           "' leaves the grid at " + to_string(scenario_->grid().cell(state_.agent)));
    }
    result = casevac::step(*scenario_, shown_rules_, state_, *action, adversary_rng_);
    if (player) player->observe(state_, *action, result);
  } else {
    if (!player) return invalid_input("manual play: choose a move (arrow keys or the move buttons)");
    result = play_step(*scenario_, shown_rules_, state_, *player, adversary_rng_, method_rng_).result;
  }
  if (state_.t == 0) ++visits_[state_.agent];
  ++visits_[result.next.agent];
  state_ = result.next;
  if (state_.status != Status::kOngoing && player) player->end_episode(state_);
  return result;
}

Result<OptimumSummary> Session::optimum() {
  CASEVAC_CHECK_OK(ready());
  CASEVAC_CHECK_OK(optimum_->ensure());
  return OptimumSummary{optimum_->solution().expected_return,
                        optimum_->solution().success_probability, optimum_->model().state_count()};
}

Result<std::optional<ActionValues>> Session::action_values() {
  CASEVAC_CHECK_OK(ready());
  return method_->action_values(state_);
}

std::vector<double> Session::forecast(int steps) const {
  return scenario_ ? method_->forecast(state_, steps) : std::vector<double>{};
}

std::vector<PlannedStep> Session::planned_path() const {
  return scenario_ ? method_->planned_path() : std::vector<PlannedStep>{};
}

std::vector<TransitionView> Session::transitions() const {
  return scenario_ ? method_->transitions() : std::vector<TransitionView>{};
}

Result<std::optional<PolicyEvaluation>> Session::evaluation() {
  CASEVAC_CHECK_OK(ready());
  return method_->evaluation();
}

uint64_t Session::replication_seed(int index) const {
  return derive_seed(seed_, "replication/" + std::to_string(index));
}

Result<ReplicationUnit> Session::replicate_next() {
  CASEVAC_CHECK_OK(ready());
  const int index = static_cast<int>(replications_.size());
  CASEVAC_TRY(ReplicationUnit unit, method_->replicate(replication_seed(index)));
  replications_.push_back(unit);
  return unit;
}

Result<std::string> Session::network_json() const {
  CASEVAC_CHECK_OK(ready());
  return method_->network_json();
}

Result<Ok> Session::load_network(std::string_view json) {
  CASEVAC_CHECK_OK(ready());
  CASEVAC_CHECK_OK(method_->load_network(json));
  new_game();
  return Ok{};
}

}  // namespace casevac
