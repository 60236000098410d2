#include "casevac/methods/method_adaptor.h"

#include "casevac/plan/online.h"

namespace casevac {

Rules uncapped(Rules rules) {
  rules.step_cap.reset();
  return rules;
}

Rules shown_game_rules(const Scenario& scenario, Rules rules) {
  if (!rules.step_cap) rules.step_cap = 10 * scenario.size() * scenario.size();
  return rules;
}

std::unique_ptr<ExactOptimum> ExactOptimum::for_rules(const Rules& rules) const {
  auto optimum = std::make_unique<ExactOptimum>(*scenario_, rules, options_);
  if (rules == rules_) optimum->solved_ = solved_;
  return optimum;
}

Result<Ok> ExactOptimum::ensure() {
  Solved& solved = *solved_;
  const std::lock_guard<std::mutex> lock(solved.mutex);
  if (solved.solution) return Ok{};
  if (solved.error) return *solved.error;
  auto model = ExactModel::build(*scenario_, rules_, options_);
  if (!model) {
    solved.error = model.error();
    return *solved.error;
  }
  auto solution = solve_optimum(*model, options_);
  if (!solution) {
    solved.error = solution.error();
    return *solved.error;
  }
  solved.model = std::make_unique<ExactModel>(std::move(model).value());
  solved.solution = std::make_unique<ExactSolution>(std::move(solution).value());
  return Ok{};
}

Result<std::optional<double>> ExactOptimum::expected_return() {
  auto ready = ensure();
  if (!ready) {
    if (ready.error().code == ErrorCode::kLimitExceeded) return std::optional<double>();
    return ready.error();
  }
  return std::optional<double>(solved_->solution->expected_return);
}

TrainingEpisode MethodAdaptor::train_epoch(const StepObserver& /*on_step*/) {
  CASEVAC_ASSERT(false && "train_epoch on a method without training");
  return {};
}

MethodMove MethodAdaptor::next_move(const State& state, Rng& method_rng) {
  Method* method = player();
  CASEVAC_ASSERT(method != nullptr);
  return {method->act(state, method_rng), "", ""};
}

Result<std::optional<ActionValues>> MethodAdaptor::action_values(const State& /*state*/) {
  return std::optional<ActionValues>();
}

std::vector<double> MethodAdaptor::forecast(const State& state, int steps) const {
  return forecast_risk(scenario(), exact_estimate(scenario()), state.adversaries, steps);
}

Result<std::string> MethodAdaptor::network_json() const {
  return invalid_input("network: only the DQN has a network");
}

Result<Ok> MethodAdaptor::load_network(std::string_view /*json*/) {
  return invalid_input("network: only the DQN has a network");
}

}  // namespace casevac
