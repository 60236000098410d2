// Tabular Q-learning: the epsilon schedule of spec 3.3, the reference quirks T2-T4, learning,
// and the exact scoring of greedy policies (Tables 1 and 5).
#include <cmath>

#include "casevac/learn/tabular.h"
#include "support.h"

using namespace casevac;
using casevac::testing::load_scenario;

namespace {

struct Exact {
  ExactModel model;
  double optimum;
};

Exact exact_for(const Scenario& scenario, const TabularConfig& config) {
  Rules rules = tabular_rules(scenario, config);
  rules.step_cap.reset();
  auto solved = casevac::testing::solve_game(scenario, rules);
  return {std::move(solved.model), solved.solution.expected_return};
}

// Epsilon used by 1-based episode k.
double epsilon_of_episode(const Scenario& s, const TabularConfig& config, int k) {
  TabularLearner learner(s, config);
  for (int i = 1; i < k; ++i) learner.end_episode(initial_state(s));
  return learner.epsilon();
}

StepResult transition(const Scenario& s, const State& from, Cell to, int reward, bool terminated,
                      uint32_t collected_after) {
  StepResult r;
  r.next = from;
  r.next.agent = static_cast<int16_t>(s.grid().index(to));
  r.next.collected = collected_after;
  r.reward = reward;
  r.terminated = terminated;
  return r;
}

State at(const Scenario& s, Cell cell, uint32_t collected = 0) {
  State state = initial_state(s);
  state.agent = static_cast<int16_t>(s.grid().index(cell));
  state.collected = collected;
  return state;
}

}  // namespace

TEST_CASE("the reference epsilon schedule matches spec 3.3") {
  const Scenario five = load_scenario("paper-5x5");
  const TabularConfig c1000 = tabular_config(Profile::kReference, five, 1000);
  CHECK(c1000.epsilon_beta == 45'000'000.0);
  CHECK(epsilon_of_episode(five, c1000, 1) == 1.0);
  CHECK(epsilon_of_episode(five, c1000, 250) == doctest::Approx(0.8914).epsilon(1e-3));
  CHECK(epsilon_of_episode(five, c1000, 500) == doctest::Approx(0.3979).epsilon(1e-3));
  CHECK(epsilon_of_episode(five, c1000, 750) == doctest::Approx(0.04473).epsilon(1e-3));
  CHECK(epsilon_of_episode(five, c1000, 1000) == doctest::Approx(6.442e-4).epsilon(1e-3));
  const Scenario nine = load_scenario("paper-9x9");
  const TabularConfig c2500 = tabular_config(Profile::kReference, nine, 2500);
  CHECK(c2500.epsilon_beta == 1e9);
  CHECK(epsilon_of_episode(nine, c2500, 1000) == doctest::Approx(0.717).epsilon(1e-3));
  CHECK(epsilon_of_episode(nine, c2500, 2500) == doctest::Approx(5.542e-3).epsilon(1e-3));
  const TabularConfig c5000 = tabular_config(Profile::kReference, nine, 5000);
  CHECK(c5000.epsilon_beta == 4.5e9);
  CHECK(epsilon_of_episode(nine, c5000, 2500) == doctest::Approx(0.3147).epsilon(1e-3));
  CHECK(epsilon_of_episode(nine, c5000, 5000) == doctest::Approx(9.697e-5).epsilon(1e-3));
}

TEST_CASE("profiles differ exactly in the documented switches") {
  const Scenario nine = load_scenario("paper-9x9", Movement::kRandom);
  const TabularConfig reference = tabular_config(Profile::kReference, nine, 2500);
  const TabularConfig paper = tabular_config(Profile::kPaper, nine, 2500);
  CHECK(reference.bootstrap_with_pre_step_level);
  CHECK(reference.bootstrap_over_illegal_actions);
  CHECK(reference.bootstrap_terminal_steps);
  CHECK_FALSE(reference.step_cap);
  CHECK(tabular_rules(nine, reference).shared_random_coin);
  CHECK_FALSE(paper.bootstrap_with_pre_step_level);
  CHECK_FALSE(paper.bootstrap_over_illegal_actions);
  CHECK_FALSE(paper.bootstrap_terminal_steps);
  CHECK(paper.step_cap == 810);
  CHECK_FALSE(tabular_rules(nine, paper).shared_random_coin);
  CHECK(paper.alpha == reference.alpha);
  CHECK(paper.epsilon_beta == reference.epsilon_beta);
}

TEST_CASE("T2: the reference bootstrap reads the pre-step flag level") {
  const Scenario s = load_scenario("paper-5x5");
  for (Profile profile : {Profile::kReference, Profile::kPaper}) {
    TabularLearner learner(s, tabular_config(profile, s, 1000));
    learner.q(0, s.grid().index({2, 2}), Action::kRight) = 10.0;  // level 0 at the flag
    learner.q(1, s.grid().index({2, 2}), Action::kRight) = 50.0;  // level 1 at the flag
    const State before = at(s, {1, 2});
    learner.observe(before, Action::kDown, transition(s, before, {2, 2}, 200, false, 1));
    const double bootstrap = profile == Profile::kReference ? 10.0 : 50.0;
    CHECK(learner.q(0, s.grid().index({1, 2}), Action::kDown) ==
          doctest::Approx(0.99 * (200 + 0.99 * bootstrap)));
  }
}

TEST_CASE("T3: the reference max includes the never-updated illegal actions") {
  const Scenario s = load_scenario("paper-5x5");
  for (Profile profile : {Profile::kReference, Profile::kPaper}) {
    TabularLearner learner(s, tabular_config(profile, s, 1000));
    const int corner = s.grid().index({0, 0});
    learner.q(0, corner, Action::kRight) = -5.0;  // legal
    learner.q(0, corner, Action::kDown) = -7.0;   // legal; up and left stay 0
    const State before = at(s, {0, 1});
    learner.observe(before, Action::kLeft, transition(s, before, {0, 0}, -1, false, 0));
    const double bootstrap = profile == Profile::kReference ? 0.0 : -5.0;
    CHECK(learner.q(0, s.grid().index({0, 1}), Action::kLeft) ==
          doctest::Approx(0.99 * (-1 + 0.99 * bootstrap)));
  }
}

TEST_CASE("T4: the reference also bootstraps a capture") {
  const Scenario s = load_scenario("paper-5x5");
  for (Profile profile : {Profile::kReference, Profile::kPaper}) {
    TabularLearner learner(s, tabular_config(profile, s, 1000));
    for (Action a : kActions) learner.q(0, s.grid().index({1, 2}), a) = 20.0;
    const State before = at(s, {0, 2});
    learner.observe(before, Action::kDown, transition(s, before, {1, 2}, -1000, true, 0));
    const double bootstrap = profile == Profile::kReference ? 20.0 : 0.0;
    CHECK(learner.q(0, s.grid().index({0, 2}), Action::kDown) ==
          doctest::Approx(0.99 * (-1000 + 0.99 * bootstrap)));
  }
}

TEST_CASE("a tiny game's learned greedy policy is the optimal route") {
  const Scenario s = casevac::testing::scenario_from(R"({
    "name": "tiny", "size": 3, "start": [0, 0], "exits": [[2, 2]],
    "rewards": [{"cell": [0, 2]}], "adversaries": []})");
  const TabularConfig config = tabular_config(Profile::kReference, s, 300);
  const Exact exact = exact_for(s, config);
  CHECK(exact.optimum == 298.0);  // -1, +200, -1, +100
  TabularLearner learner(s, config);
  Rng adversary(1);
  Rng exploration(2);
  for (int e = 0; e < config.epochs; ++e) {
    play_episode(s, tabular_rules(s, config), learner, adversary, exploration);
  }
  const Grid& g = s.grid();
  CHECK(learner.greedy_action(0, g.index({0, 0})) == Action::kRight);
  CHECK(learner.greedy_action(0, g.index({0, 1})) == Action::kRight);
  CHECK(learner.greedy_action(1, g.index({0, 2})) == Action::kDown);
  CHECK(learner.greedy_action(1, g.index({1, 2})) == Action::kDown);
  const auto assessment =
      assess_greedy_policy(exact.model, exact.optimum, greedy_policy(learner, exact.model));
  REQUIRE(assessment.ok());
  CHECK(assessment->optimal);
  CHECK(assessment->evaluation.expected_return == 298.0);
}

TEST_CASE("the paper profile learns the clockwise 5x5 optimum (fixed seeds)") {
  // Measured over 20 other seeds: 11 of 20 trials learn the optimum 294, 17 of 20 a successful
  // policy; the others get stuck cycling once epsilon is small. Ten fixed seeds must do at least
  // about as well.
  const Scenario s = load_scenario("paper-5x5");
  const TabularConfig config = tabular_config(Profile::kPaper, s, 1000);
  const Exact exact = exact_for(s, config);
  int optimal = 0;
  int successful = 0;
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    int epochs = 0;
    const auto trial = run_tabular_trial(s, config, seed, exact.model, exact.optimum,
                                         [&](const TabularEpisode& e) { CHECK(e.epoch == epochs++); });
    REQUIRE(trial.ok());
    CHECK(epochs == 1000);
    REQUIRE(trial->greedy.has_value());
    if (trial->greedy->optimal) {
      ++optimal;
      CHECK(trial->greedy->evaluation.expected_return == 294.0);
      CHECK(trial->optimal_wins > 0);
    }
    successful += trial->greedy->successful;
  }
  CHECK(optimal >= 4);
  CHECK(successful >= 7);
}

TEST_CASE("trials are reproducible from their seed") {
  const Scenario s = load_scenario("paper-5x5", Movement::kRandom);
  const TabularConfig config = tabular_config(Profile::kReference, s, 200);
  const Exact exact = exact_for(s, config);
  const auto a = run_tabular_trial(s, config, 3, exact.model, exact.optimum);
  const auto b = run_tabular_trial(s, config, 3, exact.model, exact.optimum);
  const auto c = run_tabular_trial(s, config, 4, exact.model, exact.optimum);
  REQUIRE((a.ok() && b.ok() && c.ok()));
  CHECK(a->steps == b->steps);
  CHECK(a->wins == b->wins);
  CHECK(a->steps != c->steps);
}

TEST_CASE("one Q-value away: a hand-built Q table with a single wrong action") {
  const Scenario s = load_scenario("paper-5x5");
  const TabularConfig config = tabular_config(Profile::kReference, s, 1000);
  const Exact exact = exact_for(s, config);
  TabularLearner learner(s, config);
  const Grid& g = s.grid();
  // The optimal route of spec 2.4 (down, down, right, right | right, down, down, right) ...
  const std::pair<Cell, Action> route[] = {
      {{0, 0}, Action::kDown}, {{1, 0}, Action::kDown}, {{2, 0}, Action::kRight},
      {{2, 1}, Action::kRight}};
  const std::pair<Cell, Action> after[] = {
      {{2, 2}, Action::kRight}, {{2, 3}, Action::kDown}, {{3, 3}, Action::kDown},
      {{4, 3}, Action::kRight}};
  for (const auto& [cell, action] : route) learner.q(0, g.index(cell), action) = 1.0;
  for (const auto& [cell, action] : after) learner.q(1, g.index(cell), action) = 1.0;
  auto assess = [&] {
    auto result = assess_greedy_policy(exact.model, exact.optimum, greedy_policy(learner, exact.model));
    REQUIRE(result.ok());
    return *result;
  };
  const GreedyAssessment good = assess();
  CHECK(good.optimal);
  CHECK(good.successful);
  CHECK_FALSE(good.one_away_from_optimal);  // only set for policies without the property
  // ... with one wrong action: at (1, 0) go right instead of down, into a loop along row 1/0.
  learner.q(0, g.index({1, 0}), Action::kRight) = 2.0;
  const GreedyAssessment bad = assess();
  CHECK_FALSE(bad.successful);
  CHECK_FALSE(bad.optimal);
  CHECK(bad.one_away_from_successful);
  CHECK(bad.one_away_from_optimal);
  // Two wrong actions are not one Q-value away from the optimum.
  learner.q(1, g.index({3, 3}), Action::kLeft) = 2.0;
  const GreedyAssessment worse = assess();
  CHECK_FALSE(worse.one_away_from_optimal);
}

TEST_CASE("single award: collecting one 9x9 reward safely") {
  const Scenario s = load_scenario("paper-9x9");
  const TabularConfig config = tabular_config(Profile::kReference, s, 2500);
  const Exact exact = exact_for(s, config);
  TabularLearner learner(s, config);
  const Grid& g = s.grid();
  // Level 0: right along row 0 to (0, 7), then down into the flag (1, 7) at t = 8, while the
  // clockwise adversary goes (2, 6) -> (1, 6) -> (0, 6). Level 1 is left at ties (all zero).
  for (int col = 0; col < 7; ++col) learner.q(0, g.index({0, col}), Action::kRight) = 1.0;
  learner.q(0, g.index({0, 7}), Action::kDown) = 1.0;
  const auto assessment =
      assess_greedy_policy(exact.model, exact.optimum, greedy_policy(learner, exact.model));
  REQUIRE(assessment.ok());
  CHECK(assessment->evaluation.reward_probability == 1.0);
  CHECK(assessment->single_award);
  CHECK_FALSE(assessment->successful);
}
