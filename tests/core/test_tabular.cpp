// Tabular Q-learning: the epsilon schedule of spec 3.3, the reference quirks T2-T4 and T9,
// learning, and the exact scoring of greedy and printed (T7) policies (Tables 1 and 5).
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
  CHECK(reference.bootstrap_row_union);
  CHECK(reference.bootstrap_terminal_steps);
  CHECK_FALSE(reference.step_cap);
  CHECK(tabular_rules(nine, reference).shared_random_coin);
  CHECK_FALSE(paper.bootstrap_with_pre_step_level);
  CHECK_FALSE(paper.bootstrap_over_illegal_actions);
  CHECK_FALSE(paper.bootstrap_row_union);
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
    learner.set_q(at(s, {2, 2}, 0), Action::kRight, 10.0);  // level 0 at the flag
    learner.set_q(at(s, {2, 2}, 1), Action::kRight, 50.0);  // level 1 at the flag
    const State before = at(s, {1, 2});
    learner.observe(before, Action::kDown, transition(s, before, {2, 2}, 200, false, 1));
    const double bootstrap = profile == Profile::kReference ? 10.0 : 50.0;
    CHECK(learner.q(at(s, {1, 2}, 0), Action::kDown) ==
          doctest::Approx(0.99 * (200 + 0.99 * bootstrap)));
  }
}

TEST_CASE("T3: the reference max includes the never-updated illegal actions") {
  const Scenario s = load_scenario("paper-5x5");
  for (Profile profile : {Profile::kReference, Profile::kPaper}) {
    TabularConfig config = tabular_config(profile, s, 1000);
    config.bootstrap_row_union = false;  // T9 contains T3: the switch alone
    TabularLearner learner(s, config);
    learner.set_q(at(s, {0, 0}, 0), Action::kRight, -5.0);  // legal
    learner.set_q(at(s, {0, 0}, 0), Action::kDown, -7.0);   // legal; up and left stay 0
    const State before = at(s, {0, 1});
    learner.observe(before, Action::kLeft, transition(s, before, {0, 0}, -1, false, 0));
    const double bootstrap = profile == Profile::kReference ? 0.0 : -5.0;
    CHECK(learner.q(at(s, {0, 1}, 0), Action::kLeft) ==
          doctest::Approx(0.99 * (-1 + 0.99 * bootstrap)));
  }
}

TEST_CASE("T9: the reference max reads every cell of rows r' and c' of the level") {
  // numpy's Q[L, (r', c')] for the next cell (r', c') = (1, 3): rows 1 and 3 of level 0.
  const Scenario s = load_scenario("paper-5x5");
  auto target_after = [&](TabularConfig config, double row_three_value) {
    TabularLearner learner(s, config);
    learner.set_q(at(s, {1, 3}, 0), Action::kUp, 5.0);                // the next cell itself
    learner.set_q(at(s, {1, 0}, 0), Action::kLeft, 25.0);             // row 1, an illegal action
    learner.set_q(at(s, {3, 4}, 0), Action::kDown, row_three_value);  // row 3 = c'
    learner.set_q(at(s, {2, 3}, 0), Action::kDown, 90.0);  // column 3, not row 3: not read
    learner.set_q(at(s, {1, 3}, 1), Action::kUp, 500.0);   // another level: not read
    const State before = at(s, {0, 3});
    learner.observe(before, Action::kDown, transition(s, before, {1, 3}, -1, false, 0));
    return learner.q(before, Action::kDown) / 0.99 + 1;  // gamma * max
  };
  TabularConfig reference = tabular_config(Profile::kReference, s, 1000);
  CHECK(target_after(reference, 40.0) == doctest::Approx(0.99 * 40.0));
  CHECK(target_after(reference, -3.0) == doctest::Approx(0.99 * 25.0));
  reference.bootstrap_row_union = false;  // the next cell's four actions (T3)
  CHECK(target_after(reference, 40.0) == doctest::Approx(0.99 * 5.0));
}

TEST_CASE("T9: the row maxima follow every update, also the ones that lower a row's max") {
  // Random updates with random targets against the row-union max read straight off the table.
  const Scenario s = load_scenario("paper-9x9");
  const TabularConfig config = tabular_config(Profile::kReference, s, 1000);
  TabularLearner learner(s, config);
  Rng rng(11);
  const int n = s.size();
  auto random_state = [&] {
    const int row = static_cast<int>(rng.uniform_int(n));
    const int col = static_cast<int>(rng.uniform_int(n));
    return at(s, {row, col}, static_cast<uint32_t>(rng.uniform_int(4)));
  };
  for (int i = 0; i < 2000; ++i) {
    const State before = random_state();
    const State next = random_state();
    const Action action = kActions[static_cast<std::size_t>(rng.uniform_int(4))];
    const int reward = static_cast<int>(rng.uniform_int(2001)) - 1000;  // lowers maxima too
    double row_union = -INFINITY;
    for (int line : {next.agent / n, next.agent % n}) {
      for (int col = 0; col < n; ++col) {
        for (Action a : kActions)
          row_union = std::max(row_union, learner.q(at(s, {line, col}, before.collected), a));
      }
    }
    const double old = learner.q(before, action);
    learner.observe(
        before, action,
        transition(s, before, s.grid().cell(next.agent), reward, false, next.collected));
    REQUIRE(learner.q(before, action) == old + 0.99 * (reward + 0.99 * row_union - old));
  }
}

TEST_CASE("T4: the reference also bootstraps a capture") {
  const Scenario s = load_scenario("paper-5x5");
  for (Profile profile : {Profile::kReference, Profile::kPaper}) {
    TabularLearner learner(s, tabular_config(profile, s, 1000));
    for (Action a : kActions) learner.set_q(at(s, {1, 2}, 0), a, 20.0);
    const State before = at(s, {0, 2});
    learner.observe(before, Action::kDown, transition(s, before, {1, 2}, -1000, true, 0));
    const double bootstrap = profile == Profile::kReference ? 20.0 : 0.0;
    CHECK(learner.q(at(s, {0, 2}, 0), Action::kDown) ==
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
  CHECK(learner.greedy_action(at(s, {0, 0}, 0)) == Action::kRight);
  CHECK(learner.greedy_action(at(s, {0, 1}, 0)) == Action::kRight);
  CHECK(learner.greedy_action(at(s, {0, 2}, 1)) == Action::kDown);
  CHECK(learner.greedy_action(at(s, {1, 2}, 1)) == Action::kDown);
  const auto assessment = assess_greedy_policy(exact.model, exact.optimum, learner);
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
    const auto trial = run_tabular_trial(
        s, config, seed, exact.model, exact.optimum,
        [&](const TabularTraining& t) { CHECK(t.last_episode().epoch == epochs++); });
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
  // The optimal route of spec 2.4 (down, down, right, right | right, down, down, right) ...
  const std::pair<Cell, Action> route[] = {{{0, 0}, Action::kDown},
                                           {{1, 0}, Action::kDown},
                                           {{2, 0}, Action::kRight},
                                           {{2, 1}, Action::kRight}};
  const std::pair<Cell, Action> after[] = {{{2, 2}, Action::kRight},
                                           {{2, 3}, Action::kDown},
                                           {{3, 3}, Action::kDown},
                                           {{4, 3}, Action::kRight}};
  for (const auto& [cell, action] : route) learner.set_q(at(s, cell, 0), action, 1.0);
  for (const auto& [cell, action] : after) learner.set_q(at(s, cell, 1), action, 1.0);
  auto assess = [&] {
    auto result = assess_greedy_policy(exact.model, exact.optimum, learner);
    REQUIRE(result.ok());
    REQUIRE(result->table);
    return *result;
  };
  const GreedyAssessment good = assess();
  CHECK(good.optimal);
  CHECK(good.successful);
  CHECK_FALSE(good.table->one_away_from_optimal);  // only set for policies without the property
  CHECK(good.table->printed_successful);           // as printed (T7), the same arrows
  // ... with one wrong action: at (1, 0) go right instead of down, into a loop along row 1/0.
  learner.set_q(at(s, {1, 0}, 0), Action::kRight, 2.0);
  const GreedyAssessment bad = assess();
  CHECK_FALSE(bad.successful);
  CHECK_FALSE(bad.optimal);
  CHECK(bad.table->one_away_from_successful);
  CHECK(bad.table->one_away_from_optimal);
  CHECK_FALSE(bad.table->printed_successful);
  // Two wrong actions are not one Q-value away from the optimum.
  learner.set_q(at(s, {3, 3}, 1), Action::kLeft, 2.0);
  const GreedyAssessment worse = assess();
  CHECK_FALSE(worse.table->one_away_from_optimal);
}

TEST_CASE("single award: collecting one 9x9 reward safely") {
  const Scenario s = load_scenario("paper-9x9");
  const TabularConfig config = tabular_config(Profile::kReference, s, 2500);
  const Exact exact = exact_for(s, config);
  TabularLearner learner(s, config);
  // Level 0: right along row 0 to (0, 7), then down into the flag (1, 7) at t = 8, while the
  // clockwise adversary goes (2, 6) -> (1, 6) -> (0, 6). Level 1 is left at ties (all zero).
  for (int col = 0; col < 7; ++col) learner.set_q(at(s, {0, col}, 0), Action::kRight, 1.0);
  learner.set_q(at(s, {0, 7}, 0), Action::kDown, 1.0);
  const auto assessment = assess_greedy_policy(exact.model, exact.optimum, learner);
  REQUIRE(assessment.ok());
  REQUIRE(assessment->table);
  CHECK(assessment->evaluation.reward_probability == 1.0);
  CHECK(assessment->single_award);
  CHECK_FALSE(assessment->successful);
  // Printed (T7), level 1's ties go up, off the grid at (0, 7): after the reward, so it counts.
  CHECK(assessment->table->printed_single_award);
  CHECK_FALSE(assessment->table->printed_successful);
  // Negative legal values at (0, 3), the never-updated illegal "up" at 0: the greedy route is
  // the same, the printed arrow points off the grid before the reward.
  learner.set_q(at(s, {0, 3}, 0), Action::kRight, -1.0);
  learner.set_q(at(s, {0, 3}, 0), Action::kDown, -2.0);
  learner.set_q(at(s, {0, 3}, 0), Action::kLeft, -2.0);
  const auto negative = assess_greedy_policy(exact.model, exact.optimum, learner);
  REQUIRE((negative.ok() && negative->table));
  CHECK(negative->single_award);
  CHECK_FALSE(negative->table->printed_single_award);
}

TEST_CASE("T9 on a fixed seed: Q inflates, captures do not register, the trial cycles and fails") {
  // Counterclockwise 5x5, seed 2: the row-union max feeds the +200 flag entries back into
  // themselves (Q towards 200 / (1 - gamma) = 20,000), so no level-0 value turns negative however
  // often the UAV is captured; the greedy route loops and the long epochs cycle. The same seed
  // with the next cell's max learns the route as the paper profile does (spec 3.2 step 4).
  const Scenario s = load_scenario("paper-5x5", Movement::kCounterclockwise);
  auto trained = [&](bool row_union) {
    TabularConfig config = tabular_config(Profile::kReference, s, 1000);
    config.bootstrap_row_union = row_union;
    const Exact exact = exact_for(s, config);
    TabularTraining training(s, config, 2);
    while (!training.finished()) training.run_epoch();
    double low = INFINITY;
    double high = -INFINITY;
    for (int cell = 0; cell < s.grid().cell_count(); ++cell) {
      for (Action a : kActions) {
        const double value = training.learner().q(at(s, s.grid().cell(cell), 0), a);
        low = std::min(low, value);
        high = std::max(high, value);
      }
    }
    auto greedy = assess_greedy_policy(exact.model, exact.optimum, training.learner());
    REQUIRE((greedy.ok() && greedy->table));
    return std::tuple{training.trial(), *greedy, low, high};
  };
  const auto [t9, t9_greedy, t9_low, t9_high] = trained(true);
  CHECK(t9_high > 10'000);
  CHECK(t9_low >= 0);
  CHECK(t9.captures > 500);
  CHECK(t9.steps > 100'000);
  CHECK_FALSE(t9_greedy.successful);
  CHECK_FALSE(t9_greedy.table->printed_successful);
  const auto [cell_max, cell_greedy, cell_low, cell_high] = trained(false);
  CHECK(cell_high == doctest::Approx(200.0));
  CHECK(cell_low < -500);
  CHECK(cell_max.steps < 20'000);
  CHECK(cell_max.wins > t9.wins + 100);
  CHECK(cell_greedy.successful);
}

TEST_CASE("improved: the table sees the adversaries, and epsilon falls linearly to 0") {
  const Scenario s = load_scenario("paper-5x5", Movement::kRandom);
  const TabularConfig config = tabular_config(Profile::kImproved, s, 1000);
  CHECK(config.full_game_state);
  CHECK(config.alpha_decay == kImprovedAlphaDecay);  // random adversaries: a decaying rate
  CHECK(tabular_config(Profile::kImproved, load_scenario("paper-5x5", Movement::kClockwise), 1000)
            .alpha_decay == 0.0);  // deterministic ones: the last target wins
  TabularLearner learner(s, config);
  State here = at(s, {1, 1});
  State other = here;
  other.adversaries[0] = static_cast<int16_t>(s.patrol(0).territory().back());
  REQUIRE(other.adversaries[0] != here.adversaries[0]);
  learner.set_q(here, Action::kRight, 5.0);
  CHECK(learner.q(here, Action::kRight) == 5.0);
  CHECK(learner.q(other, Action::kRight) == 0.0);  // another row: the adversary is elsewhere
  const double span = kImprovedEpsilonFraction * 1000;
  CHECK(epsilon_of_episode(s, config, 1) == 1.0);
  CHECK(epsilon_of_episode(s, config, static_cast<int>(span / 2) + 1) == doctest::Approx(0.5));
  CHECK(epsilon_of_episode(s, config, static_cast<int>(span) + 1) == 0.0);
  CHECK(epsilon_of_episode(s, config, 1000) == 0.0);
}

TEST_CASE(
    "improved: a capture is not bootstrapped, a truncated step is, the max is over legal moves") {
  const Scenario s = load_scenario("paper-5x5", Movement::kClockwise);
  TabularLearner learner(s, tabular_config(Profile::kImproved, s, 1000));  // alpha 1
  const State from = at(s, {0, 1});
  const State next = at(s, {0, 0});
  // The next state's legal moves are worth -3 and -2; its illegal "up" stays at 0.
  learner.set_q(next, Action::kRight, -3.0);
  learner.set_q(next, Action::kDown, -2.0);
  learner.observe(from, Action::kLeft, transition(s, from, {0, 0}, -1, false, 0));
  CHECK(learner.q(from, Action::kLeft) == -3.0);  // -1 + max(-3, -2), gamma 1
  learner.observe(from, Action::kLeft, transition(s, from, {0, 0}, -1000, true, 0));
  CHECK(learner.q(from, Action::kLeft) == -1000.0);  // terminal: the reward alone
}

TEST_CASE("improved: a fixed-seed 5x5 random trial reaches the exact optimum within 0.5%") {
  const Scenario s = load_scenario("paper-5x5", Movement::kRandom);
  const TabularConfig config = tabular_config(Profile::kImproved, s, improved_tabular_epochs(s));
  const Exact exact = exact_for(s, config);
  auto trial = run_tabular_trial(s, config, 1, exact.model, exact.optimum);
  REQUIRE(trial.ok());
  const PolicyEvaluation& e = trial->greedy->evaluation;
  CHECK(e.success_probability >= 0.99);
  CHECK(e.expected_return >= exact.optimum - 0.005 * std::abs(exact.optimum));
  CHECK(e.expected_return <= exact.optimum + 1e-9);
  CHECK_FALSE(trial->greedy->table);  // the paper's per-cell criteria do not apply
  // The same budget with the paper's table (flag level, cell) cannot be safe against it.
  const TabularConfig paper = tabular_config(Profile::kPaper, s, improved_tabular_epochs(s));
  const Exact paper_exact = exact_for(s, paper);
  auto blind = run_tabular_trial(s, paper, 1, paper_exact.model, paper_exact.optimum);
  REQUIRE(blind.ok());
  CHECK(blind->greedy->evaluation.success_probability < 0.99);
}
