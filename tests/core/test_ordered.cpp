// The ordered layer of the improved planner (plan/ordered_walks.h) against the exact DP on every
// shipped game where both run, its receding horizon, and a step at the largest sizes.
#include <algorithm>

#include "casevac/game/generate.h"
#include "casevac/game/route.h"
#include "casevac/plan/online.h"
#include "casevac/plan/online_walks.h"
#include "casevac/plan/ordered_walks.h"
#include "planner_games.h"
#include "support.h"

using namespace casevac;

namespace {

// Every shipped scenario the exact layer plans, with each movement its territories allow.
std::vector<Scenario> shipped_games() {
  std::vector<Scenario> games;
  for (const std::string& file : testing::scenario_files()) {
    const Scenario s = testing::scenario_from(testing::read_text(file));
    const OnlineConfig config = improved_online_config(s);
    if (walks::route_states(s, config, initial_state(s)) > kMaxRouteStates) continue;
    games.push_back(s);
    for (Movement m : kMovements) {
      auto moved = with_movement(s, m);
      if (moved.ok() && movement_label(*moved) != movement_label(s)) games.push_back(*moved);
    }
  }
  return games;
}

// The order the ordered layer plans along from `state`: the shortest route's.
std::vector<int> order_from(const Scenario& s, const State& state) {
  std::vector<int> cells;
  for (int r = 0; r < s.reward_count(); ++r) {
    if (!(state.collected & (1u << r))) cells.push_back(s.reward_cell(r));
  }
  const Route route = best_route(s.grid(), state.agent, cells, s.exits());
  std::vector<int> order;
  for (int k : route.order) order.push_back(cells[k]);
  return order;
}

struct Played {
  double mean_return = 0;
  int wins = 0;
  std::vector<std::pair<State, TransitionEstimate>> steps;  // every state planned, and the estimate
};

// `games` games of the improved planner (seeds 1..games), every step's state kept.
Played play(const Scenario& s, const OnlineConfig& config, int games) {
  Played played;
  const auto planned = [&](uint64_t, const State& state, OnlinePlanner& planner) {
    played.steps.emplace_back(state, planner.estimate());
    const Plan plan = planner.plan(state);
    REQUIRE(plan.action.has_value());
    return plan.action;
  };
  for (const State& end : testing::play_planner_games(s, config, games, planned)) {
    played.wins += end.status == Status::kSuccess;
    played.mean_return += end.score / static_cast<double>(games);
  }
  return played;
}

}  // namespace

TEST_CASE("on every shipped game the ordered layer's plan costs no less than the exact DP's") {
  // With the exact layer's slack, the ordered walks are some of the exact DP's (those keeping to
  // one order and off the casualties out of turn): its objective is never lower, and equal
  // wherever the order is the exact plan's.
  int steps = 0;
  int equal = 0;
  for (const Scenario& s : shipped_games()) {
    OnlineConfig config = improved_online_config(s);
    const Played played = play(s, config, s.grid().cell_count() <= 100 ? testing::sized(3, 1) : 1);
    for (const auto& [state, estimate] : played.steps) {
      const OnlineModel exact = build_online_model(s, config, estimate, state);
      const ordered::Problem problem(s, config, estimate, state, order_from(s, state),
                                     config.horizon, config.ordered.states);
      const OnlineModel ordered = ordered::build_model(problem, {});
      REQUIRE(ordered.incumbent_optimal);
      CHECK(ordered.incumbent_objective >= exact.incumbent_objective - 1e-7);
      equal += ordered.incumbent_objective <= exact.incumbent_objective + 1e-7;
      ++steps;
    }
  }
  CHECK(steps > 0);
  CHECK(equal > steps / 2);
  MESSAGE(equal << " of " << steps << " steps planned at the exact optimum");
}

TEST_CASE("on every shipped game the ordered layer wins every game the exact layer wins") {
  for (const Scenario& s : shipped_games()) {
    OnlineConfig config = improved_online_config(s);
    const int games = s.grid().cell_count() <= 100 ? testing::sized(8, 2) : testing::sized(2, 1);
    const Played exact = play(s, config, games);
    config.ordered.ordered_only = true;
    const Played ordered = play(s, config, games);
    MESSAGE(s.name() << " " << movement_label(s) << ": exact " << exact.mean_return << ", ordered "
                     << ordered.mean_return);
    CHECK(ordered.wins >= exact.wins);
    // Against a random patrol the two layers' games part ways after one different decision, so
    // their means compare only over enough games (the sanitizer build plays 2 games, means 470
    // and 474 on paper-9x9 random: within sampling of each other); against deterministic ones,
    // always.
    bool random = false;
    for (int i = 0; i < s.adversary_count(); ++i) {
      random = random || s.patrol(i).movement() == Movement::kRandom;
    }
    if (!random || games >= 8) {
      CHECK(ordered.mean_return >= exact.mean_return - 0.005 * std::abs(exact.mean_return));
    }
  }
}

TEST_CASE(
    "past its state budget the ordered layer plans the first stages, the rest at its length") {
  const Scenario s = testing::load_scenario("evac-20");
  OnlineConfig config = improved_online_config(s);
  config.ordered.ordered_only = true;
  const State start = initial_state(s);
  auto estimate = observe_adversaries(s, config, 1);
  REQUIRE(estimate.ok());
  const std::vector<int> order = order_from(s, start);
  const ordered::Problem whole(s, config, *estimate, start, order, config.ordered.slack,
                               config.ordered.states);
  CHECK(whole.whole());
  CHECK(whole.planned() == 4);
  CHECK(whole.rest_length() == 0);
  const ordered::Problem receding(s, config, *estimate, start, order, config.ordered.slack, 1);
  CHECK_FALSE(receding.whole());
  CHECK(receding.planned() == 1);  // at least one stage, whatever the budget
  CHECK(receding.planned_length() + receding.rest_length() == whole.planned_length());
  CHECK(receding.state_count() < whole.state_count());
  // The receding plan's objective prices the rest at its length without risk: no lower than the
  // whole plan's, which may spend slack on the later stages' risk.
  const OnlineModel model = ordered::build_model(receding, {});
  REQUIRE(model.incumbent_optimal);
  const OnlineModel full = ordered::build_model(whole, {});
  CHECK(model.incumbent_objective <= full.incumbent_objective + 1e-7);
  // Games planned two stages at a time still collect every casualty.
  config.ordered.states = 2 * (receding.state_count() + 1);
  const Played played = play(s, config, 2);
  CHECK(played.wins == 2);
  CHECK(played.mean_return == 858);
}

TEST_CASE("the ordered layer plans a step at the largest sizes within its budget") {
  for (const EvacuationShape shape :
       {EvacuationShape{64, 24, 8}, EvacuationShape{kMaxSize, kMaxRewards, kMaxAdversaries}}) {
    auto text = generate_evacuation(shape, 7);
    REQUIRE(text.ok());
    const Scenario s = testing::scenario_from(*text);
    const OnlineConfig config = improved_online_config(s);
    auto estimate = observe_adversaries(s, config, 1);
    REQUIRE(estimate.ok());
    OnlinePlanner planner(s, config, *estimate);
    const Plan plan = planner.plan(initial_state(s));
    REQUIRE(plan.action.has_value());
    CHECK(plan.stats.status == SolveStatus::kOptimal);
    CHECK((plan.stats.layer == PlanLayer::kOrdered || plan.stats.layer == PlanLayer::kReceding));
    const ordered::Problem problem(s, config, *estimate, initial_state(s),
                                   order_from(s, initial_state(s)), config.ordered.slack,
                                   config.ordered.states);
    CHECK(problem.state_count() <= config.ordered.states);
  }
}
