// Games of the online planner for the planner suites: seeds 1..games, each game's estimate from
// watching its own adversaries (observe_adversaries), its adversaries moving on the seed's
// "adversary" stream, every move observed by the planner as the game plays it.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include <doctest/doctest.h>

#include "casevac/game/method.h"
#include "casevac/plan/online.h"

namespace casevac::testing {

/// Plays `games` games on `s`: at every ongoing state, `decide(seed, state, planner)` gives the
/// move to play (none: the game stops there). Returns each game's last state.
template <class Decide>
std::vector<State> play_planner_games(const Scenario& s, const OnlineConfig& config, int games,
                                      Decide decide) {
  std::vector<State> ends;
  const Rules rules = online_rules(s, config);
  for (uint64_t seed = 1; seed <= static_cast<uint64_t>(games); ++seed) {
    auto estimate = observe_adversaries(s, config, seed);
    REQUIRE(estimate.ok());
    OnlinePlanner planner(s, config, *estimate);
    Rng adversary = Rng::stream(seed, "adversary");
    State state = initial_state(s);
    while (state.status == Status::kOngoing) {
      const std::optional<Action> action = decide(seed, state, planner);
      if (!action) break;
      const StepResult result = step(s, rules, state, *action, adversary);
      planner.observe(state, *action, result);
      state = result.next;
    }
    ends.push_back(state);
  }
  return ends;
}

}  // namespace casevac::testing
