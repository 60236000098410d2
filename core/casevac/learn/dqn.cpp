#include "casevac/learn/dqn.h"

#include "casevac/game/exact.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

namespace casevac {
namespace {

constexpr int kMaxWidth = 4096;  // a sanity bound on hidden_width

Error config_error(const std::string& field, const std::string& problem) {
  return invalid_input("dqn." + field + ": " + problem);
}

// The settings both profiles share, sized for the scenario.
DqnConfig sized_config(const Scenario& scenario) {
  DqnConfig config;
  config.hidden_width = scenario.grid().cell_count();  // n^2 (4.2)
  config.fit_epochs = scenario.size();                 // int(sqrt(n^2)) (4.3)
  config.rules = default_rules(scenario);
  config.rules.lose_below_score = -100;  // min_reward (4.1)
  return config;
}

uint8_t allowed_actions(const Scenario& scenario, const DqnConfig& config, uint8_t frozen_mask,
                        const State& state) {
  return config.action_set == ActionSet::kFrozenAtStart ? frozen_mask
                                                        : legal_action_mask(scenario, state);
}

// The action of `mask` with the largest Q-value; ties go to the lowest id (right before down).
Action greedy_action(const Eigen::Ref<const Eigen::MatrixXf>& q, uint8_t mask) {
  int best = -1;
  for (Action a : kActions) {
    const int i = static_cast<int>(a);
    if (((mask >> i) & 1) && (best < 0 || q(i, 0) > q(best, 0))) best = i;
  }
  CASEVAC_ASSERT(best >= 0);
  return static_cast<Action>(best);
}

// D1: the chosen action when it is legal at the UAV's cell, else a uniformly random legal one.
Action executed_action(const Scenario& scenario, const State& state, Action chosen, Rng& rng) {
  const uint8_t legal = legal_action_mask(scenario, state);
  return ((legal >> static_cast<int>(chosen)) & 1) ? chosen : random_action(legal, rng);
}

std::vector<int> network_widths(const Scenario& scenario, const DqnConfig& config) {
  std::vector<int> widths{dqn_input_size(scenario, config)};
  widths.insert(widths.end(), static_cast<size_t>(config.hidden_layers), config.hidden_width);
  widths.push_back(kActionCount);
  return widths;
}

// The largest entry of `q` whose bit is set in `mask` (at least one is).
float masked_max(const Eigen::Ref<const Eigen::VectorXf>& q, uint32_t mask) {
  float best = -std::numeric_limits<float>::infinity();
  for (Eigen::Index a = 0; a < q.size(); ++a) {
    if ((mask >> a) & 1) best = std::max(best, q[a]);
  }
  CASEVAC_ASSERT(best > -std::numeric_limits<float>::infinity());
  return best;
}

void encode_planes(const Scenario& scenario, const State& state, Eigen::Ref<Eigen::VectorXf> out) {
  out.setZero();
  out[state.agent] = 1;
  int offset = scenario.grid().cell_count();
  for (int k = 0; k < scenario.adversary_count(); ++k) {
    const Patrol& patrol = scenario.patrol(k);
    out[offset + patrol.position(state.adversaries[k])] = 1;
    offset += static_cast<int>(patrol.territory().size());
  }
  for (int r = 0; r < scenario.reward_count(); ++r) {
    out[offset + r] = (state.collected >> r) & 1 ? 0.0f : 1.0f;
  }
}

// The largest magnitude of the scheme's rewards: the capture, the exit and every reward value.
double largest_reward(const Scenario& scenario) {
  const RewardScheme& scheme = scenario.scheme();
  int largest = std::max({std::abs(scheme.capture), std::abs(scheme.exit), std::abs(scheme.step)});
  for (int r = 0; r < scenario.reward_count(); ++r) {
    largest = std::max(largest, scenario.reward_value(r));
  }
  return largest;
}

bool in_unit_interval(double value) {
  return value >= 0 && value <= 1;
}

}  // namespace

DqnConfig dqn_reference_config(const Scenario& scenario) {
  DqnConfig config = sized_config(scenario);
  if (scenario.is_stochastic()) {
    // D5: the random-adversary files pay the exit reward for reaching the exit with rewards left
    // and end the game as a loss; the clockwise/counterclockwise files treat it as a step.
    config.rules.early_exit = EarlyExit::kEndAsLoss;
    config.rules.early_exit_pays_exit = true;
  }
  return config;
}

DqnConfig dqn_paper_config(const Scenario& scenario) {
  DqnConfig config = sized_config(scenario);
  config.action_set = ActionSet::kLegal;
  config.exploration = Exploration::kConstant;
  config.epsilon = 0.2;
  config.carry_over_adversaries = false;
  config.draw_collected_rewards = false;  // "where the agent and the reward are located"
  config.capture_fails_replication = true;
  config.bootstrap_over_all_actions = false;
  return config;
}

DqnConfig dqn_improved_config(const Scenario& scenario) {
  DqnConfig config = sized_config(scenario);
  const int cells = scenario.grid().cell_count();
  // The input: the whole state, so that the greedy policy can be the optimum's (the reference
  // input shows neither the adversaries nor, D4, which rewards are left).
  config.observation = Observation::kPlanes;
  config.draw_collected_rewards = false;
  // All four moves, illegal ones masked in acting and in the target (not D1's frozen pair).
  config.action_set = ActionSet::kLegal;
  config.bootstrap_over_all_actions = false;
  // Stable targets: a target network, Double DQN's decoupled max (against the max's
  // overestimation) and the Huber loss, one minibatch of 64 per environment step once the
  // memory holds 500 transitions.
  config.target_sync_steps = 500;
  config.double_dqn = true;
  config.loss = Loss::kHuber;
  config.data_size = 64;
  config.batch_size = 64;
  config.fit_epochs = 1;
  config.train_start = 500;
  // Q in units of the scheme's largest reward (the capture's 1000 points): the Huber loss stays
  // quadratic across one move's outcomes (capture or not), so Q fits their mean, the game's
  // value, and not a median that hides a capture risk.
  config.value_scale = largest_reward(scenario);
  // The game is scored undiscounted; 0.95 leaves the optimal policy of the shipped games as it is
  // and makes a longer path visibly worse than a shorter one.
  config.discount = 0.95;
  // A memory of every transition of a 5x5 run: the early, exploring games stay in it.
  config.memory_capacity = 100'000;
  config.hidden_width = 64;
  config.leaky_alpha = 0.01f;
  // The learning rate falls from Keras's 1e-3 to 3e-5: at a constant rate Adam's steps keep the
  // Q-values moving by more than the one point that separates a move from the next best.
  config.learning_rate_anneal_steps = 1600 * int64_t{cells};
  config.learning_rate_end = 3e-5;
  // Exploration: every move random at first, 2% once 400 n^2 steps are played.
  config.exploration = Exploration::kLinear;
  config.epsilon_start = 1;
  config.epsilon = 0.02;
  config.epsilon_anneal_steps = 400 * int64_t{cells};
  // The run: every game played, a capture ending only its game (not D6's failed replication); a
  // game that wanders is truncated after 4 n^2 steps and bootstrapped, where the -100 cutoff
  // (4.1) would end it as a terminal loss and hide the states' values.
  config.epochs = 3000;
  config.stop_at_first_win = false;
  config.carry_over_adversaries = false;
  config.capture_fails_replication = false;
  config.rules.lose_below_score.reset();
  config.rules.step_cap = 4 * cells;
  config.unit_score = UnitScore::kGreedyPolicy;
  return config;
}

DqnConfig dqn_config(Profile profile, const Scenario& scenario) {
  switch (profile) {
    case Profile::kReference:
      return dqn_reference_config(scenario);
    case Profile::kPaper:
      return dqn_paper_config(scenario);
    case Profile::kImproved:
      return dqn_improved_config(scenario);
  }
  CASEVAC_ASSERT(false);
  return {};
}

Result<Ok> check_dqn_config(const Scenario& scenario, const DqnConfig& config) {
  if (config.hidden_layers < 0 || config.hidden_layers > 16) {
    return config_error("hidden_layers", "must be in 0..16");
  }
  if (config.hidden_width < 1 || config.hidden_width > kMaxWidth) {
    return config_error("hidden_width", "must be in 1.." + std::to_string(kMaxWidth));
  }
  if (!(config.leaky_alpha >= 0 && config.leaky_alpha < 1)) {
    return config_error("leaky_alpha", "must be in [0, 1)");
  }
  const AdamConfig& adam = config.adam;
  if (!(adam.learning_rate > 0) || !(adam.epsilon > 0) || !(adam.beta1 >= 0 && adam.beta1 < 1) ||
      !(adam.beta2 >= 0 && adam.beta2 < 1)) {
    return config_error("adam", "needs learning_rate > 0, epsilon > 0, betas in [0, 1)");
  }
  if (config.memory_capacity < 1) return config_error("memory_capacity", "must be at least 1");
  if (config.data_size < 1) return config_error("data_size", "must be at least 1");
  if (config.fit_epochs < 1) return config_error("fit_epochs", "must be at least 1");
  if (config.batch_size < 1) return config_error("batch_size", "must be at least 1");
  if (config.epochs < 1) return config_error("epochs", "must be at least 1");
  if (config.target_sync_steps < 0) return config_error("target_sync_steps", "must be >= 0");
  if (config.double_dqn && config.target_sync_steps == 0) {
    return config_error("double_dqn", "needs a target network (target_sync_steps > 0)");
  }
  if (!(config.value_scale > 0) || !std::isfinite(config.value_scale)) {
    return config_error("value_scale", "must be a positive number");
  }
  if (config.train_start < 0) return config_error("train_start", "must be >= 0");
  if (config.learning_rate_anneal_steps < 0) {
    return config_error("learning_rate_anneal_steps", "must be >= 0");
  }
  if (config.learning_rate_anneal_steps > 0 && !(config.learning_rate_end > 0)) {
    return config_error("learning_rate_end", "must be > 0");
  }
  if (config.unit_score == UnitScore::kGreedyPolicy && config.action_set != ActionSet::kLegal) {
    return config_error("unit_score", "a greedy policy is scored only over the legal actions");
  }
  if (!in_unit_interval(config.discount)) return config_error("discount", "must be in [0, 1]");
  if (!in_unit_interval(config.epsilon)) return config_error("epsilon", "must be in [0, 1]");
  if (!in_unit_interval(config.epsilon_start)) {
    return config_error("epsilon_start", "must be in [0, 1]");
  }
  if (config.epsilon_anneal_steps < 0) {
    return config_error("epsilon_anneal_steps", "must be >= 0");
  }
  for (float mark : {config.free_mark, config.reward_mark, config.agent_mark}) {
    if (!std::isfinite(mark)) return config_error("marks", "must be finite");
  }
  return check_rules(scenario, config.rules);
}

DqnCost dqn_cost(const Scenario& scenario, const DqnConfig& config) {
  DqnCost cost;
  const std::vector<int> widths = network_widths(scenario, config);
  for (std::size_t l = 0; l + 1 < widths.size(); ++l) {
    cost.parameters = saturating_plus(
        cost.parameters, saturating_times(widths[l], static_cast<uint64_t>(widths[l + 1]) + 1));
  }
  const uint64_t inputs = static_cast<uint64_t>(widths.front());
  const uint64_t floats = saturating_plus(
      saturating_times(static_cast<uint64_t>(config.memory_capacity), 2 * inputs + 4),
      saturating_plus(saturating_times(cost.parameters, 5),
                      saturating_times(inputs, 4 * static_cast<uint64_t>(config.data_size))));
  cost.bytes = saturating_times(floats, sizeof(float));
  if (config.rules.step_cap) {
    cost.steps_per_game = static_cast<uint64_t>(*config.rules.step_cap);
  } else if (config.rules.lose_below_score) {  // every step but the rewards' costs one point
    int64_t gains = scenario.scheme().exit;
    for (int r = 0; r < scenario.reward_count(); ++r) gains += scenario.reward_value(r);
    cost.steps_per_game =
        static_cast<uint64_t>((gains - *config.rules.lose_below_score) / -scenario.scheme().step +
                              scenario.reward_count() + 2);
  } else {
    cost.steps_per_game = kSaturated;
  }
  const uint64_t samples =
      static_cast<uint64_t>(config.data_size) * (2 + 3 * static_cast<uint64_t>(config.fit_epochs));
  cost.multiply_adds =
      saturating_times(saturating_times(static_cast<uint64_t>(config.epochs), cost.steps_per_game),
                       saturating_times(samples, cost.parameters));
  return cost;
}

Result<Ok> check_dqn_cost(const Scenario& scenario, const DqnConfig& config, uint64_t max_bytes) {
  const DqnCost cost = dqn_cost(scenario, config);
  const std::string what = "dqn: a unit on " + in_quotes(scenario.name()) + " (a network of " +
                           count_text(cost.parameters) + " weights, " +
                           std::to_string(config.epochs) + " games of up to " +
                           count_text(cost.steps_per_game) + " steps) ";
  if (cost.bytes > max_bytes) {
    return Error{ErrorCode::kLimitExceeded, what + "takes " + memory_text(cost.bytes) +
                                                ", more than the limit of " +
                                                memory_text(max_bytes) + ": use a smaller grid"};
  }
  if (cost.multiply_adds > kMaxDqnMultiplyAdds) {
    return Error{ErrorCode::kLimitExceeded,
                 what + "may train for " + count_text(cost.multiply_adds) +
                     " multiply-adds, more than the limit of " + count_text(kMaxDqnMultiplyAdds) +
                     ": use a smaller grid or fewer --epochs"};
  }
  return Ok{};
}

double dqn_epsilon(const DqnConfig& config, int wins, int64_t steps) {
  switch (config.exploration) {
    case Exploration::kConstant:
      return config.epsilon;
    case Exploration::kLinear: {
      if (steps >= config.epsilon_anneal_steps) return config.epsilon;
      const double done =
          static_cast<double>(steps) / static_cast<double>(config.epsilon_anneal_steps);
      return config.epsilon_start + done * (config.epsilon - config.epsilon_start);
    }
    case Exploration::kWinDecay:
      break;
  }
  return wins < 10 ? 0.08 + 0.72 / (1 + 0.1 * std::sqrt(static_cast<double>(wins))) : 0.08;
}

double dqn_learning_rate(const DqnConfig& config, int64_t step) {
  const int64_t steps = config.learning_rate_anneal_steps;
  if (steps == 0) return config.adam.learning_rate;
  if (step >= steps) return config.learning_rate_end;
  const double done = static_cast<double>(step) / static_cast<double>(steps);
  return config.adam.learning_rate + done * (config.learning_rate_end - config.adam.learning_rate);
}

int dqn_input_size(const Scenario& scenario, const DqnConfig& config) {
  int size = scenario.grid().cell_count();
  if (config.observation == Observation::kGrid) return size;
  for (int k = 0; k < scenario.adversary_count(); ++k) {
    size += static_cast<int>(scenario.patrol(k).territory().size());
  }
  return size + scenario.reward_count();
}

void encode_observation(const Scenario& scenario, const DqnConfig& config, const State& state,
                        Eigen::Ref<Eigen::VectorXf> out) {
  CASEVAC_ASSERT(out.size() == dqn_input_size(scenario, config));
  if (config.observation == Observation::kPlanes) {
    encode_planes(scenario, state, out);
    return;
  }
  out.setConstant(config.free_mark);
  for (int r = 0; r < scenario.reward_count(); ++r) {
    if (config.draw_collected_rewards || !(state.collected & (1u << r))) {
      out[scenario.reward_cell(r)] = config.reward_mark;
    }
  }
  out[state.agent] = config.agent_mark;
}

float dqn_target(const DqnConfig& config, float reward, bool game_over, uint32_t next_actions,
                 const Eigen::Ref<const Eigen::VectorXf>& q_next,
                 const Eigen::Ref<const Eigen::VectorXf>& q_target_next) {
  if (game_over) return reward;
  const float next_value = config.double_dqn ? q_target_next[static_cast<int>(greedy_action(
                                                   q_next, static_cast<uint8_t>(next_actions)))]
                                             : masked_max(q_target_next, next_actions);
  return reward + static_cast<float>(config.discount) * next_value;
}

Mlp make_dqn_network(const Scenario& scenario, const DqnConfig& config, Rng& init_rng) {
  return Mlp(network_widths(scenario, config), config.leaky_alpha, init_rng);
}

State dqn_epoch_start(const Scenario& scenario, const DqnConfig& config,
                      const State& previous_final) {
  State start = initial_state(scenario);
  if (config.carry_over_adversaries) start.adversaries = previous_final.adversaries;
  return start;
}

// ---------------------------------------------------------------------------------------------

DqnAgent::DqnAgent(const Scenario& scenario, const DqnConfig& config, uint64_t seed)
    : scenario_(&scenario),
      config_(config),
      frozen_mask_(legal_action_mask(scenario, initial_state(scenario))),
      explore_rng_(Rng::stream(seed, "dqn/explore")),
      replay_rng_(Rng::stream(seed, "dqn/replay")),
      shuffle_rng_(Rng::stream(seed, "dqn/shuffle")),
      substitute_rng_(Rng::stream(seed, "dqn/substitute")),
      memory_(config.memory_capacity, dqn_input_size(scenario, config)) {
  CASEVAC_ASSERT(check_dqn_config(scenario, config).ok());
  Rng weights_rng = Rng::stream(seed, "dqn/weights");
  network_ = make_dqn_network(scenario, config, weights_rng);
  if (config.target_sync_steps > 0) target_network_ = network_;
  adam_ = Adam(network_.parameters().size(), config.adam);
  const int inputs = dqn_input_size(scenario, config);
  observation_.resize(inputs);
  next_observation_.resize(inputs);
  predict_inputs_.resize(inputs, 2 * config.data_size);
  targets_.resize(kActionCount, config.data_size);
  shuffled_inputs_.resize(inputs, config.data_size);
  shuffled_targets_.resize(kActionCount, config.data_size);
  gradient_.resize(network_.parameters().size());
  drawn_.reserve(static_cast<size_t>(config.memory_capacity));
  order_.reserve(static_cast<size_t>(config.data_size));
}

Action DqnAgent::act(const State& state, Rng& /*rng*/) {
  encode_observation(*scenario_, config_, state, observation_);
  const uint8_t allowed = allowed_actions(*scenario_, config_, frozen_mask_, state);
  if (explore_rng_.uniform01() < epsilon()) {
    chosen_ = random_action(allowed, explore_rng_);
  } else {
    chosen_ = greedy_action(network_.forward(observation_, predict_work_), allowed);
  }
  return executed_action(*scenario_, state, chosen_, substitute_rng_);
}

void DqnAgent::observe(const State& /*before*/, Action /*action*/, const StepResult& result) {
  encode_observation(*scenario_, config_, result.next, next_observation_);
  const uint32_t next_actions =
      config_.bootstrap_over_all_actions ? ~0u : legal_action_mask(*scenario_, result.next);
  const auto reward = static_cast<float>(result.reward / config_.value_scale);
  memory_.remember(observation_, static_cast<int>(chosen_), reward, next_observation_,
                   result.terminated, next_actions);
  ++steps_;
  train();
}

void DqnAgent::end_episode(const State& final_state) {
  if (final_state.status == Status::kSuccess) ++wins_;
}

void DqnAgent::train() {
  const int drawn = std::min(memory_.size(), config_.data_size);
  if (drawn == 0 || memory_.size() < config_.train_start) return;
  memory_.sample(drawn, replay_rng_, drawn_);
  for (int i = 0; i < drawn; ++i) {
    predict_inputs_.col(i) = memory_.observation(drawn_[i]);
    predict_inputs_.col(drawn + i) = memory_.next_observation(drawn_[i]);
  }
  // Q(s) and Q(s') of every drawn transition in one batch, from the network being trained; with
  // a target network, its Q(s') too.
  const auto q = network_.forward(predict_inputs_.leftCols(2 * drawn), predict_work_);
  const bool has_target = config_.target_sync_steps > 0;
  const Eigen::Ref<const Eigen::MatrixXf> q_target =
      has_target ? target_network_.forward(predict_inputs_.middleCols(drawn, drawn), target_work_)
                 : Eigen::Ref<const Eigen::MatrixXf>(q.middleCols(drawn, drawn));
  targets_.leftCols(drawn) = q.leftCols(drawn);
  for (int i = 0; i < drawn; ++i) {
    const int t = drawn_[i];
    targets_(memory_.action(t), i) =
        dqn_target(config_, memory_.reward(t), memory_.game_over(t), memory_.next_actions(t),
                   q.col(drawn + i), q_target.col(i));
  }
  if (config_.learning_rate_anneal_steps > 0) {
    adam_.set_learning_rate(dqn_learning_rate(config_, training_steps_));
  }
  order_.resize(static_cast<size_t>(drawn));
  for (int epoch = 0; epoch < config_.fit_epochs; ++epoch) {
    std::iota(order_.begin(), order_.end(), 0);
    partial_shuffle(order_, order_.size(), shuffle_rng_);  // Keras shuffles every epoch
    for (int i = 0; i < drawn; ++i) {
      shuffled_inputs_.col(i) = predict_inputs_.col(order_[i]);
      shuffled_targets_.col(i) = targets_.col(order_[i]);
    }
    for (int first = 0; first < drawn; first += config_.batch_size) {
      const int size = std::min(config_.batch_size, drawn - first);
      network_.loss_gradient(shuffled_inputs_.middleCols(first, size),
                             shuffled_targets_.middleCols(first, size), fit_work_, gradient_,
                             config_.loss);
      adam_.update(network_.parameters(), gradient_);
    }
  }
  ++training_steps_;
  if (has_target && training_steps_ % config_.target_sync_steps == 0) {
    target_network_.parameters() = network_.parameters();
  }
}

// ---------------------------------------------------------------------------------------------

DqnPolicy::DqnPolicy(const Scenario& scenario, const DqnConfig& config, Mlp network)
    : scenario_(&scenario),
      config_(config),
      frozen_mask_(legal_action_mask(scenario, initial_state(scenario))),
      network_(std::move(network)),
      observation_(dqn_input_size(scenario, config)) {
  CASEVAC_ASSERT(network_.input_size() == dqn_input_size(scenario, config));
  CASEVAC_ASSERT(network_.output_size() == kActionCount);
}

Eigen::Vector4f DqnPolicy::q_values(const State& state) {
  encode_observation(*scenario_, config_, state, observation_);
  return network_.forward(observation_, work_) * static_cast<float>(config_.value_scale);
}

Action DqnPolicy::choose(const State& state) {
  encode_observation(*scenario_, config_, state, observation_);
  return greedy_action(network_.forward(observation_, work_),
                       allowed_actions(*scenario_, config_, frozen_mask_, state));
}

std::optional<std::vector<Action>> DqnPolicy::stationary_policy(const ExactModel& model) {
  std::vector<Action> policy(static_cast<size_t>(model.state_count()));
  for (int s = 0; s < model.state_count(); ++s) {
    policy[s] = choose(model.state_at(s));
    if (!model.legal(s, policy[s])) return std::nullopt;
  }
  return policy;
}

Action DqnPolicy::act(const State& state, Rng& rng) {
  return executed_action(*scenario_, state, choose(state), rng);
}

State play_dqn_greedy(const Scenario& scenario, const DqnConfig& config, const Mlp& network,
                      uint64_t seed) {
  DqnPolicy policy(scenario, config, network);
  Rng adversary = Rng::stream(seed, "greedy/adversary");
  Rng substitute = Rng::stream(seed, "greedy/substitute");
  return play_episode(scenario, config.rules, policy, adversary, substitute).final_state;
}

// ---------------------------------------------------------------------------------------------

DqnTraining::DqnTraining(const Scenario& scenario, const DqnConfig& config, uint64_t seed)
    : scenario_(&scenario),
      config_(config),
      agent_(scenario, config, seed),
      adversary_rng_(Rng::stream(seed, "adversary")),
      start_(initial_state(scenario)),
      finished_(config.epochs == 0) {}

State DqnTraining::run_epoch(const StepObserver& on_step) {
  CASEVAC_ASSERT(!finished_);
  Rng no_draws;  // the agent draws from its own streams, never from the loop's method stream
  const State final_state = play_episode_from(*scenario_, config_.rules, start_, agent_,
                                              adversary_rng_, no_draws, on_step)
                                .final_state;
  DqnReplication& r = replication_;
  ++r.epochs;
  r.steps += final_state.t;
  r.best_total_reward = std::max(r.best_total_reward, final_state.score);
  r.training_steps = agent_.training_steps();
  if (final_state.status == Status::kSuccess) {
    ++r.wins;
    r.success = true;
    finished_ = config_.stop_at_first_win;
  }
  if (final_state.status == Status::kCaptured) {
    ++r.captures;
    if (config_.capture_fails_replication) {
      r.success = false;
      finished_ = true;
    }
  }
  finished_ = finished_ || r.epochs >= config_.epochs;
  start_ = dqn_epoch_start(*scenario_, config_, final_state);
  return final_state;
}

Result<DqnReplication> run_dqn_replication(const Scenario& scenario, const DqnConfig& config,
                                           uint64_t seed, const DqnEpochObserver& on_epoch) {
  CASEVAC_CHECK_OK(check_dqn_config(scenario, config));
  DqnTraining training(scenario, config, seed);
  while (!training.finished()) {
    const State start = training.next_start();
    const State final_state = training.run_epoch();
    if (on_epoch) on_epoch(training.replication().epochs - 1, start, final_state);
  }
  DqnReplication replication = training.replication();
  replication.network = training.agent().network();
  return replication;
}

}  // namespace casevac
