// The interface every method plays through, and the one episode loop.
//
// Learners (tabular Q-learning, DQN) and planners (the online MIP, the exact optimum) all sit
// behind `Method`: the loop asks `act` for a legal action, steps the game, reports the step to
// `observe`, and calls `end_episode` when the game is over. Randomness comes in through two
// streams: the adversaries' (the same for every method under one seed) and the method's own.
#pragma once

#include <functional>

#include "casevac/game.h"

namespace casevac {

class Method {
 public:
  virtual ~Method() = default;
  /// A legal action for the ongoing `state`.
  virtual Action act(const State& state, Rng& rng) = 0;
  /// The step just played from `before` with `action`.
  virtual void observe(const State& before, Action action, const StepResult& result) {
    (void)before, (void)action, (void)result;
  }
  /// The game ended (terminated or truncated) in `final_state`.
  virtual void end_episode(const State& final_state) { (void)final_state; }
};

/// Called after every step of an episode.
using StepObserver = std::function<void(const State& before, Action action, const StepResult&)>;

struct PlayedStep {
  Action action;
  StepResult result;
};

/// Asks `method` for an action, plays it and reports it back.
PlayedStep play_step(const Scenario& scenario, const Rules& rules, const State& state,
                     Method& method, Rng& adversary_rng, Rng& method_rng);

struct EpisodeSummary {
  State final_state;  ///< status, score and t of the finished game
};

/// Plays one game from the initial state until it terminates or is truncated.
EpisodeSummary play_episode(const Scenario& scenario, const Rules& rules, Method& method,
                            Rng& adversary_rng, Rng& method_rng,
                            const StepObserver& on_step = {});

/// Plays one game from the ongoing `start` (e.g. adversaries carried over from the previous game)
/// until it terminates or is truncated.
EpisodeSummary play_episode_from(const Scenario& scenario, const Rules& rules, const State& start,
                                 Method& method, Rng& adversary_rng, Rng& method_rng,
                                 const StepObserver& on_step = {});

/// Uniformly random legal moves.
class RandomMethod final : public Method {
 public:
  explicit RandomMethod(const Scenario& scenario) : scenario_(&scenario) {}
  Action act(const State& state, Rng& rng) override;

 private:
  const Scenario* scenario_;
};

}  // namespace casevac
