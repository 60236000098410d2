#include "casevac/method.h"

#include <bit>

namespace casevac {

PlayedStep play_step(const Scenario& scenario, const Rules& rules, const State& state,
                     Method& method, Rng& adversary_rng, Rng& method_rng) {
  const Action action = method.act(state, method_rng);
  CASEVAC_ASSERT((legal_action_mask(scenario, state) >> static_cast<int>(action)) & 1);
  PlayedStep played{action, step(scenario, rules, state, action, adversary_rng)};
  method.observe(state, action, played.result);
  return played;
}

EpisodeSummary play_episode(const Scenario& scenario, const Rules& rules, Method& method,
                            Rng& adversary_rng, Rng& method_rng, const StepObserver& on_step) {
  return play_episode_from(scenario, rules, initial_state(scenario), method, adversary_rng,
                           method_rng, on_step);
}

EpisodeSummary play_episode_from(const Scenario& scenario, const Rules& rules, const State& start,
                                 Method& method, Rng& adversary_rng, Rng& method_rng,
                                 const StepObserver& on_step) {
  CASEVAC_ASSERT(start.status == Status::kOngoing);
  State state = start;
  while (state.status == Status::kOngoing) {
    const PlayedStep played = play_step(scenario, rules, state, method, adversary_rng, method_rng);
    if (on_step) on_step(state, played.action, played.result);
    state = played.result.next;
  }
  method.end_episode(state);
  return EpisodeSummary{state};
}

Action RandomMethod::act(const State& state, Rng& rng) {
  const uint8_t mask = legal_action_mask(*scenario_, state);
  uint64_t pick = rng.uniform_int(static_cast<uint64_t>(std::popcount(mask)));
  for (Action a : kActions) {
    if (((mask >> static_cast<int>(a)) & 1) && pick-- == 0) return a;
  }
  CASEVAC_ASSERT(false);
  return Action::kUp;
}

}  // namespace casevac
