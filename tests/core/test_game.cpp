// The game rules of spec sections 1-2, one rule per test.
#include <limits>
#include <map>
#include <set>
#include <vector>

#include "casevac/game/game.h"
#include "support.h"

using namespace casevac;
using casevac::testing::load_scenario;

namespace {

// A 5x5 state with the UAV on `agent`, the adversary on `adversary` and t = `t`.
State at(const Scenario& s, Cell agent, Cell adversary, uint32_t collected = 0) {
  State state = initial_state(s);
  state.agent = static_cast<int16_t>(s.grid().index(agent));
  state.adversaries[0] = static_cast<int16_t>(s.grid().index(adversary));
  state.collected = collected;
  return state;
}

StepResult only_outcome(const Scenario& s, const Rules& rules, const State& state, Action a) {
  const auto outcomes = next_state_distribution(s, rules, state, a);
  REQUIRE(outcomes.size() == 1);
  CHECK(outcomes[0].probability == 1.0);
  return outcomes[0].result;
}

}  // namespace

TEST_CASE("the UAV moves first, then the adversary; capture is co-location at the end") {
  const Scenario s = load_scenario("paper-5x5");  // clockwise: (1, 1) -> (1, 2)
  const Rules rules = default_rules(s);
  const StepResult captured = only_outcome(s, rules, at(s, {0, 2}, {1, 1}), Action::kDown);
  CHECK(captured.next.status == Status::kCaptured);
  CHECK(captured.reward == -1000);
  CHECK(captured.terminated);
  CHECK_FALSE(captured.truncated);
  CHECK(captured.events == kEventCaptured);
}

TEST_CASE("a swap of cells is not a capture") {
  const Scenario s = load_scenario("paper-5x5");
  const StepResult swap = only_outcome(s, default_rules(s), at(s, {1, 2}, {1, 1}), Action::kLeft);
  CHECK(swap.next.status == Status::kOngoing);
  CHECK(swap.reward == -1);
  CHECK(s.grid().cell(swap.next.adversaries[0]) == Cell{1, 2});
}

TEST_CASE("the UAV may enter the adversary's current cell when it moves away") {
  const Scenario s = load_scenario("paper-5x5");
  const StepResult safe = only_outcome(s, default_rules(s), at(s, {0, 1}, {1, 1}), Action::kDown);
  CHECK(safe.next.status == Status::kOngoing);
  CHECK(s.grid().cell(safe.next.agent) == Cell{1, 1});
}

TEST_CASE("no waiting and no leaving the grid") {
  const Scenario s = load_scenario("paper-5x5");
  const State corner = initial_state(s);
  CHECK(legal_action_mask(s, corner) == 0b0110);  // right and down only
  CHECK(legal_action_mask(s, at(s, {2, 0}, {1, 1})) == 0b0111);
  CHECK(legal_action_mask(s, at(s, {3, 3}, {1, 1})) == 0b1111);
  for (Action a : kActions) {
    if ((legal_action_mask(s, corner) >> static_cast<int>(a)) & 1) {
      CHECK(only_outcome(s, default_rules(s), corner, a).next.agent != corner.agent);
    }
  }
}

TEST_CASE("a reward pays on first entry only, replacing the step reward") {
  const Scenario s = load_scenario("paper-5x5");
  const Rules rules = default_rules(s);
  const StepResult first = only_outcome(s, rules, at(s, {1, 2}, {3, 3}), Action::kDown);
  CHECK(first.reward == 200);
  CHECK(first.next.collected == 1u);
  CHECK(first.events == kEventCollected);
  const StepResult again = only_outcome(s, rules, at(s, {1, 2}, {3, 3}, 1), Action::kDown);
  CHECK(again.reward == -1);
  CHECK(again.events == 0);
}

TEST_CASE("the exit after every reward wins; before, the early-exit rule applies") {
  const Scenario s = load_scenario("paper-5x5");
  Rules rules = default_rules(s);
  const StepResult win = only_outcome(s, rules, at(s, {3, 4}, {1, 1}, 1), Action::kDown);
  CHECK(win.reward == 100);
  CHECK(win.next.status == Status::kSuccess);
  CHECK(win.terminated);
  const StepResult early = only_outcome(s, rules, at(s, {3, 4}, {1, 1}), Action::kDown);
  CHECK(early.reward == -1);
  CHECK(early.next.status == Status::kOngoing);
  CHECK(early.events == kEventEarlyExit);
  rules.early_exit = EarlyExit::kEndAsLoss;
  const StepResult loss = only_outcome(s, rules, at(s, {3, 4}, {1, 1}), Action::kDown);
  CHECK(loss.next.status == Status::kFailed);
  CHECK(loss.reward == -1);
  rules.early_exit_pays_exit = true;  // the DQN random files (D5)
  CHECK(only_outcome(s, rules, at(s, {3, 4}, {1, 1}), Action::kDown).reward == 100);
  rules = default_rules(s);
  rules.early_exit = EarlyExit::kEndAsSuccess;  // the online-optimization code (O10)
  const StepResult counted = only_outcome(s, rules, at(s, {3, 4}, {1, 1}), Action::kDown);
  CHECK(counted.next.status == Status::kSuccess);
  CHECK(counted.reward == -1);
}

TEST_CASE("a step cap truncates without terminating") {
  const Scenario s = load_scenario("paper-5x5");
  Rules rules = default_rules(s);
  rules.step_cap = 2;
  State state = initial_state(s);
  state = only_outcome(s, rules, state, Action::kRight).next;
  const StepResult last = only_outcome(s, rules, state, Action::kRight);
  CHECK(last.truncated);
  CHECK_FALSE(last.terminated);
  CHECK(last.next.status == Status::kTruncated);
  CHECK(last.next.t == 2);
}

TEST_CASE("a score cutoff loses the game (DQN min_reward)") {
  const Scenario s = load_scenario("paper-5x5");
  Rules rules = default_rules(s);
  rules.lose_below_score = -100;
  State state = at(s, {0, 0}, {1, 1});
  state.score = -100;
  const StepResult lost = only_outcome(s, rules, state, Action::kRight);
  CHECK(lost.next.score == -101);
  CHECK(lost.next.status == Status::kFailed);
  CHECK(lost.terminated);
}

TEST_CASE("a score saturates at the 32-bit limits instead of wrapping") {
  const Scenario s = load_scenario("paper-5x5");
  const Rules rules = default_rules(s);
  State state = at(s, {0, 0}, {1, 1});
  state.score = std::numeric_limits<int32_t>::min() + 1;
  CHECK(only_outcome(s, rules, state, Action::kRight).next.score ==
        std::numeric_limits<int32_t>::min());
  state.score = std::numeric_limits<int32_t>::min();
  CHECK(only_outcome(s, rules, state, Action::kRight).next.score ==
        std::numeric_limits<int32_t>::min());
  state = at(s, {1, 2}, {3, 3});  // one move down to the reward (200)
  state.score = std::numeric_limits<int32_t>::max() - 10;
  const StepResult collected = only_outcome(s, rules, state, Action::kDown);
  CHECK(collected.reward == 200);
  CHECK(collected.next.score == std::numeric_limits<int32_t>::max());
}

TEST_CASE("random adversaries move only to ring neighbours, 1/2 each") {
  const Scenario s = load_scenario("paper-5x5", Movement::kRandom);
  const Patrol& patrol = s.patrol(0);
  for (int cell : patrol.territory()) {
    State state = at(s, {0, 0}, s.grid().cell(cell));
    const auto outcomes = next_state_distribution(s, default_rules(s), state, Action::kRight);
    REQUIRE(outcomes.size() == 2);
    std::set<int> next;
    for (const Outcome& o : outcomes) {
      CHECK(o.probability == 0.5);
      next.insert(o.result.next.adversaries[0]);
    }
    CHECK(next == std::set<int>{patrol.clockwise_next(cell), patrol.counterclockwise_next(cell)});
  }
}

TEST_CASE("the simulator samples the exact distribution") {
  const Scenario s = load_scenario("paper-5x5", Movement::kRandom);
  const State state = at(s, {0, 0}, {1, 2});
  std::map<int, int> counts;
  Rng rng(11);
  const int draws = 20000;
  for (int i = 0; i < draws; ++i) {
    ++counts[step(s, default_rules(s), state, Action::kRight, rng).next.adversaries[0]];
  }
  REQUIRE(counts.size() == 2);
  for (const auto& [cell, count] : counts) {
    CHECK(std::abs(count - draws / 2) < 300);  // about 4.2 standard deviations
  }
}

TEST_CASE("independent random adversaries versus one shared coin (E3)") {
  const Scenario s = load_scenario("paper-9x9", Movement::kRandom);
  Rules rules = default_rules(s);
  const State start = initial_state(s);
  CHECK(next_state_distribution(s, rules, start, Action::kRight).size() == 4);
  rules.shared_random_coin = true;
  const auto shared = next_state_distribution(s, rules, start, Action::kRight);
  REQUIRE(shared.size() == 2);
  const Patrol& a = s.patrol(0);
  const Patrol& b = s.patrol(1);
  CHECK(shared[0].result.next.adversaries[0] == a.clockwise_next(a.start()));
  CHECK(shared[0].result.next.adversaries[1] == b.clockwise_next(b.start()));
  CHECK(shared[1].result.next.adversaries[0] == a.counterclockwise_next(a.start()));
  CHECK(shared[1].result.next.adversaries[1] == b.counterclockwise_next(b.start()));
  const Scenario ace = load_scenario("ace");
  Rules ace_rules = default_rules(ace);
  ace_rules.shared_random_coin = true;
  CHECK_FALSE(check_rules(ace, ace_rules).ok());
}

TEST_CASE("deterministic adversaries consume no randomness") {
  const Scenario s = load_scenario("paper-5x5");
  Rng rng(1);
  Rng untouched(1);
  (void)step(s, default_rules(s), initial_state(s), Action::kRight, rng);
  CHECK(rng.next_u64() == untouched.next_u64());
}

TEST_CASE("the optimal 8-step path of spec 2.4 scores 294 against the clockwise adversary") {
  const Scenario s = load_scenario("paper-5x5");
  const Rules rules = default_rules(s);
  // (2, 1) at t = 3, the centre at t = 4, (2, 3) at t = 5 while the adversary is on (3, 2).
  const Action path[] = {Action::kDown,  Action::kDown, Action::kRight, Action::kRight,
                         Action::kRight, Action::kDown, Action::kDown,  Action::kRight};
  State state = initial_state(s);
  Rng rng(0);
  for (Action a : path) state = step(s, rules, state, a, rng).next;
  CHECK(state.status == Status::kSuccess);
  CHECK(state.score == 294);
  CHECK(state.t == 8);
}

TEST_CASE("action masks: counts and the i-th action of every mask") {
  for (unsigned m = 0; m < 16; ++m) {
    const auto mask = static_cast<uint8_t>(m);
    std::vector<Action> listed;
    for (Action a : kActions) {
      if (has_action(mask, a)) listed.push_back(a);
    }
    CHECK(action_count(mask) == static_cast<int>(listed.size()));
    for (std::size_t i = 0; i < listed.size(); ++i) {
      CHECK(nth_action(mask, static_cast<int>(i)) == listed[i]);
    }
  }
}

TEST_CASE("assign_fields copies every field of a state") {
  State from;
  from.agent = 7;
  from.adversaries = kNoAdversaries;
  from.adversaries[0] = 3;
  from.adversaries[1] = 11;
  from.adversaries[2] = 5;
  from.collected = 2;
  from.t = 41;
  from.score = -17;
  from.status = Status::kTruncated;
  State to;
  assign_fields(to, from, 3);
  CHECK(to == from);
}
