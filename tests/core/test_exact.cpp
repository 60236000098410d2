// The exact model: known optima, policy evaluation, step caps, and agreement with simulation.
#include <cmath>

#include "casevac/game/exact.h"
#include "casevac/plan/optimal_method.h"
#include "support.h"

using namespace casevac;
using casevac::testing::load_scenario;

namespace {

using Solved = casevac::testing::SolvedGame;

Solved solve(const Scenario& scenario, const Rules& rules) {
  return casevac::testing::solve_game(scenario, rules);
}

Solved solve(const Scenario& scenario) {
  return solve(scenario, default_rules(scenario));
}

}  // namespace

TEST_CASE("clockwise and counterclockwise optima are 294 (5x5) and 475 (9x9) exactly") {
  for (Movement m : {Movement::kClockwise, Movement::kCounterclockwise}) {
    const Solved five = solve(load_scenario("paper-5x5", m));
    CHECK(five.solution.expected_return == 294.0);
    CHECK(five.solution.success_probability == 1.0);
    const Solved nine = solve(load_scenario("paper-9x9", m));
    CHECK(nine.solution.expected_return == 475.0);
    CHECK(nine.solution.success_probability == 1.0);
  }
}

TEST_CASE("the optimal policy played in the simulator follows the 8-step path") {
  const Scenario s = load_scenario("paper-5x5");
  const Solved solved = solve(s);
  OptimalMethod optimal(solved.model, solved.solution);
  Rng adversary(1);
  Rng own(2);
  const EpisodeSummary episode = play_episode(s, default_rules(s), optimal, adversary, own);
  CHECK(episode.final_state.status == Status::kSuccess);
  CHECK(episode.final_state.score == 294);
  CHECK(episode.final_state.t == 8);
}

TEST_CASE("random adversaries: the optimum is below the deterministic one and matches simulation") {
  const Scenario s = load_scenario("paper-5x5", Movement::kRandom);
  const Solved solved = solve(s);
  CHECK(solved.solution.expected_return < 294.0);
  CHECK(solved.solution.expected_return > 280.0);
  OptimalMethod optimal(solved.model, solved.solution);
  Rng adversary(3);
  Rng own(4);
  const int games = 4000;
  double sum = 0;
  double sum_squares = 0;
  int successes = 0;
  for (int i = 0; i < games; ++i) {
    const State end = play_episode(s, default_rules(s), optimal, adversary, own).final_state;
    sum += end.score;
    sum_squares += double(end.score) * end.score;
    successes += end.status == Status::kSuccess;
  }
  const double mean = sum / games;
  const double standard_error = std::sqrt((sum_squares / games - mean * mean) / games);
  CHECK(std::abs(mean - solved.solution.expected_return) < 4 * standard_error + 1e-9);
  CHECK(successes == doctest::Approx(games * solved.solution.success_probability).epsilon(0.02));
}

TEST_CASE("evaluating the optimal policy gives the optimum") {
  for (const char* name : {"paper-5x5", "paper-9x9"}) {
    const Scenario s = load_scenario(name, Movement::kRandom);
    const Solved solved = solve(s);
    const auto evaluation = evaluate_policy(solved.model, solved.solution.policy.actions);
    REQUIRE(evaluation.ok());
    CHECK(evaluation->expected_return ==
          doctest::Approx(solved.solution.expected_return).epsilon(1e-9));
    CHECK(evaluation->success_probability == solved.solution.success_probability);
    CHECK(evaluation->always_terminates);
  }
}

TEST_CASE("a policy that cycles forever is worth -infinity and never succeeds") {
  const Scenario s = load_scenario("paper-5x5");
  auto model = ExactModel::build(s, default_rules(s));
  REQUIRE(model.ok());
  std::vector<Action> policy(model->state_count());
  for (int i = 0; i < model->state_count(); ++i) {
    policy[i] = model->legal(i, Action::kRight) ? Action::kRight : Action::kLeft;
  }
  const auto evaluation = evaluate_policy(*model, policy);
  REQUIRE(evaluation.ok());
  CHECK(std::isinf(evaluation->expected_return));
  CHECK(evaluation->expected_return < 0);
  CHECK(evaluation->success_probability == 0.0);
  CHECK(evaluation->termination_probability == 0.0);
  CHECK_FALSE(evaluation->always_terminates);
}

TEST_CASE("an illegal policy is rejected with a message") {
  const Scenario s = load_scenario("paper-5x5");
  auto model = ExactModel::build(s, default_rules(s));
  REQUIRE(model.ok());
  std::vector<Action> policy(model->state_count(), Action::kUp);
  const auto evaluation = evaluate_policy(*model, policy);
  REQUIRE_FALSE(evaluation.ok());
  CHECK(evaluation.error().message == "policy: illegal action 'up' at (0, 0)");
}

TEST_CASE("with a step cap, time is part of the state") {
  const Scenario s = load_scenario("paper-5x5");
  Rules rules = default_rules(s);
  rules.step_cap = 4;  // only the reward can be reached: three steps then +200
  const Solved short_game = solve(s, rules);
  CHECK(short_game.solution.expected_return == 197.0);
  CHECK(short_game.solution.success_probability == 0.0);
  CHECK(short_game.solution.policy.time_dependent);
  rules.step_cap = 8;
  CHECK(solve(s, rules).solution.expected_return == 294.0);
}

TEST_CASE("model states and game states map one to one") {
  const Scenario s = load_scenario("paper-9x9", Movement::kRandom);
  auto model = ExactModel::build(s, default_rules(s));
  REQUIRE(model.ok());
  CHECK(model->state_count() == 81 * 64 * 4);
  for (int i = 0; i < model->state_count(); i += 7) CHECK(model->index_of(model->state_at(i)) == i);
  CHECK(model->start() == model->index_of(initial_state(s)));
}

TEST_CASE("models beyond the memory limit are refused before any allocation, naming the sizes") {
  const Scenario s = load_scenario("paper-9x9");
  ExactOptions small;
  small.max_bytes = 1000;
  const auto too_big = ExactModel::build(s, default_rules(s), small);
  REQUIRE_FALSE(too_big.ok());
  CHECK(too_big.error().code == ErrorCode::kLimitExceeded);
  CHECK(too_big.error().message.find("has 20736 states and") != std::string::npos);
  CHECK(too_big.error().message.find("more than the limit of 1000 bytes") != std::string::npos);
  // A step cap of 10^8: the time-dependent policy alone would take 2 TB; refused at once (under
  // the sanitizers an attempted allocation would abort).
  ScenarioSpec capped = s.spec();
  capped.step_cap = 100'000'000;
  const Scenario long_game = casevac::testing::scenario_from(scenario_to_json(capped));
  const auto refused = ExactModel::build(long_game, default_rules(long_game));
  REQUIRE_FALSE(refused.ok());
  CHECK(refused.error().code == ErrorCode::kLimitExceeded);
  CHECK(refused.error().message.find("over 100000000 steps") != std::string::npos);
  Rules cutoff = default_rules(s);
  cutoff.lose_below_score = -100;
  CHECK(ExactModel::build(s, cutoff).error().code == ErrorCode::kInvalidInput);
}

TEST_CASE("state counts that overflow 64 bits saturate instead of wrapping") {
  // 32x32, 16 rewards, four adversaries patrolling the same 895 cells at random: 2^16 x 1024 x
  // 895^4 > 2^64 states.
  ScenarioSpec spec;
  spec.name = "huge";
  spec.size = 32;
  spec.start = {0, 0};
  spec.exits = {{31, 31}};
  for (int r = 0; r < 16; ++r) spec.rewards.push_back({{1, 2 * r}, 200});
  AdversarySpec adversary;
  for (int row = 4; row < 32; ++row) {
    for (int col = 0; col < 32; ++col) {
      if (row != 31 || col != 31) adversary.territory.push_back({row, col});
    }
  }
  adversary.start = adversary.territory.front();
  adversary.movement = Movement::kRandom;
  spec.adversaries.assign(4, adversary);
  const auto huge = make_scenario(spec);
  REQUIRE(huge.ok());
  const ExactSize size = exact_size(*huge, default_rules(*huge));
  CHECK(size.states == std::numeric_limits<uint64_t>::max());
  CHECK(size.bytes == std::numeric_limits<uint64_t>::max());
  const auto refused = ExactModel::build(*huge, default_rules(*huge));
  REQUIRE_FALSE(refused.ok());
  CHECK(refused.error().message.find("has more than 18446744073709551615 states") !=
        std::string::npos);
}

TEST_CASE("exact_size counts the states and transitions the model builds") {
  for (const char* name : {"paper-5x5", "paper-9x9", "ace"}) {
    for (const bool shared : {false, true}) {
      const Scenario s = load_scenario(name, Movement::kRandom);
      Rules rules = default_rules(s);
      rules.shared_random_coin = shared && s.patrol(0).is_loop();
      const auto model = ExactModel::build(s, rules);
      REQUIRE(model.ok());
      const ExactSize size = exact_size(s, rules);
      CHECK(size.states == static_cast<uint64_t>(model->state_count()));
      CHECK(size.transitions == model->transition_count());
    }
  }
}

TEST_CASE("a shared coin changes the random 9x9 game but not its deterministic ones") {
  const Scenario s = load_scenario("paper-9x9", Movement::kRandom);
  Rules shared = default_rules(s);
  shared.shared_random_coin = true;
  const double independent = solve(s).solution.expected_return;
  const double coin = solve(s, shared).solution.expected_return;
  CHECK(coin < 475.0);
  CHECK(independent < 475.0);
  CHECK(coin != independent);
}
