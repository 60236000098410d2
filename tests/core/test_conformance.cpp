// The conformance battery: every scenario in assets/ (with every movement its territories
// allow) must satisfy the game's invariants under random play.
#include "casevac/game/exact.h"
#include "casevac/game/method.h"
#include "support.h"

using namespace casevac;

namespace {

std::vector<Scenario> every_variant() {
  std::vector<Scenario> variants;
  for (const std::string& file : casevac::testing::scenario_files()) {
    const Scenario base = casevac::testing::scenario_from(casevac::testing::read_text(file));
    variants.push_back(base);
    for (Movement m : {Movement::kClockwise, Movement::kCounterclockwise, Movement::kRandom}) {
      auto moved = with_movement(base, m);
      if (moved.ok()) variants.push_back(*moved);
    }
  }
  return variants;
}

bool is_allowed_reward(const Scenario& s, int reward) {
  if (reward == s.scheme().step || reward == s.scheme().capture || reward == s.scheme().exit) {
    return true;
  }
  for (int r = 0; r < s.reward_count(); ++r) {
    if (reward == s.reward_value(r)) return true;
  }
  return false;
}

// Plays random games and checks every step; returns a hash of the whole trace.
uint64_t check_random_play(const Scenario& s, uint64_t seed, int games) {
  uint64_t trace = 0;
  casevac::testing::play_random_games(
      s, seed, games, 400, [&](const State& before, Action, const StepResult& r) {
        const State& next = r.next;
        REQUIRE(s.grid().distance(before.agent, next.agent) == 1);
        for (int k = 0; k < s.adversary_count(); ++k) {
          REQUIRE(s.patrol(k).position(next.adversaries[k]) >= 0);
          REQUIRE(s.grid().distance(before.adversaries[k], next.adversaries[k]) == 1);
        }
        REQUIRE(is_allowed_reward(s, r.reward));
        REQUIRE((next.collected & ~s.all_rewards()) == 0u);
        REQUIRE((before.collected & ~next.collected) == 0u);  // never uncollected
        REQUIRE(r.terminated ==
                (next.status != Status::kOngoing && next.status != Status::kTruncated));
        REQUIRE(next.t == before.t + 1);
        REQUIRE(next.score == before.score + r.reward);
        trace = hash_state(next, trace ^ 0x9e3779b97f4a7c15ULL);
      });
  return trace;
}

}  // namespace

TEST_CASE("conformance: random play keeps every invariant, and the same seed gives the same trace") {
  for (const Scenario& s : every_variant()) {
    CAPTURE(s.name());
    CAPTURE(movement_name(s.patrol(0).movement()));
    const uint64_t first = check_random_play(s, 17, 30);
    CHECK(check_random_play(s, 17, 30) == first);
    CHECK(check_random_play(s, 18, 30) != first);
  }
}

TEST_CASE("conformance: the exact optimum exists and is bounded by the best conceivable route") {
  for (const Scenario& s : every_variant()) {
    CAPTURE(s.name());
    auto model = ExactModel::build(s, default_rules(s));
    REQUIRE(model.ok());
    auto solution = solve_optimum(*model);
    REQUIRE(solution.ok());
    int ceiling = s.scheme().exit;
    for (int r = 0; r < s.reward_count(); ++r) ceiling += s.reward_value(r);
    CHECK(solution->expected_return <= ceiling);
    CHECK(solution->success_probability >= 0.0);
    CHECK(solution->success_probability <= 1.0);
  }
}
