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
// Two profiles (spec 4.8), each a DqnConfig whose switches name what differs:
//   reference  the authors' code, bugs included: the action set frozen at the start cell's
//              {right, down}, an illegal choice replaced by a random legal move (D1); epsilon
//              0.8 from the win-count rule (D2); adversaries carried over between epochs (D3);
//              rewards drawn even when collected (D4); the random files' exit rule (D5); a
//              capture only ends the epoch (D6). This is what produced Tables 2 and 6 (4.9).
//   paper      the text: the true legal actions, epsilon 0.2, adversaries reset every epoch, the
//              input shows the remaining rewards, a capture fails the replication.
// Both keep the code's cutoff: a game is lost once its score drops below -100 (Zafrany's
// min_reward; the paper does not say how a game that wanders ends).
//
// Everything is a value: no globals, so replications may run on any number of threads. A
// replication's result depends only on (scenario, config, seed) and the build: Eigen's
// accumulation order differs with the SIMD width, so builds agree to rounding, then diverge.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include <Eigen/Core>

#include "casevac/learn/adam.h"
#include "casevac/game/method.h"
#include "casevac/learn/mlp.h"
#include "casevac/game/profile.h"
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
  // The observation (4.1).
  float free_mark = 1.0f;
  float reward_mark = 0.65f;
  float agent_mark = 0.55f;            ///< drawn over a reward mark
  bool draw_collected_rewards = true;  ///< D4: rewards stay drawn once collected (reference)
  // Acting.
  ActionSet action_set = ActionSet::kFrozenAtStart;  ///< D1 (paper: kLegal)
  Exploration exploration = Exploration::kWinDecay;  ///< D2 (paper: kConstant)
  double epsilon = 0.2;  ///< for Exploration::kConstant: the paper's exploration factor
  // The replication (4.4).
  int epochs = 1000;
  bool stop_at_first_win = true;
  bool carry_over_adversaries = true;      ///< D3: an epoch starts where the last one left them
  bool capture_fails_replication = false;  ///< D6 (paper: true)
  Rules rules;  ///< the game's variants: the -100 cutoff (4.1), the random files' exit rule (D5)
};

/// The authors' code (spec 4.1-4.4) sized for `scenario`.
DqnConfig dqn_reference_config(const Scenario& scenario);

/// The method as the paper's text describes it, sized for `scenario`.
DqnConfig dqn_paper_config(const Scenario& scenario);

/// dqn_reference_config or dqn_paper_config.
DqnConfig dqn_config(Profile profile, const Scenario& scenario);

/// Checks every field of `config` (and its rules) against `scenario`; names the bad field.
Result<Ok> check_dqn_config(const Scenario& scenario, const DqnConfig& config);

/// Epsilon after `wins` won games.
double dqn_epsilon(const DqnConfig& config, int wins);

/// Writes the network input for `state` (scenario.grid().cell_count() values) into `out`.
void encode_observation(const Scenario& scenario, const DqnConfig& config, const State& state,
                        Eigen::Ref<Eigen::VectorXf> out);

/// A fresh network for the scenario: Glorot-uniform weights from `init_rng`, zero biases.
Mlp make_dqn_network(const Scenario& scenario, const DqnConfig& config, Rng& init_rng);

/// The start of the epoch after one that ended in `previous_final`: the initial state, with the
/// adversaries where they ended when config.carry_over_adversaries (D3).
State dqn_epoch_start(const Scenario& scenario, const DqnConfig& config,
                      const State& previous_final);

/// The learning agent. Its randomness comes from its own streams of the seed: "dqn/weights"
/// (initial network), "dqn/explore" (epsilon draws and random actions), "dqn/replay" (sampling),
/// "dqn/shuffle" (minibatch order) and "dqn/substitute" (D1's random legal move); act() ignores
/// the episode loop's method stream.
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

  /// One training step on the memory: draw, build targets, fit (spec 4.3).
  void train();

  const Mlp& network() const { return network_; }
  const ReplayMemory& memory() const { return memory_; }
  const DqnConfig& config() const { return config_; }
  int wins() const { return wins_; }
  double epsilon() const { return dqn_epsilon(config_, wins_); }
  /// The action the last act() chose, before any substitution.
  Action chosen_action() const { return chosen_; }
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
  Adam adam_;
  ReplayMemory memory_;
  Mlp::Workspace predict_work_;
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
  int64_t training_steps_ = 0;
};

/// A trained network played greedily over the config's action set, without learning (e.g. to
/// replay a saved network). An illegal choice is replaced by a random legal action drawn from
/// the episode loop's method stream (D1).
class DqnPolicy final : public Method {
 public:
  /// `scenario` must outlive the policy; the network's input must be the grid's cell count.
  DqnPolicy(const Scenario& scenario, const DqnConfig& config, Mlp network);
  Action act(const State& state, Rng& rng) override;
  /// The network's Q-values of `state`'s observation.
  Eigen::Vector4f q_values(const State& state);
  /// The greedy choice over the action set, before any substitution (D1).
  Action choose(const State& state);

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
