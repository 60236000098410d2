#include "casevac/learn/tabular.h"

#include <algorithm>
#include <cmath>

namespace casevac {
namespace {

constexpr double kOptimalTolerance = 1e-6;

bool all_patrols_are_loops(const Scenario& scenario) {
  for (int k = 0; k < scenario.adversary_count(); ++k) {
    if (!scenario.patrol(k).is_loop()) return false;
  }
  return true;
}

uint32_t level_of(const State& state) {
  return state.collected;
}

}  // namespace

double reference_epsilon_beta(int epochs) {
  if (epochs == 1000) return 45'000'000.0;
  if (epochs == 2500) return 1'000'000'000.0;
  if (epochs == 5000) return 4'500'000'000.0;
  const double scale = epochs / 1000.0;
  return 45'000'000.0 * scale * scale * scale;
}

int paper_tabular_step_cap(const Scenario& scenario) {
  return 10 * scenario.size() * scenario.size();
}

int improved_tabular_epochs(const Scenario& scenario) {
  return scenario.grid().cell_count() <= 25 ? 5000 : 20000;
}

TabularConfig tabular_config(Profile profile, const Scenario& scenario, int epochs) {
  TabularConfig config;
  config.epochs = epochs;
  config.epsilon_beta = reference_epsilon_beta(epochs);
  if (profile == Profile::kImproved) {
    // The method as a practitioner would build it (issue 15). Schedule chosen by scoring the
    // final greedy policy exactly (5 seeds each) on paper-9x9 random and counterclockwise and
    // on ace, then checked on every scenario and movement (README, "Improved tabular profile"):
    //  - learning rate: a decaying rate alpha / n^0.8 per entry where adversaries move at
    //    random (a sample mean of noisy targets). Final expected return on 9x9 random
    //    (optimum 470.25, aim >= 467.90), 5 seeds: 10,000 epochs, epsilon over 50%: n^-1 (the
    //    plain sample mean) 467.6-468.8, n^-0.8 467.7-469.0, 10/(9+n) 465.8-467.3 (3 seeds);
    //    epsilon over 80%: n^-0.8 468.3-468.9, n^-0.6 467.7-468.9; 20,000 epochs, over 80%:
    //    n^-0.8 468.7-469.4, n^-0.6 468.3-469.2, all within 0.5%; n^-0.5 (over 90%) 466.4-468.3.
    //    Where every adversary is deterministic the target of an update is exact given the
    //    next row, so alpha stays 1 (the last target wins): on 9x9 counterclockwise (optimum
    //    475, aim >= 472.63) at 20,000 epochs n^-0.8 left one seed of five at 471 and n^-0.6
    //    three at 469-471 (stale early estimates fade slowly); alpha = 1 reached 475 on all.
    //  - exploration: epsilon from 1 down linearly to 0 over the first 80% of the epochs, then
    //    greedy. On 9x9 random at 10,000 epochs (n^-0.8) 50% gave 467.7-469.0 and 80%
    //    468.3-468.9; with the sample mean 30% gave 464.5-467.2 (3 seeds); 95% was no better
    //    on counterclockwise.
    //  - Q starts at 0: an optimistic start (500) left greedy loops on 9x9 (expected return
    //    -inf) at 10,000 epochs.
    //  - undiscounted (gamma 1): the game's return is undiscounted and every policy that
    //    matters ends; training games are truncated at 10 n^2 steps and bootstrapped there.
    config.gamma = 1.0;
    config.alpha = 1.0;
    config.alpha_decay = scenario.is_stochastic() ? kImprovedAlphaDecay : 0.0;
    config.full_game_state = true;
    config.epsilon_start = 1.0;
    config.epsilon_linear_fraction = kImprovedEpsilonFraction;
  }
  // The paper's bootstrap, coin and step cap, which the improved profile builds on.
  if (profile == Profile::kPaper || profile == Profile::kImproved) {
    config.bootstrap_with_pre_step_level = false;
    config.bootstrap_over_illegal_actions = false;
    config.bootstrap_row_union = false;
    config.bootstrap_terminal_steps = false;
    config.shared_random_coin = false;
    config.step_cap = paper_tabular_step_cap(scenario);
  }
  return config;
}

Rules tabular_rules(const Scenario& scenario, const TabularConfig& config) {
  Rules rules = default_rules(scenario);
  rules.shared_random_coin =
      config.shared_random_coin && scenario.is_stochastic() && all_patrols_are_loops(scenario);
  if (config.step_cap) rules.step_cap = config.step_cap;
  return rules;
}

uint64_t tabular_table_rows(const Scenario& scenario, const TabularConfig& config) {
  return config.full_game_state ? game_state_count(scenario)
                                : (uint64_t{scenario.all_rewards()} + 1) *
                                      static_cast<uint64_t>(scenario.grid().cell_count());
}

uint64_t tabular_bytes_per_row(const TabularConfig& config) {
  return kActionCount * (sizeof(double) + (config.alpha_decay != 0 ? sizeof(uint32_t) : 0));
}

TabularLearner::TabularLearner(const Scenario& scenario, const TabularConfig& config)
    : scenario_(&scenario),
      config_(config),
      cells_(scenario.grid().cell_count()),
      q_(static_cast<std::size_t>(tabular_table_rows(scenario, config)) * kActionCount, 0.0),
      row_max_(config.bootstrap_row_union
                   ? (static_cast<std::size_t>(scenario.all_rewards()) + 1) * scenario.size()
                   : 0,
               0.0),
      updates_(config.alpha_decay != 0 ? q_.size() : 0, 0),
      epsilon_(config.epsilon_start) {
  CASEVAC_ASSERT(!(config.full_game_state && config.bootstrap_row_union));
}

// act and observe are inlined into the training loop (run_epoch), which calls them on every step
// (about 5% of a 9x9 random trial's time, measured).
[[gnu::always_inline]] inline Action TabularLearner::act(const State& state, Rng& rng) {
  const uint8_t legal = scenario_->legal_actions(state.agent);
  if (rng.uniform01() < epsilon_) {
    return random_action(legal, rng);
  }
  const double* values = &q_[slot(state, Action::kUp)];
  double best = -INFINITY;
  uint8_t ties = 0;  // the legal actions with the best value so far
  for (int a = 0; a < kActionCount; ++a) {
    if (!((legal >> a) & 1)) continue;
    if (values[a] > best) {
      best = values[a];
      ties = static_cast<uint8_t>(1u << a);
    } else if (values[a] == best) {
      ties = static_cast<uint8_t>(ties | (1u << a));
    }
  }
  const int count = action_count(ties);  // a single best action needs no draw
  return nth_action(ties, count == 1 ? 0 : static_cast<int>(rng.uniform_int(count)));
}

inline double TabularLearner::bootstrap(uint32_t level, const State& next) const {
  const int cell = next.agent;
  if (config_.bootstrap_row_union) {  // rows r' and c' of the level (the grid is square)
    const int size = scenario_->size();
    const double* rows = &row_max_[static_cast<std::size_t>(level) * size];
    return std::max(rows[cell / size], rows[cell % size]);
  }
  const uint8_t allowed =
      config_.bootstrap_over_illegal_actions ? uint8_t{0b1111} : scenario_->legal_actions(cell);
  const double* values = &q_[row(level, next)];
  double best = -INFINITY;
  for (Action a : kActions) {
    if (has_action(allowed, a)) best = std::max(best, values[static_cast<int>(a)]);
  }
  return best;
}

[[gnu::always_inline]] inline void TabularLearner::observe(const State& before, Action action,
                                                           const StepResult& result) {
  const uint32_t level = level_of(before);
  double target = result.reward;
  if (!result.terminated || config_.bootstrap_terminal_steps) {
    const uint32_t next_level =
        config_.bootstrap_with_pre_step_level ? level : level_of(result.next);
    target += config_.gamma * bootstrap(next_level, result.next);
  }
  const std::size_t at = slot(before, action);
  store(at, q_[at] + learning_rate(at) * (target - q_[at]));
}

inline double TabularLearner::learning_rate(std::size_t slot) {
  if (updates_.empty()) return config_.alpha;
  const double n = ++updates_[slot];
  return config_.alpha_decay == 1 ? config_.alpha / n
                                  : config_.alpha * std::pow(n, -config_.alpha_decay);
}

inline void TabularLearner::store(std::size_t slot, double value) {
  const double old = q_[slot];
  q_[slot] = value;
  if (row_max_.empty()) return;
  const std::size_t row_length = static_cast<std::size_t>(scenario_->size()) * kActionCount;
  const std::size_t row = slot / row_length;  // level * size + grid row
  double& best = row_max_[row];
  if (value >= best) {
    best = value;
  } else if (old == best) {  // the row's max went down: find the new one
    const double* values = &q_[row * row_length];
    best = *std::max_element(values, values + row_length);
  }
}

void TabularLearner::set_q(const State& state, Action action, double value) {
  store(slot(state, action), value);
}

void TabularLearner::end_episode(const State& /*final_state*/) {
  ++epochs_done_;
  const double n = epochs_done_;
  if (config_.epsilon_linear_fraction) {
    const double span = *config_.epsilon_linear_fraction * config_.epochs;
    epsilon_ = config_.epsilon_start * std::max(0.0, 1.0 - n / span);
  } else {
    epsilon_ /= 1.0 + n * n / (config_.epsilon_beta + n);
  }
}

namespace {

// argmax of `state`'s Q over the actions of `mask`, ties to the lowest action id.
Action argmax(const TabularLearner& learner, const State& state, uint8_t mask) {
  Action best = nth_action(mask, 0);
  for (Action a : kActions) {
    if (has_action(mask, a) && learner.q(state, a) > learner.q(state, best)) best = a;
  }
  return best;
}

// One action per model state.
template <class Choose>
std::vector<Action> policy_over(const ExactModel& model, Choose&& choose) {
  std::vector<Action> policy(model.state_count());
  for (int s = 0; s < model.state_count(); ++s) policy[s] = choose(model.state_at(s));
  return policy;
}

}  // namespace

Action TabularLearner::greedy_action(const State& state) const {
  return argmax(*this, state, scenario_->legal_actions(state.agent));
}

Action TabularLearner::printed_action(const State& state) const {
  return argmax(*this, state, 0b1111);
}

std::vector<Action> greedy_policy(const TabularLearner& learner, const ExactModel& model) {
  return policy_over(model, [&](const State& s) { return learner.greedy_action(s); });
}

namespace {

struct Verdict {
  bool successful;
  bool optimal;
  bool single_award;
};

Verdict verdict_of(const PolicyEvaluation& e, double optimum) {
  return {e.success_probability >= kSuccessfulPolicy,
          e.always_terminates && std::abs(e.expected_return - optimum) <= kOptimalTolerance,
          e.reward_probability >= kSuccessfulPolicy};
}

// The (flag level, cell) states the policy visits from the start, each as the list of model
// states that share it (they differ only in the adversaries' cells), in ascending key order.
std::vector<std::vector<int>> visited_tabular_states(const ExactModel& model,
                                                     const std::vector<Action>& policy) {
  const int cells = model.scenario().grid().cell_count();
  auto key_of = [&](int s) {
    const State state = model.state_at(s);
    return static_cast<std::size_t>(level_of(state)) * cells + state.agent;
  };
  const std::size_t keys = (static_cast<std::size_t>(model.scenario().all_rewards()) + 1) * cells;
  std::vector<bool> seen(model.state_count(), false);
  std::vector<int> group(keys, -1);
  std::vector<int> frontier{model.start()};
  seen[model.start()] = true;
  while (!frontier.empty()) {
    const int s = frontier.back();
    frontier.pop_back();
    group[key_of(s)] = 0;
    for (const auto& t : model.transitions(s, policy[s])) {
      if (t.next >= 0 && !seen[t.next]) {
        seen[t.next] = true;
        frontier.push_back(t.next);
      }
    }
  }
  int count = 0;
  for (int& g : group) g = g == 0 ? count++ : -1;
  std::vector<std::vector<int>> groups(count);
  for (int s = 0; s < model.state_count(); ++s) {
    if (const int g = group[key_of(s)]; g >= 0) groups[g].push_back(s);
  }
  return groups;
}

// Sets the one-Q-value-away properties `base` lacks: tries every single change of the greedy
// policy on the (flag level, cell) states it visits.
Result<Ok> find_one_away(const ExactModel& model, double optimum, const std::vector<Action>& policy,
                         const Verdict& base, TableCriteria& criteria) {
  if (base.successful && base.optimal && base.single_award) return Ok{};
  std::vector<Action> changed = policy;
  for (const std::vector<int>& group : visited_tabular_states(model, policy)) {
    const Action current = policy[group.front()];
    for (Action a : kActions) {
      if (a == current || !model.legal(group.front(), a)) continue;
      for (int s : group) changed[s] = a;
      CASEVAC_TRY(const PolicyEvaluation e, evaluate_policy(model, changed));
      const Verdict v = verdict_of(e, optimum);
      criteria.one_away_from_successful |= !base.successful && v.successful;
      criteria.one_away_from_optimal |= !base.optimal && v.optimal;
      criteria.one_away_from_single_award |= !base.single_award && v.single_award;
    }
    for (int s : group) changed[s] = current;
  }
  return Ok{};
}

// Where the printed arrows (T7) lead from the start. A table over flag levels and cells cannot
// see the adversaries, so its path does not depend on them (a capture only cuts it short).
struct PrintedPath {
  bool exits = false;     ///< reaches the exit with every reward, every arrow on the grid
  bool collects = false;  ///< collects a reward before any arrow points off the grid
};

PrintedPath follow_printed_arrows(const ExactModel& model, const TabularLearner& learner) {
  const Scenario& scenario = model.scenario();
  const int cells = scenario.grid().cell_count();
  std::vector<bool> seen((static_cast<std::size_t>(scenario.all_rewards()) + 1) * cells, false);
  PrintedPath path;
  State state = initial_state(scenario);
  while (state.status == Status::kOngoing) {
    const std::size_t key = static_cast<std::size_t>(level_of(state)) * cells + state.agent;
    if (seen[key]) break;  // a loop
    seen[key] = true;
    const int next = scenario.move(state.agent, learner.printed_action(state));
    if (next < 0) break;  // an arrow off the grid
    const StepResult result = resolve_step(scenario, model.rules(), state, next, kNoAdversaries);
    path.collects |= (result.events & kEventCollected) != 0;
    path.exits = result.next.status == Status::kSuccess;
    state = result.next;
  }
  return path;
}

// The printed policy scored like the greedy one, wherever its path stays on the grid: the
// printed arrows there, the greedy ones off the path (never reached).
Result<Ok> score_printed(const ExactModel& model, double optimum, const TabularLearner& learner,
                         const std::vector<Action>& greedy, TableCriteria& criteria) {
  const PrintedPath path = follow_printed_arrows(model, learner);
  if (!path.exits && !path.collects) return Ok{};
  std::vector<Action> playable = greedy;
  for (int s = 0; s < model.state_count(); ++s) {
    const Action printed = learner.printed_action(model.state_at(s));
    if (model.legal(s, printed)) playable[s] = printed;
  }
  CASEVAC_TRY(const PolicyEvaluation e, evaluate_policy(model, playable));
  const Verdict v = verdict_of(e, optimum);
  criteria.printed_successful = path.exits && v.successful;
  criteria.printed_single_award = path.collects && v.single_award;
  return Ok{};
}

}  // namespace

Result<GreedyAssessment> assess_greedy_policy(const ExactModel& model, double optimum,
                                              const TabularLearner& learner) {
  const std::vector<Action> policy = greedy_policy(learner, model);
  GreedyAssessment assessment;
  CASEVAC_TRY(assessment.evaluation, evaluate_policy(model, policy));
  const Verdict base = verdict_of(assessment.evaluation, optimum);
  assessment.successful = base.successful;
  assessment.optimal = base.optimal;
  assessment.single_award = base.single_award;
  if (learner.config().full_game_state) return assessment;
  TableCriteria criteria;
  CASEVAC_CHECK_OK(find_one_away(model, optimum, policy, base, criteria));
  CASEVAC_CHECK_OK(score_printed(model, optimum, learner, policy, criteria));
  assessment.table = criteria;
  return assessment;
}

TabularTraining::TabularTraining(const Scenario& scenario, const TabularConfig& config,
                                 uint64_t seed)
    : scenario_(&scenario),
      config_(config),
      rules_(tabular_rules(scenario, config)),
      learner_(scenario, config),
      adversary_(Rng::stream(seed, "adversary")),
      exploration_(Rng::stream(seed, "exploration")),
      shortest_(shortest_route(scenario).lower) {}

const TrainingEpisode& TabularTraining::run_epoch(const StepObserver& on_step) {
  CASEVAC_ASSERT(!finished());
  const double epsilon = learner_.epsilon();
  const int epoch = learner_.epochs_done();
  const State end =
      play_episode(*scenario_, rules_, learner_, adversary_, exploration_, on_step).final_state;
  last_ = {epoch, epsilon, end.t, end.score, end.status};
  trial_.steps += end.t;
  trial_.wins += end.status == Status::kSuccess;
  trial_.optimal_wins += end.status == Status::kSuccess && end.t == shortest_;
  trial_.captures += end.status == Status::kCaptured;
  trial_.truncations += end.status == Status::kTruncated;
  return last_;
}

Result<TabularTraining> train_tabular_trial(const Scenario& scenario, const TabularConfig& config,
                                            uint64_t seed, const TabularEpochObserver& on_epoch) {
  CASEVAC_CHECK_OK(check_rules(scenario, tabular_rules(scenario, config)));
  TabularTraining training(scenario, config, seed);
  while (!training.finished()) {
    training.run_epoch();
    if (on_epoch) on_epoch(training);
  }
  return training;
}

Result<TabularTrial> run_tabular_trial(const Scenario& scenario, const TabularConfig& config,
                                       uint64_t seed, const ExactModel& model, double optimum,
                                       const TabularEpochObserver& on_epoch) {
  CASEVAC_TRY(const TabularTraining training,
              train_tabular_trial(scenario, config, seed, on_epoch));
  TabularTrial trial = training.trial();
  CASEVAC_TRY(trial.greedy, assess_greedy_policy(model, optimum, training.learner()));
  return trial;
}

int curve_interval(int epochs) {
  return std::max(1, epochs / 100);
}

bool is_curve_epoch(const TabularTraining& training) {
  const int done = training.learner().epochs_done();
  return training.finished() || done % curve_interval(training.learner().config().epochs) == 0;
}

Result<PolicyEvaluation> evaluate_greedy(const TabularLearner& learner, const ExactModel& model,
                                         const ExactOptions& options) {
  return evaluate_policy(model, greedy_policy(learner, model), options);
}

}  // namespace casevac
