#include "casevac/methods/environment.h"

#include <limits>

#include "casevac/game/exact.h"

namespace casevac {

Environment::Environment(Scenario scenario)
    : scenario_(std::move(scenario)),
      rules_(default_rules(scenario_)),
      observation_(dqn_config(Profile::kImproved, scenario_)) {
  reset(0);
}

void Environment::reset(uint64_t seed) {
  state_ = initial_state(scenario_);
  adversary_ = Rng::stream(seed, "adversary");
}

Result<Environment::Step> Environment::step(Action action) {
  if (over()) {
    return invalid_input("the game is over (" + std::string(status_name(state_.status)) +
                         "): reset to play again");
  }
  if (!has_action(action_mask(), action)) {
    return invalid_input("action '" + std::string(action_name(action)) + "' leaves the grid at " +
                         to_string(scenario_.grid().cell(state_.agent)));
  }
  const StepResult result = casevac::step(scenario_, rules_, state_, action, adversary_);
  state_ = result.next;
  return Step{result.reward, result.terminated, result.truncated};
}

int Environment::observation_size() const {
  return dqn_input_size(scenario_, observation_);
}

void Environment::observe(std::span<float> out) const {
  CASEVAC_ASSERT(out.size() == static_cast<std::size_t>(observation_size()));
  Eigen::Map<Eigen::VectorXf> planes(out.data(), static_cast<Eigen::Index>(out.size()));
  encode_observation(scenario_, observation_, state_, planes);
}

std::optional<int> Environment::state_index() const {
  if (over() ||
      game_state_count(scenario_) > static_cast<uint64_t>(std::numeric_limits<int>::max())) {
    return std::nullopt;
  }
  return game_state_index(scenario_, state_.collected, state_.agent, state_.adversaries);
}

}  // namespace casevac
