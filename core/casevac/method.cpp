#include "casevac/method.h"

namespace casevac {

PlayedStep play_step(const Scenario& scenario, const Rules& rules, const State& state,
                     Method& method, Rng& adversary_rng, Rng& method_rng) {
  const Action action = method.act(state, method_rng);
  CASEVAC_ASSERT(has_action(legal_action_mask(scenario, state), action));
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
  return nth_action(mask, static_cast<int>(rng.uniform_int(action_count(mask))));
}

}  // namespace casevac
