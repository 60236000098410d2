// The interface every method plays through, and the one episode loop.
//
// Learners (tabular Q-learning, DQN) and planners (the online MIP, the exact optimum) all sit
// behind `Method`: the loop asks `act` for a legal action, steps the game, reports the step to
// `observe`, and calls `end_episode` when the game is over. Randomness comes in through two
// streams: the adversaries' (the same for every method under one seed) and the method's own.
#pragma once

#include <functional>

#include "casevac/game/check.h"
#include "casevac/game/game.h"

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

struct EpisodeSummary {
  State final_state;  ///< status, score and t of the finished game
};

/// A learner's training epoch, as every learner reports it (its trace line, the page's charts).
struct TrainingEpisode {
  int epoch = 0;
  double epsilon = 0;
  int steps = 0;
  int score = 0;
  Status status = Status::kOngoing;
};

// The loop is a template over the method's type (any Method) so that a learner's hot loop calls
// its final class directly, without virtual calls: the same code, inlined.

/// Asks `method` for an action, plays it and reports it back.
template <class M>
PlayedStep play_step(const Scenario& scenario, const Rules& rules, const State& state, M& method,
                     Rng& adversary_rng, Rng& method_rng) {
  const Action action = method.act(state, method_rng);
  CASEVAC_ASSERT(has_action(legal_action_mask(scenario, state), action));
  PlayedStep played{action, step(scenario, rules, state, action, adversary_rng)};
  method.observe(state, action, played.result);
  return played;
}

/// Plays one game from the ongoing `start` (e.g. adversaries carried over from the previous game)
/// until it terminates or is truncated.
template <class M>
EpisodeSummary play_episode_from(const Scenario& scenario, const Rules& rules, const State& start,
                                 M& method, Rng& adversary_rng, Rng& method_rng,
                                 const StepObserver& on_step = {}) {
  CASEVAC_ASSERT(start.status == Status::kOngoing);
  State state = start;
  while (state.status == Status::kOngoing) {
    const PlayedStep played = play_step(scenario, rules, state, method, adversary_rng, method_rng);
    if (on_step) on_step(state, played.action, played.result);
    assign_fields(state, played.result.next, scenario.adversary_count());
  }
  method.end_episode(state);
  return EpisodeSummary{state};
}

/// Plays one game from the initial state until it terminates or is truncated.
template <class M>
EpisodeSummary play_episode(const Scenario& scenario, const Rules& rules, M& method,
                            Rng& adversary_rng, Rng& method_rng, const StepObserver& on_step = {}) {
  return play_episode_from(scenario, rules, initial_state(scenario), method, adversary_rng,
                           method_rng, on_step);
}

/// A uniformly random action of `mask` (one draw from `rng`).
inline Action random_action(uint8_t mask, Rng& rng) {
  return nth_action(mask, static_cast<int>(rng.uniform_int(action_count(mask))));
}

/// Uniformly random legal moves.
class RandomMethod final : public Method {
 public:
  explicit RandomMethod(const Scenario& scenario) : scenario_(&scenario) {}
  Action act(const State& state, Rng& rng) override;

 private:
  const Scenario* scenario_;
};

}  // namespace casevac
