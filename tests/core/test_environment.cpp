// The game as an environment for agents trained anywhere, and the policy file that scores them:
// an episode replays from its seed, its observation is the improved DQN's, its state index the
// exact model's; a policy file reads back, and every malformed one names its field.
#include "casevac/game/policy_file.h"
#include "casevac/methods/environment.h"
#include "support.h"

using namespace casevac;
using casevac::testing::load_scenario;

TEST_CASE("an environment replays an episode from its seed, with the exact model's state index") {
  const Scenario random = load_scenario("paper-5x5", Movement::kRandom);
  Environment a(random);
  Environment b(random);
  a.reset(7);
  b.reset(7);
  CHECK(a.state_index() == 0);  // the start: nothing collected, UAV and patrol on their starts
  std::vector<float> planes(static_cast<std::size_t>(a.observation_size()));
  a.observe(planes);
  CHECK(std::count(planes.begin(), planes.end(), 1.0f) >= 2);  // the UAV and the adversary
  const ExactModel model = ExactModel::build(random, default_rules(random)).value();
  // The optimal policy, which ends the game (success probability 1): the first legal move may
  // walk back and forth clear of the patrol forever (the scenario has no step cap).
  const ExactSolution optimum = solve_optimum(model).value();
  REQUIRE(optimum.success_probability > 1 - 1e-9);
  while (!a.over()) {
    CHECK(model.index_of(a.state()) == a.state_index());
    const Action action =
        optimum.policy.at(model.index_of(a.state()), a.state().t, model.state_count());
    CHECK(a.step(action).value().reward == b.step(action).value().reward);
    CHECK(a.state() == b.state());
  }
  REQUIRE(a.over());
  CHECK_FALSE(a.state_index().has_value());
  CHECK(a.step(Action::kUp).error().message.rfind("the game is over", 0) == 0);
  a.reset(7);
  CHECK(a.step(Action::kUp).error().message == "action 'up' leaves the grid at (0, 0)");
}

TEST_CASE("a policy file reads back as its actions, and names what is wrong with it") {
  const std::vector<Action> actions{Action::kRight, Action::kDown, Action::kLeft, Action::kUp};
  CHECK(policy_json(actions) ==
        R"({"actions":"RDLU","format":"casevac-policy","states":4,"version":1})");
  CHECK(parse_policy(policy_json(actions)).value() == actions);
  const std::pair<const char*, const char*> refused[] = {
      {"[]", "policy: must be a JSON object"},
      {R"({"format":"x","version":1,"states":0,"actions":""})",
       "policy: format: must be \"casevac-policy\""},
      {R"({"format":"casevac-policy","version":2,"states":0,"actions":""})",
       "policy: version: must be 1"},
      {R"({"format":"casevac-policy","version":1,"states":2,"actions":"R"})",
       "policy: actions: holds 1 letters, not one per state (states: 2)"},
      {R"({"format":"casevac-policy","version":1,"states":2,"actions":"RX"})",
       "policy: actions: letter 1 is 'X' (the letters are U, R, D and L)"},
      {R"({"format":"casevac-policy","version":1,"states":0,"actions":"","colour":1})",
       "policy: colour: unknown field"},
      {R"({"format":"casevac-policy","format":"casevac-policy","version":1,"states":0,"actions":""})",
       "policy: format: appears twice (duplicate key)"},
  };
  // Not a structured binding: CAPTURE's lambda cannot capture one in clang 14 (the wasm build).
  for (const auto& entry : refused) {
    const char* text = entry.first;
    CAPTURE(text);
    CHECK(parse_policy(text).error().message == entry.second);
  }
  const Scenario five = load_scenario("paper-5x5");
  const ExactModel model = ExactModel::build(five, default_rules(five)).value();
  CHECK(check_policy(model, actions).error().message ==
        "policy: has 4 actions, the game's exact model 400 states");
  std::vector<Action> up(static_cast<std::size_t>(model.state_count()), Action::kUp);
  CHECK(check_policy(model, up).error().message ==
        "policy: state 0: 'up' leaves the grid at (0, 0)");
}
