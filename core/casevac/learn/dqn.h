// Deep Q-learning (spec section 4; the paper's "Deep Q-Learning Method").
//
// The agent sees the grid as n^2 numbers, row-major (1.0 on every cell, 0.65 on reward cells,
// 0.55 on its own cell), and acts epsilon-greedily on the Q-values of an Mlp (n^2 -> n^2 -> n^2
// -> 4). After every step it stores the transition in a replay memory of 500 and trains: it draws
// min(size, 100) distinct transitions, targets r + 0.97 max_a' Q(s', a') (r alone when the game
// ended) from the same network, and fits them for n epochs of shuffled minibatches of 16 with
// Adam on the squared error. A replication plays up to 1000 games (epochs) and stops at its
// first win.
//
// Three profiles (spec 4.8 for the first two), each a DqnConfig whose switches name what differs:
//   reference  the authors' code, bugs included: the action set frozen at the start cell's
//              {right, down}, an illegal choice replaced by a random legal move (D1); epsilon
//              0.8 from the win-count rule (D2); adversaries carried over between epochs (D3);
//              rewards drawn even when collected (D4); the random files' exit rule (D5); a
//              capture only ends the epoch (D6). This is what produced Tables 2 and 6 (4.9).
//   paper      the text: the true legal actions, epsilon 0.2, adversaries reset every epoch, the
//              input shows the remaining rewards, a capture fails the replication.
// Both keep the code's cutoff: a game is lost once its score drops below -100 (Zafrany's
// min_reward; the paper does not say how a game that wanders ends).
//   improved   the method as a practitioner builds it today, on the game as it is: the input is
//              the whole state as one-hot planes (the UAV, each adversary, the uncollected
//              rewards), the four moves with illegal ones masked in acting and in the target, a
//              target network and the Double-DQN target, the Huber loss, a replay memory of tens
//              of thousands of steps, epsilon annealed linearly, every game played (a capture
//              ends only its game), wandering games truncated (bootstrapped, not terminal)
//              instead of the -100 cutoff, and the unit scored by the greedy network's exact
//              value on the game. The scheme's rewards are used as they are.
//
// Everything is a value: no globals, so replications may run on any number of threads. A
// replication's result depends only on (scenario, config, seed) and the build: Eigen's
// accumulation order differs with the SIMD width, so builds agree to rounding, then diverge.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "casevac/game/exact.h"
#include "casevac/game/method.h"
#include "casevac/game/profile.h"
#include "casevac/learn/adam.h"
#include "casevac/learn/mlp.h"
#include "casevac/learn/replay.h"

namespace casevac {

/// The actions the agent chooses among.
enum class ActionSet : uint8_t {
  kFrozenAtStart,  ///< the start cell's legal actions, always (D1: `env.agent` is never updated)
  kLegal,          ///< the legal actions of the UAV's cell
};

/// How epsilon, the probability of a random action, is set.
enum class Exploration : uint8_t {
  kWinDecay,  ///< 0.08 + 0.72 / (1 + 0.1 sqrt(wins)) below 10 wins, then 0.08 (Zafrany's; D2)
  kConstant,  ///< DqnConfig::epsilon
  /// From DqnConfig::epsilon_start down to DqnConfig::epsilon, linearly over the first
  /// DqnConfig::epsilon_anneal_steps environment steps, then DqnConfig::epsilon
  kLinear,
};

/// What the network sees of a state.
enum class Observation : uint8_t {
  kGrid,  ///< n^2 grey levels, row-major: free 1.0, rewards 0.65, the UAV 0.55 (spec 4.1)
  /// One-hot planes, each over the cells its object can occupy: the UAV's cell (n^2 inputs),
  /// each adversary's cell in its territory (one input per territory cell), and one input per
  /// reward, 1 while it is uncollected. The full state of the exact model, nothing else.
  kPlanes,
};

/// How a unit (a replication) is scored.
enum class UnitScore : uint8_t {
  /// By its training games (spec 4.5): success = a game won, reward = the best game's return.
  kTrainingGames,
  /// By the trained network's greedy policy, evaluated exactly on the game: success = success
  /// probability >= 0.99 (as the tabular trials), reward = its expected return.
  kGreedyPolicy,
};

/// Every parameter of the method. The defaults are the reference profile on the 5x5 game;
/// dqn_reference_config / dqn_paper_config size them for a scenario.
struct DqnConfig {
  // The network (spec 4.2): n^2 inputs, hidden_layers LeakyReLU layers, 4 linear outputs.
  int hidden_layers = 2;
  int hidden_width = 25;  ///< n^2
  float leaky_alpha = 0.24f;
  AdamConfig adam;  ///< Keras's defaults
  // Replay and training (4.3).
  int memory_capacity = 500;  ///< max_memory
  int data_size = 100;        ///< transitions drawn after every step
  double discount = 0.97;
  /// The target's max runs over all 4 outputs, illegal moves included (reference, 4.3); when
  /// false, over the legal actions of the next state (paper: Bellman's max over the moves).
  bool bootstrap_over_all_actions = true;
  int fit_epochs = 5;  ///< passes over the drawn transitions per step: n, the grid side
  int batch_size = 16;
  Loss loss = Loss::kMeanSquared;  ///< Keras 'mse' (4.2)
  /// 0: targets come from the network being trained (4.3). C > 0: from a target network, a copy
  /// of it taken every C training steps (Mnih et al. 2015).
  int target_sync_steps = 0;
  /// The target's next action is the trained network's greedy legal action, valued by the target
  /// network (Double DQN, van Hasselt et al. 2016); needs target_sync_steps > 0.
  bool double_dqn = false;
  /// The network's output unit, in points: it learns Q / value_scale from rewards divided by
  /// value_scale (every reward alike, so the game and its optimal policies are unchanged); the
  /// Q-values it reports are in points.
  double value_scale = 1;
  /// Transitions in memory before training starts (0: train from the first step, 4.3).
  int train_start = 0;
  /// With N > 0, Adam's learning rate falls linearly from adam.learning_rate to
  /// learning_rate_end over the first N training steps, then stays (0: constant, 4.2).
  int64_t learning_rate_anneal_steps = 0;
  double learning_rate_end = 0;
  // The observation (4.1).
  Observation observation = Observation::kGrid;
  float free_mark = 1.0f;
  float reward_mark = 0.65f;
  float agent_mark = 0.55f;            ///< drawn over a reward mark
  bool draw_collected_rewards = true;  ///< D4: rewards stay drawn once collected (reference)
  // Acting.
  ActionSet action_set = ActionSet::kFrozenAtStart;  ///< D1 (paper: kLegal)
  Exploration exploration = Exploration::kWinDecay;  ///< D2 (paper: kConstant)
  double epsilon = 0.2;  ///< kConstant: the paper's exploration factor; kLinear: the final value
  double epsilon_start = 1;          ///< kLinear: epsilon at the first step
  int64_t epsilon_anneal_steps = 0;  ///< kLinear: environment steps from epsilon_start to epsilon
  // The replication (4.4).
  int epochs = 1000;
  bool stop_at_first_win = true;
  bool carry_over_adversaries = true;      ///< D3: an epoch starts where the last one left them
  bool capture_fails_replication = false;  ///< D6 (paper: true)
  UnitScore unit_score = UnitScore::kTrainingGames;  ///< 4.5
  Rules rules;  ///< the game's variants: the -100 cutoff (4.1), the random files' exit rule (D5)
};

/// The authors' code (spec 4.1-4.4) sized for `scenario`.
DqnConfig dqn_reference_config(const Scenario& scenario);

/// The method as the paper's text describes it, sized for `scenario`.
DqnConfig dqn_paper_config(const Scenario& scenario);

/// The improved profile sized for `scenario` (see the top of this file; each switch's reason
/// is beside it in dqn.cpp).
DqnConfig dqn_improved_config(const Scenario& scenario);

/// dqn_reference_config, dqn_paper_config or dqn_improved_config.
DqnConfig dqn_config(Profile profile, const Scenario& scenario);

/// Checks every field of `config` (and its rules) against `scenario`; names the bad field.
Result<Ok> check_dqn_config(const Scenario& scenario, const DqnConfig& config);

/// What a unit of `config` on `scenario` may take, counted before anything is allocated, in
/// counts that saturate instead of overflowing: memory (the replay memory's two observations per
/// transition, the trained and target networks, Adam's two moments and the gradient, the
/// minibatch inputs) and the multiply-adds of training, every game played to its last step (the
/// step cap, or the score cutoff) and every step predicting 2 x data_size observations and
/// fitting fit_epochs x data_size (a forward and a backward pass: about 3 x the weights each).
struct DqnCost {
  uint64_t parameters = 0;
  uint64_t steps_per_game = 0;  ///< at most
  uint64_t bytes = 0;
  uint64_t multiply_adds = 0;
};
DqnCost dqn_cost(const Scenario& scenario, const DqnConfig& config);

/// The most multiply-adds a unit's training may take (dqn_cost): 1e15, about a day of training
/// at this machine's float GEMM rate (README). The improved profile's 3,000 games on evac-20 may
/// take 5.4e13 (they took 414 s); on evac-64, 4.4e15.
inline constexpr uint64_t kMaxDqnMultiplyAdds = 1'000'000'000'000'000;

/// Checks that a unit fits `max_bytes` of memory and kMaxDqnMultiplyAdds (errors name the count
/// and the limit).
Result<Ok> check_dqn_cost(const Scenario& scenario, const DqnConfig& config, uint64_t max_bytes);

/// Epsilon after `wins` won games and `steps` environment steps.
double dqn_epsilon(const DqnConfig& config, int wins, int64_t steps);

/// Adam's learning rate at training step `step` (0-based).
double dqn_learning_rate(const DqnConfig& config, int64_t step);

/// The network's input width: n^2 (kGrid), or n^2 + the territory sizes + the reward count
/// (kPlanes).
int dqn_input_size(const Scenario& scenario, const DqnConfig& config);

/// Writes the network input for `state` (dqn_input_size values) into `out`.
void encode_observation(const Scenario& scenario, const DqnConfig& config, const State& state,
                        Eigen::Ref<Eigen::VectorXf> out);

/// The fitted value of one drawn transition (spec 4.3): `reward` when the game ended; else
/// reward + discount x the next state's value, which is the largest `q_target_next` among the
/// actions of `next_actions` (bit a: action a counts), or with config.double_dqn the
/// `q_target_next` of the action with the largest `q_next` among them (ties to the lowest id).
/// `q_next` is the trained network's Q of the next state, `q_target_next` the target network's
/// (the same when there is none).
float dqn_target(const DqnConfig& config, float reward, bool game_over, uint32_t next_actions,
                 const Eigen::Ref<const Eigen::VectorXf>& q_next,
                 const Eigen::Ref<const Eigen::VectorXf>& q_target_next);

/// A fresh network for the scenario: Glorot-uniform weights from `init_rng`, zero biases.
Mlp make_dqn_network(const Scenario& scenario, const DqnConfig& config, Rng& init_rng);

/// The start of the epoch after one that ended in `previous_final`: the initial state, with the
/// adversaries where they ended when config.carry_over_adversaries (D3).
State dqn_epoch_start(const Scenario& scenario, const DqnConfig& config,
                      const State& previous_final);

/// The learning agent. Its randomness comes from its own streams of the seed: "dqn/weights"
/// (initial network), "dqn/explore" (epsilon draws and random actions), "dqn/replay" (sampling),
/// "dqn/shuffle" (minibatch order) and "dqn/substitute" (D1's random legal move); act() ignores
/// the episode loop's method stream. With a target network, its copy is taken at construction
/// and after every target_sync_steps-th training step.
class DqnAgent final : public Method {
 public:
  /// A fresh network and an empty memory. `config` must pass check_dqn_config; `scenario` must
  /// outlive the agent.
  DqnAgent(const Scenario& scenario, const DqnConfig& config, uint64_t seed);

  /// Chooses an action epsilon-greedily from the action set and returns the action executed:
  /// the choice, or a random legal action when the choice is illegal at the UAV's cell (D1).
  Action act(const State& state, Rng& rng) override;
  /// Stores the step with the *chosen* action (D1), then trains (one training step).
  void observe(const State& before, Action action, const StepResult& result) override;
  /// Counts a won game (for epsilon).
  void end_episode(const State& final_state) override;

  /// One training step on the memory: draw, build targets, fit (spec 4.3); nothing while the
  /// memory holds fewer than config.train_start transitions.
  void train();

  const Mlp& network() const { return network_; }
  /// The network the targets' bootstrap values come from: a synced copy, or network() itself
  /// when config.target_sync_steps is 0.
  const Mlp& target_network() const {
    return config_.target_sync_steps > 0 ? target_network_ : network_;
  }
  const ReplayMemory& memory() const { return memory_; }
  const DqnConfig& config() const { return config_; }
  int wins() const { return wins_; }
  double epsilon() const { return dqn_epsilon(config_, wins_, steps_); }
  /// The action the last act() chose, before any substitution.
  Action chosen_action() const { return chosen_; }
  /// Environment steps observed.
  int64_t steps() const { return steps_; }
  int64_t training_steps() const { return training_steps_; }

 private:
  const Scenario* scenario_;
  DqnConfig config_;
  uint8_t frozen_mask_;  ///< the start cell's legal actions
  Rng explore_rng_;
  Rng replay_rng_;
  Rng shuffle_rng_;
  Rng substitute_rng_;
  Mlp network_;
  Mlp target_network_;  ///< with target_sync_steps > 0
  Adam adam_;
  ReplayMemory memory_;
  Mlp::Workspace predict_work_;
  Mlp::Workspace target_work_;
  Mlp::Workspace fit_work_;
  Eigen::VectorXf observation_;  ///< of the state act() was given
  Eigen::VectorXf next_observation_;
  Eigen::MatrixXf predict_inputs_;  ///< drawn observations, then their next observations
  Eigen::MatrixXf targets_;
  Eigen::MatrixXf shuffled_inputs_;
  Eigen::MatrixXf shuffled_targets_;
  Eigen::VectorXf gradient_;
  std::vector<int> drawn_;
  std::vector<int> order_;
  Action chosen_ = Action::kUp;
  int wins_ = 0;
  int64_t steps_ = 0;
  int64_t training_steps_ = 0;
};

/// A trained network played greedily over the config's action set, without learning (e.g. to
/// replay a saved network). An illegal choice is replaced by a random legal action drawn from
/// the episode loop's method stream (D1).
class DqnPolicy final : public Method {
 public:
  /// `scenario` must outlive the policy; the network's input must be dqn_input_size wide.
  DqnPolicy(const Scenario& scenario, const DqnConfig& config, Mlp network);
  Action act(const State& state, Rng& rng) override;
  /// The network's Q-values of `state`'s observation, in points (times config.value_scale).
  Eigen::Vector4f q_values(const State& state);
  /// The greedy choice over the action set, before any substitution (D1).
  Action choose(const State& state);
  /// choose() in every state of `model`, a stationary policy for evaluate_policy; none when it
  /// is illegal somewhere (D1's random substitute is no stationary policy).
  std::optional<std::vector<Action>> stationary_policy(const ExactModel& model);

 private:
  const Scenario* scenario_;
  DqnConfig config_;
  uint8_t frozen_mask_;  ///< the start cell's legal actions
  Mlp network_;
  Mlp::Workspace work_;
  Eigen::VectorXf observation_;
};

/// One game of `network` played greedily (DqnPolicy) from the initial state, without learning:
/// adversaries from stream "greedy/adversary" of `seed`, D1's substitutions from
/// "greedy/substitute". The game ends by the config's rules (the -100 cutoff bounds its length).
State play_dqn_greedy(const Scenario& scenario, const DqnConfig& config, const Mlp& network,
                      uint64_t seed);

/// One replication (spec 4.4).
struct DqnReplication {
  bool success = false;       ///< won a game (before any capture, if a capture fails it)
  int best_total_reward = 0;  ///< the best return of any game, 0 at least (the code's metric)
  int epochs = 0;             ///< games played
  int wins = 0;
  int captures = 0;
  int64_t steps = 0;           ///< environment steps over all games
  int64_t training_steps = 0;  ///< one after every step
  Mlp network;                 ///< as trained at the end
};

/// Called after each game of a replication with its 0-based epoch, start and final state.
using DqnEpochObserver = std::function<void(int epoch, const State& start, const State& final)>;

/// A replication played game by game (run_dqn_replication plays all of it; the web page one game
/// at a time). Adversaries come from stream "adversary" of the seed.
class DqnTraining {
 public:
  /// `config` must pass check_dqn_config; `scenario` must outlive the training.
  DqnTraining(const Scenario& scenario, const DqnConfig& config, uint64_t seed);

  /// True after config.epochs games, the first win (stop_at_first_win) or a capture that fails
  /// the replication.
  bool finished() const { return finished_; }
  /// Plays the next game (the training must not be finished); returns its final state.
  State run_epoch(const StepObserver& on_step = {});
  /// The start of the next game.
  const State& next_start() const { return start_; }
  const DqnAgent& agent() const { return agent_; }
  /// The counts so far; `network` is not filled in.
  const DqnReplication& replication() const { return replication_; }

 private:
  const Scenario* scenario_;
  DqnConfig config_;
  DqnAgent agent_;
  Rng adversary_rng_;
  State start_;
  DqnReplication replication_;
  bool finished_ = false;
};

/// Plays one replication: a new agent, up to config.epochs games, adversaries from stream
/// "adversary" of `seed`. Fails only on an invalid config.
Result<DqnReplication> run_dqn_replication(const Scenario& scenario, const DqnConfig& config,
                                           uint64_t seed, const DqnEpochObserver& on_epoch = {});

}  // namespace casevac
