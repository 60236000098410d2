// Deep Q-learning as the front ends use it: a replication trained game by game (the page), or
// whole (a unit); shown games play the network greedily (DqnPolicy, a copy of the network as it
// is when the game moves). A replication that stops at its first win (reference profile) is a
// trial of that many epochs.
#include "casevac/learn/dqn.h"
#include "casevac/session/json_forms.h"
#include "casevac/session/session_method.h"

namespace casevac {
namespace {

using nlohmann::json;

json to_json(const DqnConfig& c) {
  return {{"hidden_layers", c.hidden_layers},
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
          {"exploration", c.exploration == Exploration::kWinDecay ? "win_decay" : "constant"},
          {"epsilon", c.epsilon},
          {"epochs", c.epochs},
          {"stop_at_first_win", c.stop_at_first_win},
          {"carry_over_adversaries", c.carry_over_adversaries},
          {"capture_fails_replication", c.capture_fails_replication},
          {"rules", casevac::to_json(c.rules)}};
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

class DqnSessionMethod final : public SessionMethod {
 public:
  DqnSessionMethod(const Scenario& scenario, const DqnConfig& config, uint64_t seed,
                   const ExactOptions& exact)
      : SessionMethod(scenario),
        config_(config),
        training_(scenario, config, seed),
        exact_(std::make_unique<ExactOptimum>(scenario, exact_rules(config), exact)) {}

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
    unit.outcome = r.success ? "success" : "failure";
    json record = to_json(r);
    unit.report = dump({{"config", to_json(config_)}, {"replication", record}, {"greedy_game", greedy_game}});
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

  // The greedy network is a stationary policy of the exact model's states unless it chooses an
  // illegal move somewhere (D1's random substitute), which the evaluation cannot express.
  Result<std::optional<PolicyEvaluation>> evaluation() override {
    CASEVAC_CHECK_OK(prepare());
    CASEVAC_CHECK_OK(exact_->ensure());
    const ExactModel& model = exact_->model();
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

 private:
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

Result<std::unique_ptr<SessionMethod>> make_dqn_method(const MethodContext& c) {
  DqnConfig config = dqn_config(c.params.profile, c.scenario);
  if (c.params.epochs) config.epochs = *c.params.epochs;
  if (c.params.all_epochs) {
    config.stop_at_first_win = false;
    config.capture_fails_replication = false;
  }
  CASEVAC_CHECK_OK(check_dqn_config(c.scenario, config));
  return std::unique_ptr<SessionMethod>(std::make_unique<DqnSessionMethod>(c.scenario, config, c.seed, c.optimum.options()));
}

}  // namespace casevac
