// Epsilon-greedy tabular Q-learning (the paper's "epsilon-greedy Tabular Q-Learning Method";
// spec section 3) and the exact scoring of its trials (Tables 1 and 5).
//
// The Q table is indexed by (flag level, UAV cell, action), the flag level being the collected
// mask (5x5: 0 or 1; 9x9: 0-3, bit 0 = the first reward of the scenario). The adversaries are not
// part of the state (T8), so a learned policy cannot react to a random adversary.
//
//   Q(L,s,a) <- Q(L,s,a) + alpha [ r + gamma max_a' Q(L',s',a') - Q(L,s,a) ]
//
// with epsilon decayed after every epoch by the harmonic rule eps_n = eps_{n-1} / (1 +
// n^2/(beta+n)). What L', the max and terminal steps mean is what the profiles disagree on (T2-T4,
// T9): the authors' max reads every cell of rows r' and c' of the level, not the next cell (T9).
#pragma once

#include <functional>
#include <optional>
#include <vector>

#include "casevac/game/exact.h"
#include "casevac/game/method.h"
#include "casevac/game/profile.h"

namespace casevac {

struct TabularConfig {
  int epochs = 1000;
  double alpha = 0.99;  ///< learning rate (named `beta` in the authors' code, T5)
  double gamma = 0.99;
  double epsilon_start = 1.0;
  double epsilon_beta = 45'000'000;  ///< beta of the harmonic decay (spec 3.3)
  /// T2: the bootstrap reads the flag level before the step (the post-flag value never
  /// propagates back to pre-flag states); false: the level after the step, as the equation says.
  bool bootstrap_with_pre_step_level = true;
  /// T3: the max runs over all four actions, illegal ones included (they stay 0); false: legal
  /// only.
  bool bootstrap_over_illegal_actions = true;
  /// T9 (contains T3, which it makes moot): numpy's `np.max(Q[L, (r', c')])` reads the tuple as two
  /// row indices, so the max runs over every cell of rows r' and c' of the level, all four actions,
  /// instead of the four actions of the next cell (r', c'); false: the next cell's actions.
  bool bootstrap_row_union = true;
  /// T4: terminal transitions (win, capture) bootstrap like any other; false: target = r.
  bool bootstrap_terminal_steps = true;
  /// E3: random adversaries share one coin per step (the tabular code); false: independent.
  bool shared_random_coin = true;
  /// T1: no step cap in the authors' code (episodes end only on capture or win).
  std::optional<int> step_cap;
  /// T8 off: the table's state is the whole game state the exact model enumerates (UAV cell,
  /// every adversary's cell, the collected rewards); false: (flag level, UAV cell), as the
  /// authors'. Needs bootstrap_row_union off (rows of a flag level exist only without adversaries).
  bool full_game_state = false;
  /// The n-th update of an entry uses the learning rate alpha / n^alpha_decay (0: alpha always).
  double alpha_decay = 0;
  /// When set, epsilon falls linearly from epsilon_start to 0 over this fraction of the epochs
  /// (then stays 0) instead of the harmonic decay.
  std::optional<double> epsilon_linear_fraction;
};

/// Beta of the authors' files for an epoch count (spec 3.3): 1000 -> 4.5e7, 2500 -> 1e9,
/// 5000 -> 4.5e9. Other counts scale 4.5e7 by (epochs/1000)^3, keeping the final epsilon of the
/// 1000-epoch schedule.
double reference_epsilon_beta(int epochs);

/// The paper profile's step cap: 10 * size^2 steps (250 on 5x5, 810 on 9x9), a truncation that
/// only stops the endless cycling of the authors' uncapped runs.
int paper_tabular_step_cap(const Scenario& scenario);

/// The improved profile's learning-rate decay where adversaries move at random, and the fraction
/// of the epochs over which its epsilon falls to 0 (tabular.cpp says what was tried).
inline constexpr double kImprovedAlphaDecay = 0.8;
inline constexpr double kImprovedEpsilonFraction = 0.8;

/// The improved profile's training budget: 5,000 epochs on 5x5 (25 cells or fewer), 20,000 on
/// larger grids (9x9, ace), where its greedy policy reached the aim on every seed measured.
int improved_tabular_epochs(const Scenario& scenario);

/// The `reference` (authors' code), `paper` or `improved` configuration for `epochs` epochs.
TabularConfig tabular_config(Profile profile, const Scenario& scenario, int epochs);

/// The game rules a configuration trains on (shared coin only where the territories are loops).
Rules tabular_rules(const Scenario& scenario, const TabularConfig& config);

/// The rows of a learner's table: one per (flag level, cell), or one per game state
/// (full_game_state; saturating like game_state_count). Each row holds tabular_bytes_per_row.
uint64_t tabular_table_rows(const Scenario& scenario, const TabularConfig& config);
uint64_t tabular_bytes_per_row(const TabularConfig& config);

/// The Q-learner, played through the episode loop.
class TabularLearner final : public Method {
 public:
  TabularLearner(const Scenario& scenario, const TabularConfig& config);

  Action act(const State& state, Rng& rng) override;
  void observe(const State& before, Action action, const StepResult& result) override;
  void end_episode(const State& final_state) override;

  const TabularConfig& config() const { return config_; }
  /// Epsilon of the coming epoch.
  double epsilon() const { return epsilon_; }
  int epochs_done() const { return epochs_done_; }
  /// Q of `action` in the table's state of `state` (its flag level and UAV cell, or the whole
  /// game state).
  double q(const State& state, Action action) const { return q_[slot(state, action)]; }
  /// Sets one Q-value (a hand-built table).
  void set_q(const State& state, Action action, double value);
  /// argmax over legal actions, ties to the lowest action id.
  Action greedy_action(const State& state) const;
  /// The policy as the authors printed it (T7): argmax over all four actions, illegal ones
  /// included, the first index winning ties.
  Action printed_action(const State& state) const;

 private:
  /// The first slot of `state`'s row of the table, read at flag level `level`.
  std::size_t row(uint32_t level, const State& state) const {
    const std::size_t index = config_.full_game_state
                                  ? static_cast<std::size_t>(game_state_index(
                                        *scenario_, level, state.agent, state.adversaries))
                                  : static_cast<std::size_t>(level) * cells_ + state.agent;
    return index * kActionCount;
  }
  std::size_t slot(const State& state, Action action) const {
    return row(state.collected, state) + static_cast<std::size_t>(action);
  }
  double bootstrap(uint32_t level, const State& next) const;
  /// Q[slot] = value, keeping row_max_ (T9) the max of its row.
  void store(std::size_t slot, double value);
  /// The learning rate of the next update of `slot` (counts it).
  double learning_rate(std::size_t slot);

  const Scenario* scenario_;
  TabularConfig config_;
  int cells_;
  std::vector<double> q_;
  /// T9: the max of every (level, grid row) of q_, so that the row-union max reads two numbers.
  std::vector<double> row_max_;
  /// Updates of every slot, when the learning rate decays with them.
  std::vector<uint32_t> updates_;
  double epsilon_;
  int epochs_done_ = 0;
};

/// The greedy policy over an exact model's states (the adversaries do not change the action).
std::vector<Action> greedy_policy(const TabularLearner& learner, const ExactModel& model);

/// The paper's criteria, which need a table over (flag level, cell): there one state's action is
/// one Q-value, and the path of the printed arrows does not depend on the adversaries.
struct TableCriteria {
  /// For a policy without the property: changing the action of one (flag level, cell) state
  /// gives it (found by trying every change on the states the policy reaches).
  bool one_away_from_successful = false;
  bool one_away_from_optimal = false;
  bool one_away_from_single_award = false;
  /// The scoring the authors could see: the policy as printed (T7, printed_action), followed
  /// from the start against the adversary, never points off the grid on its way and is
  /// successful (or collects a reward) with probability >= 0.99.
  bool printed_successful = false;
  bool printed_single_award = false;
};

/// How a trial's final greedy policy scores on the exact game.
struct GreedyAssessment {
  PolicyEvaluation evaluation;
  bool successful = false;    ///< success probability >= 0.99
  bool optimal = false;       ///< expected return equals the exact optimum
  bool single_award = false;  ///< collects at least one reward with probability >= 0.99
  /// Absent for a table over whole game states (TabularConfig::full_game_state).
  std::optional<TableCriteria> table;
};

/// Scores the learner's greedy policy and its printed policy against the optimum of `model`.
Result<GreedyAssessment> assess_greedy_policy(const ExactModel& model, double optimum,
                                              const TabularLearner& learner);

/// One trial: a whole training run, then its greedy policy scored exactly. The epochs are counted,
/// not kept (a trial of millions of epochs holds no log; an observer sees each epoch).
struct TabularTrial {
  int wins = 0;
  /// wins in the fewest possible steps (shortest_route; beyond kExactRouteCells rewards, wins as
  /// short as its lower bound)
  int optimal_wins = 0;
  int captures = 0;
  int truncations = 0;
  long long steps = 0;                     ///< environment steps over all epochs
  std::optional<GreedyAssessment> greedy;  ///< none when the trial was not scored
};

class TabularTraining;
/// Called after every epoch of a trial with the training so far (its last_episode() the epoch
/// just played).
using TabularEpochObserver = std::function<void(const TabularTraining&)>;

/// A trial's training, one epoch at a time (the web page trains in slices between frames).
/// Randomness: streams "adversary" and "exploration" of the seed, as run_tabular_trial.
class TabularTraining {
 public:
  /// `scenario` must outlive the training; its rules must pass check_rules (tabular_rules does
  /// for every scenario whose random patrols are loops or not shared).
  TabularTraining(const Scenario& scenario, const TabularConfig& config, uint64_t seed);

  /// True once config.epochs epochs are done.
  bool finished() const { return learner_.epochs_done() >= config_.epochs; }
  /// Plays the next epoch (the training must not be finished) and counts it in trial().
  const TrainingEpisode& run_epoch(const StepObserver& on_step = {});
  /// The epoch run_epoch played last.
  const TrainingEpisode& last_episode() const { return last_; }
  const TabularLearner& learner() const { return learner_; }
  const Rules& rules() const { return rules_; }
  /// The counts so far; `greedy` is empty.
  const TabularTrial& trial() const { return trial_; }
  TabularTrial& trial() { return trial_; }

 private:
  const Scenario* scenario_;
  TabularConfig config_;
  Rules rules_;
  TabularLearner learner_;
  Rng adversary_;
  Rng exploration_;
  int shortest_;
  TabularTrial trial_;
  TrainingEpisode last_;
};

/// Trains for config.epochs epochs with seed `seed` (streams "adversary" and "exploration"),
/// calling `on_epoch` after each: the finished training, its trial not scored.
Result<TabularTraining> train_tabular_trial(const Scenario& scenario, const TabularConfig& config,
                                            uint64_t seed,
                                            const TabularEpochObserver& on_epoch = {});

/// train_tabular_trial, then the final greedy policy scored on `model` (built from the same
/// scenario and rules without a step cap), whose optimum is `optimum`.
Result<TabularTrial> run_tabular_trial(const Scenario& scenario, const TabularConfig& config,
                                       uint64_t seed, const ExactModel& model, double optimum,
                                       const TabularEpochObserver& on_epoch = {});

/// A learning curve evaluates the greedy policy after every curve_interval(epochs)-th epoch
/// (epochs / 100, at least 1) and after the last.
int curve_interval(int epochs);
bool is_curve_epoch(const TabularTraining& training);

/// The learner's greedy policy evaluated exactly on `model`. A learning curve bounds the sweeps
/// (kCurveSweeps): an undertrained policy may loop with a tiny chance of leaving, whose value
/// the sweeps approach too slowly (then kNotConverged).
Result<PolicyEvaluation> evaluate_greedy(const TabularLearner& learner, const ExactModel& model,
                                         const ExactOptions& options = {});
inline constexpr int kCurveSweeps = 5000;

}  // namespace casevac
