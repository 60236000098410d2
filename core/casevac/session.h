// An interactive game: one scenario, one seed, played step by step. The web page drives one
// Session per view (through thin embind bindings); the tests drive it natively.
//
// Randomness follows the project's streams: the adversaries draw from stream "adversary" of the
// seed, so the same seed replays the same adversary moves whatever the UAV does.
#pragma once

#include <memory>
#include <optional>
#include <string_view>

#include "casevac/exact.h"

namespace casevac {

struct OptimumSummary {
  double expected_return = 0;
  double success_probability = 0;
  int states = 0;
};

class Session {
 public:
  /// Replaces the scenario (validated by the same code as the CLI) and resets with seed 0.
  Result<Ok> load(std::string_view scenario_json);
  bool loaded() const { return scenario_.has_value(); }
  const Scenario& scenario() const { return *scenario_; }
  const Rules& rules() const { return rules_; }

  /// A new game with the given seed.
  void reset(uint64_t seed);
  const State& state() const { return state_; }
  uint64_t seed() const { return seed_; }

  /// Plays `action`, or the optimal move when nullopt. Errors: no scenario, game over, illegal.
  Result<StepResult> step(std::optional<Action> action);

  /// The exact optimum of the loaded scenario (computed on first use, then kept).
  Result<OptimumSummary> optimum();

  /// The optimal action in the current state.
  Result<Action> optimal_action();

 private:
  Result<Ok> ensure_optimum();

  std::optional<Scenario> scenario_;
  Rules rules_;
  State state_;
  uint64_t seed_ = 0;
  Rng adversary_rng_;
  std::unique_ptr<ExactModel> model_;
  std::unique_ptr<ExactSolution> solution_;
};

}  // namespace casevac
