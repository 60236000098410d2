// The game as a reinforcement-learning environment, for an agent trained anywhere (the Python
// module's Env follows Gymnasium's API over it). A game is reset from a seed, its adversaries
// drawing from stream "adversary" of that seed as every unit's game does, so the moves of a
// `casevac run` game replay it exactly; it takes one action a step, and shows the improved DQN's
// observation (one-hot planes: the UAV, each adversary, the rewards left), the legal-action mask
// and, where the exact model's indices fit an int, the state's index in the exact model (the
// index a policy file or casevac.evaluate_policy is read by).
#pragma once

#include <cstdint>
#include <optional>
#include <span>

#include "casevac/game/game.h"
#include "casevac/game/rng.h"
#include "casevac/learn/dqn.h"

namespace casevac {

class Environment {
 public:
  /// The environment of `scenario` (with its adversaries' movements as they are to be played),
  /// under the game's default rules (the scenario's step cap truncates); starts reset to seed 0.
  explicit Environment(Scenario scenario);

  /// A new game: the initial state, the adversaries drawing from stream "adversary" of `seed`.
  void reset(uint64_t seed);

  struct Step {
    int reward = 0;
    bool terminated = false;  ///< won, captured or lost
    bool truncated = false;   ///< cut off by the step cap
  };
  /// Plays `action`. Errors: the game is over, or the action leaves the grid.
  Result<Step> step(Action action);

  const Scenario& scenario() const { return scenario_; }
  const State& state() const { return state_; }
  bool over() const { return state_.status != Status::kOngoing; }
  /// Bit a set when action a keeps the UAV on the grid.
  uint8_t action_mask() const { return legal_action_mask(scenario_, state_); }
  /// The number of observation values, and the current state's observation (that many).
  int observation_size() const;
  void observe(std::span<float> out) const;
  /// The current state's index in the exact model; none when the game is over or the model's
  /// states do not fit an int.
  std::optional<int> state_index() const;

 private:
  Scenario scenario_;
  Rules rules_;
  DqnConfig observation_;  ///< the improved DQN's, for its observation planes
  State state_;
  Rng adversary_;
};

}  // namespace casevac
