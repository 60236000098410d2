#include "casevac/session.h"

namespace casevac {

Result<Ok> Session::load(std::string_view scenario_json) {
  CASEVAC_TRY(Scenario scenario, parse_scenario(scenario_json));
  scenario_ = std::move(scenario);
  rules_ = default_rules(*scenario_);
  model_.reset();
  solution_.reset();
  reset(0);
  return Ok{};
}

void Session::reset(uint64_t seed) {
  seed_ = seed;
  adversary_rng_ = Rng::stream(seed, "adversary");
  if (scenario_) state_ = initial_state(*scenario_);
}

Result<StepResult> Session::step(std::optional<Action> action) {
  if (!scenario_) return invalid_input("no scenario loaded");
  if (state_.status != Status::kOngoing) {
    return invalid_input("the game is over (" + std::string(status_name(state_.status)) +
                         "): reset to play again");
  }
  if (!action) {
    CASEVAC_TRY(action, optimal_action());
  }
  if (!has_action(legal_action_mask(*scenario_, state_), *action)) {
    return invalid_input("action '" + std::string(action_name(*action)) + "' leaves the grid at " +
                         to_string(scenario_->grid().cell(state_.agent)));
  }
  const StepResult result = casevac::step(*scenario_, rules_, state_, *action, adversary_rng_);
  state_ = result.next;
  return result;
}

Result<Ok> Session::ensure_optimum() {
  if (!scenario_) return invalid_input("no scenario loaded");
  if (solution_) return Ok{};
  CASEVAC_TRY(ExactModel model, ExactModel::build(*scenario_, rules_));
  CASEVAC_TRY(ExactSolution solution, solve_optimum(model));
  model_ = std::make_unique<ExactModel>(std::move(model));
  solution_ = std::make_unique<ExactSolution>(std::move(solution));
  return Ok{};
}

Result<OptimumSummary> Session::optimum() {
  CASEVAC_CHECK_OK(ensure_optimum());
  return OptimumSummary{solution_->expected_return, solution_->success_probability,
                        model_->state_count()};
}

Result<Action> Session::optimal_action() {
  CASEVAC_CHECK_OK(ensure_optimum());
  if (state_.status != Status::kOngoing) return invalid_input("the game is over");
  return solution_->policy.at(model_->index_of(state_), state_.t, model_->state_count());
}

}  // namespace casevac
