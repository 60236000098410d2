// The online-optimization planner: estimation (with and without a prior), the risk forecast
// against the game's own adversary model, the MIPs of the three formulations (sizes, pruning that
// keeps the optimum), the DP that certifies GLPK's optimum on every step of 264 games, the
// clockwise games won with 294 / 475, infeasibility near the reference horizon, the improved
// profile's switches and layouts, and a golden hash of the moves played that must be the same
// natively and in WebAssembly.
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>

#include "casevac/plan/online.h"
#include "casevac/plan/online_walks.h"
#include "planner_games.h"
#include "support.h"

using namespace casevac;
using casevac::testing::load_scenario;

namespace {

// The exact distribution of the adversaries after each of `steps` moves, by propagating the
// game's joint model (for_each_adversary_outcome), as expected counts per cell.
std::vector<double> exact_occupancy(const Scenario& s, const AdversaryCells& now, int steps) {
  const int cells = s.grid().cell_count();
  std::vector<double> occupancy(static_cast<std::size_t>(steps) * cells, 0.0);
  std::map<AdversaryCells, double> where{{now, 1.0}};
  const Rules rules = default_rules(s);
  for (int step = 0; step < steps; ++step) {
    std::map<AdversaryCells, double> next;
    for (const auto& entry : where) {  // (clang 14 cannot capture structured bindings)
      const double p = entry.second;
      for_each_adversary_outcome(s, rules, entry.first,
                                 [&](const AdversaryCells& n, double q) { next[n] += p * q; });
    }
    where = std::move(next);
    for (const auto& [cells_then, p] : where) {
      for (int k = 0; k < s.adversary_count(); ++k) {
        occupancy[static_cast<std::size_t>(step) * cells + cells_then[k]] += p;
      }
    }
  }
  return occupancy;
}

// GLPK's solve of the step's model to its end (the planner's node limit off: the tests compare
// whole models, which without the DP's pruning and incumbent need more nodes).
SolveResult solve_to_the_end(const MipModel& model, const OnlineConfig& config) {
  SolveOptions options = config.solve;
  options.node_limit.reset();
  return solve_mip(model, options);
}

SolveResult solve(const Scenario& s, const OnlineConfig& config, const TransitionEstimate& estimate,
                  const State& state) {
  return solve_to_the_end(build_online_model(s, config, estimate, state).mip, config);
}

// States met when the planner plays `moves` steps from the start with seed `seed`.
std::vector<State> states_along_a_game(const Scenario& s, const OnlineConfig& config,
                                       const TransitionEstimate& estimate, int moves,
                                       uint64_t seed) {
  OnlinePlanner planner(s, config, estimate);
  Rng adversary = Rng::stream(seed, "adversary");
  const Rules rules = online_rules(s, config);
  std::vector<State> states{initial_state(s)};
  while (static_cast<int>(states.size()) <= moves && states.back().status == Status::kOngoing) {
    const Plan plan = planner.plan(states.back());
    REQUIRE(plan.action.has_value());
    states.push_back(step(s, rules, states.back(), *plan.action, adversary).next);
  }
  if (states.back().status != Status::kOngoing) states.pop_back();
  return states;
}

uint64_t mix(uint64_t hash, uint64_t value) {
  for (int i = 0; i < 8; ++i) {
    hash ^= (value >> (8 * i)) & 0xff;
    hash *= 0x100000001b3ULL;
  }
  return hash;
}

}  // namespace

TEST_CASE("the risk forecast from the true matrices is the game's exact adversary distribution") {
  for (const Scenario& s :
       {load_scenario("paper-9x9", Movement::kRandom),
        load_scenario("paper-9x9", Movement::kCounterclockwise), load_scenario("ace")}) {
    CAPTURE(s.name());
    AdversaryCells now = initial_state(s).adversaries;
    now[0] = static_cast<int16_t>(s.patrol(0).territory()[3]);  // not the start cell
    const int steps = 7;
    const std::vector<double> forecast = forecast_risk(s, exact_estimate(s), now, steps);
    const std::vector<double> exact = exact_occupancy(s, now, steps);
    REQUIRE(forecast.size() == exact.size());
    for (std::size_t k = 0; k < exact.size(); ++k)
      CHECK(forecast[k] == doctest::Approx(exact[k]).epsilon(1e-12));
  }
}

TEST_CASE("exact matrices come from the game's adversary moves; propagation gives matrix rows") {
  const Scenario s = load_scenario("paper-5x5", Movement::kClockwise);
  const Patrol& patrol = s.patrol(0);
  const TransitionMatrix cw = exact_transitions(patrol);
  for (int cell : patrol.territory()) {
    CHECK(cw.at(patrol.position(cell), patrol.position(patrol.clockwise_next(cell))) == 1.0);
  }
  // After 8 clockwise moves the adversary is back where it started.
  const std::vector<double> where = propagate(cw, patrol.position(patrol.start()), 8);
  CHECK(where[7 * 8 + patrol.position(patrol.start())] == 1.0);
  const Scenario r = load_scenario("paper-5x5", Movement::kRandom);
  const TransitionMatrix random = exact_transitions(r.patrol(0));
  for (int from = 0; from < 8; ++from) {
    double sum = 0;
    for (int to = 0; to < 8; ++to) sum += random.at(from, to);
    CHECK(sum == 1.0);
  }
}

TEST_CASE("estimation counts k observed moves, rows normalised, unseen rows left at zero") {
  const Scenario cw = load_scenario("paper-5x5", Movement::kClockwise);
  auto full = estimate_transitions(cw, 8, ObservedAdversaries::kFirstForAll, 7);
  REQUIRE(full.ok());
  CHECK(full->matrix(cw, 0).weights == exact_transitions(cw.patrol(0)).weights);  // one lap: exact
  auto half = estimate_transitions(cw, 4, ObservedAdversaries::kFirstForAll, 7);
  REQUIRE(half.ok());
  int zero_rows = 0;
  const TransitionMatrix m = half->matrix(cw, 0);
  for (int from = 0; from < 8; ++from) {
    double sum = 0;
    for (int to = 0; to < 8; ++to) sum += m.at(from, to);
    CHECK((sum == 0.0 || sum == doctest::Approx(1.0)));
    zero_rows += sum == 0.0;
  }
  CHECK(zero_rows == 4);

  const Scenario random = load_scenario("paper-5x5", Movement::kRandom);
  auto a = estimate_transitions(random, 75, ObservedAdversaries::kFirstForAll, 11);
  auto b = estimate_transitions(random, 75, ObservedAdversaries::kFirstForAll, 11);
  auto c = estimate_transitions(random, 75, ObservedAdversaries::kFirstForAll, 12);
  REQUIRE((a.ok() && b.ok() && c.ok()));
  double total = 0;
  for (double w : a->counts[0].weights) total += w;
  CHECK(total == 75.0);
  CHECK(a->counts[0].weights == b->counts[0].weights);
  CHECK(a->counts[0].weights != c->counts[0].weights);
}

TEST_CASE("9x9: adversary 0's estimate is carried to adversary 1 by the offset of their starts") {
  const Scenario s = load_scenario("paper-9x9", Movement::kRandom);
  auto shared = estimate_transitions(s, 25, ObservedAdversaries::kFirstForAll, 3);
  REQUIRE(shared.ok());
  const int offset = s.patrol(1).start() - s.patrol(0).start();  // same shape, same offset
  for (int a : s.patrol(0).territory()) {
    for (int b : s.patrol(0).territory()) {
      CHECK(
          shared->counts[0].at(s.patrol(0).position(a), s.patrol(0).position(b)) ==
          shared->counts[1].at(s.patrol(1).position(a + offset), s.patrol(1).position(b + offset)));
    }
  }
  auto each = estimate_transitions(s, 25, ObservedAdversaries::kEach, 3);
  REQUIRE(each.ok());
  CHECK(each->counts[0].weights == shared->counts[0].weights);  // adversary 0 drew first
  CHECK(each->counts[1].weights != shared->counts[1].weights);

  const Scenario odd = casevac::testing::scenario_from(R"({
    "name": "odd", "size": 6, "start": [0, 0], "exits": [[5, 5]], "rewards": [],
    "adversaries": [
      {"start": [1, 1], "territory": {"ring": {"center": [2, 2]}}, "movement": "random"},
      {"start": [4, 4], "territory": {"cells": [[4, 4], [4, 5]]}, "movement": "random"}]})");
  auto refused = estimate_transitions(odd, 8, ObservedAdversaries::kFirstForAll, 1);
  REQUIRE_FALSE(refused.ok());
  CHECK(refused.error().message.find("not a translate") != std::string::npos);
  CHECK(estimate_transitions(odd, 8, ObservedAdversaries::kEach, 1).ok());
}

TEST_CASE("a Laplace prior: one pseudo-count on every move a territory allows") {
  const Scenario s = load_scenario("ace");  // a band two cells wide: 2 to 4 moves per cell
  auto none = estimate_transitions(s, 0, ObservedAdversaries::kEach, 3, 1.0);
  REQUIRE(none.ok());
  const TransitionMatrix uniform = none->matrix(s, 0);
  const Patrol& patrol = s.patrol(0);
  for (int cell : patrol.territory()) {  // nothing seen: uniform over the cell's moves
    const std::span<const int> next = patrol.neighbours(cell);
    for (int to : next) {
      CHECK(uniform.at(patrol.position(cell), patrol.position(to)) ==
            doctest::Approx(1.0 / static_cast<double>(next.size())));
    }
  }
  CHECK(none->observed_moves(s, 0) == 0);
  auto seen = estimate_transitions(s, 40, ObservedAdversaries::kEach, 3, 1.0);
  auto raw = estimate_transitions(s, 40, ObservedAdversaries::kEach, 3, 0.0);
  REQUIRE((seen.ok() && raw.ok()));
  CHECK(seen->observed_moves(s, 0) == 40);
  CHECK(raw->observed_moves(s, 0) == 40);
  const int from = patrol.position(patrol.start());
  double row = 0;  // the start's row: (count + 1) / (seen + moves)
  for (int to = 0; to < raw->counts[0].size; ++to) row += raw->counts[0].at(from, to);
  const int moves = static_cast<int>(patrol.neighbours(patrol.start()).size());
  for (int to : patrol.neighbours(patrol.start())) {
    const int p = patrol.position(to);
    CHECK(seen->matrix(s, 0).at(from, p) ==
          doctest::Approx((raw->counts[0].at(from, p) + 1) / (row + moves)));
  }
  CHECK_FALSE(estimate_transitions(s, 4, ObservedAdversaries::kEach, 3, -1.0).ok());
}

TEST_CASE(
    "weighing the movements: Bayes' rule over clockwise, counterclockwise, uniform, counted") {
  const Scenario cw = load_scenario("paper-5x5", Movement::kClockwise);
  auto seen = estimate_transitions(cw, 8, ObservedAdversaries::kEach, 7, 1.0, true);
  REQUIRE(seen.ok());
  REQUIRE(seen->beliefs.size() == 1);
  // Eight clockwise moves, one per cell: 1 : 0 : 2^-8 : 2^-8 (Laplace's first move in a row is
  // 1/2).
  const double random = 1.0 / 256 / (1 + 2.0 / 256);
  CHECK(seen->beliefs[0][0] == doctest::Approx(1 - 2 * random));
  CHECK(seen->beliefs[0][1] == 0.0);
  CHECK(seen->beliefs[0][2] == doctest::Approx(random));
  CHECK(seen->beliefs[0][3] == doctest::Approx(random));
  // The forecast keeps the patrol on its clockwise cell; Laplace's counts alone spread it.
  const State start = initial_state(cw);
  const int next = cw.patrol(0).clockwise_next(start.adversaries[0]);
  const RiskForecast weighed(cw, *seen, start.adversaries, 3);
  CHECK(weighed.at(next, 1) == doctest::Approx(1 - random / 2 - random / 3));
  auto counted = estimate_transitions(cw, 8, ObservedAdversaries::kEach, 7, 1.0, false);
  REQUIRE(counted.ok());
  CHECK(counted->beliefs.empty());
  CHECK(RiskForecast(cw, *counted, start.adversaries, 3).at(next, 1) == doctest::Approx(2.0 / 3));
  // A random patrol: one move against each direction rules both out; the uniform choice then
  // explains the moves better than the counts.
  const Scenario rnd = load_scenario("paper-9x9", Movement::kRandom);
  auto mixed = estimate_transitions(rnd, 25, ObservedAdversaries::kEach, 7, 1.0, true);
  REQUIRE(mixed.ok());
  for (const Beliefs& b : mixed->beliefs) {
    CHECK(b[0] == 0.0);
    CHECK(b[1] == 0.0);
    CHECK(b[2] > b[3]);
    CHECK(b[2] + b[3] == doctest::Approx(1.0));
  }
  // A territory that is no loop: uniform and counted only, from even odds.
  const Scenario ace = load_scenario("ace");
  auto band = estimate_transitions(ace, 0, ObservedAdversaries::kEach, 7, 1.0, true);
  REQUIRE(band.ok());
  CHECK(band->beliefs[0] == Beliefs{0.0, 0.0, 0.5, 0.5});
  const TransitionMatrix m = band->matrix(ace, 0);  // both predict uniformly before any move
  CHECK(m.weights ==
        hypothesis_matrix(ace.patrol(0), band->counts[0], Hypothesis::kUniform).weights);
  CHECK(online_config(Profile::kImproved, ace).weigh_movements);
  CHECK_FALSE(online_config(Profile::kPaper, ace).weigh_movements);
  CHECK_FALSE(online_config(Profile::kReference, ace).weigh_movements);
}

TEST_CASE("the improved planner takes the shortest route past deterministic patrols: 294 and 475") {
  for (Movement m : {Movement::kClockwise, Movement::kCounterclockwise}) {
    for (const char* name : {"paper-5x5", "paper-9x9"}) {
      const Scenario s = load_scenario(name, m);
      for (uint64_t seed = 1; seed <= 3; ++seed) {
        auto game = run_online_replication(s, improved_online_config(s), std::nullopt, seed);
        REQUIRE(game.ok());
        CHECK(game->total_reward == (s.size() == 5 ? 294 : 475));
      }
    }
  }
}

TEST_CASE("profiles: the reference horizon is n^2 (91 for 9x9 random), the paper's is relative") {
  CHECK(reference_online_config(load_scenario("paper-5x5", Movement::kRandom)).horizon == 25);
  CHECK(reference_online_config(load_scenario("paper-9x9", Movement::kClockwise)).horizon == 81);
  const OnlineConfig ref = reference_online_config(load_scenario("paper-9x9", Movement::kRandom));
  CHECK(ref.horizon == 91);
  CHECK(ref.phi == 100000);
  CHECK(ref.planning_reward == 100);
  CHECK(ref.formulation == OnlineFormulation::kLegByLeg);
  CHECK(ref.observed == ObservedAdversaries::kFirstForAll);
  CHECK_FALSE(ref.refresh_estimate);
  CHECK(ref.early_exit == EarlyExit::kEndAsSuccess);
  const OnlineConfig paper = online_config(Profile::kPaper, load_scenario("paper-9x9"));
  CHECK(paper.formulation == OnlineFormulation::kWholeRoute);
  CHECK(paper.horizon_rule == HorizonRule::kRelative);
  CHECK_FALSE(paper.planning_reward.has_value());
  CHECK(paper.refresh_estimate);
  CHECK(check_online_config(paper).ok());
  OnlineConfig bad = ref;
  bad.phi = -1;
  CHECK(check_online_config(bad).error().message.find("online.phi") == 0);
  bad = ref;
  bad.observations = -2;
  CHECK(check_online_config(bad).error().message.find("online.observations") == 0);
  bad = ref;
  bad.prior = -0.5;
  CHECK(check_online_config(bad).error().message.find("online.prior") == 0);
}

TEST_CASE("the improved profile, switch by switch") {
  const Scenario s = load_scenario("paper-9x9", Movement::kRandom);
  const OnlineConfig improved = online_config(Profile::kImproved, s);
  CHECK(improved.formulation == OnlineFormulation::kExpectedReturn);  // whole route, every reward
  CHECK(improved.phi == 999.0);  // step - capture: the objective is the expected return
  CHECK_FALSE(improved.planning_reward.has_value());
  CHECK(improved.horizon_rule == HorizonRule::kRelative);
  CHECK(improved.horizon == 18);
  CHECK(improved.observed == ObservedAdversaries::kEach);
  CHECK(improved.prior == 1.0);
  CHECK(improved.refresh_estimate);
  CHECK(improved.early_exit == EarlyExit::kContinue);
  CHECK(improved.step_cap == 324);
  CHECK(improved.risk_steps == 2);           // the forecast of the next two steps in full
  CHECK(improved.later_risk_weight == 0.1);  // later ones at a tenth
  CHECK_FALSE(reference_online_config(s).risk_steps.has_value());
  OnlineConfig bad = improved;
  bad.risk_steps = 0;
  CHECK(check_online_config(bad).error().message.find("online.risk_steps") == 0);
  bad = improved;
  bad.later_risk_weight = 1.5;
  CHECK(check_online_config(bad).error().message.find("online.later_risk_weight") == 0);
  bad = improved;
  bad.search.first = 0;
  CHECK(check_online_config(bad).error().message.find("online.search") == 0);
  bad = improved;
  bad.search.second = -1;
  CHECK(check_online_config(bad).error().message.find("online.search") == 0);
  bad.search.second = 0;  // no second search
  CHECK(check_online_config(bad).ok());
  CHECK(check_online_config(improved).ok());
  CHECK(check_online_scenario(s, improved).ok());
  CHECK(paper_online_config(s).prior == 0.0);  // 5.2: no smoothing in the other profiles
  CHECK(reference_online_config(s).prior == 0.0);
  // A capture that pays no less than a step: meetings are free for the plan (phi 0), not an
  // invalid phi that nobody gave.
  ScenarioSpec lenient = s.spec();
  lenient.scheme.capture = 0;
  const Scenario free = make_scenario(lenient).value();
  CHECK(improved_online_config(free).phi == 0.0);
  CHECK(check_online_config(improved_online_config(free)).ok());
}

TEST_CASE("risk_steps: the risk term counts the next steps in full, later ones weighted") {
  const Scenario s = load_scenario("paper-9x9", Movement::kRandom);
  OnlineConfig config = improved_online_config(s);
  auto estimate = observe_adversaries(s, config, 4);
  REQUIRE(estimate.ok());
  const State start = initial_state(s);
  const double step_cost = -static_cast<double>(s.scheme().step);
  for (int steps : {1, 2}) {
    config.risk_steps = steps;
    config.later_risk_weight = 0.0;
    const walks::Problem near(s, config, *estimate, start);
    config.later_risk_weight = 0.25;
    const walks::Problem weighted(s, config, *estimate, start);
    config.risk_steps.reset();
    const walks::Problem every(s, config, *estimate, start);
    int risky_near = 0;
    int risky_far = 0;
    for (int t = start.t + 1; t <= near.end(); ++t) {
      for (int cell = 0; cell < s.grid().cell_count(); ++cell) {
        if (t - start.t <= steps) {
          CHECK(near.cost(cell, t) == every.cost(cell, t));
          risky_near += near.cost(cell, t) != step_cost;
        } else {
          CHECK(near.cost(cell, t) == step_cost);
          CHECK(weighted.cost(cell, t) - step_cost ==
                doctest::Approx(0.25 * (every.cost(cell, t) - step_cost)));
          risky_far += every.cost(cell, t) != step_cost;
        }
      }
    }
    CHECK(risky_near > 0);  // the adversaries' next cells
    CHECK(risky_far > 0);   // what the full forecast would have counted
  }
}

TEST_CASE("a step the node limit stops is reported as such, with GLPK's incumbent as its plan") {
  const Scenario s = load_scenario("paper-9x9", Movement::kRandom);
  OnlineConfig config = reference_online_config(s);
  config.horizon = 18;  // short enough for quick unpruned solves, long enough to branch
  config.observations = 50;
  auto estimate = observe_adversaries(s, config, 5);
  REQUIRE(estimate.ok());
  const std::vector<State> states = states_along_a_game(s, config, *estimate, 12, 9);
  config.prune = false;  // no DP incumbent: GLPK branches on the whole model
  int capped = 0;
  for (const State& state : states) {
    if (state.t < 6) continue;  // the unpruned models of the first steps take seconds
    CAPTURE(state.t);
    const SolveResult full = solve(s, config, *estimate, state);
    REQUIRE(full.status == SolveStatus::kOptimal);
    OnlineConfig limited = config;
    limited.solve.node_limit = 1;
    OnlinePlanner planner(s, limited, *estimate);
    const Plan plan = planner.plan(state);
    if (full.nodes <= 1) {
      CHECK(plan.stats.status == SolveStatus::kOptimal);
      continue;
    }
    CHECK(plan.stats.status == SolveStatus::kNodeLimit);
    CHECK(plan.stats.nodes > 1);
    if (plan.action) {
      CHECK(plan.stats.objective >= full.objective - 1e-9 * std::abs(full.objective));
    } else {
      CHECK(plan.message == "the node limit stopped the solver before it found a plan");
    }
    if (++capped == 2) break;  // the larger models take seconds more
  }
  CHECK(capped == 2);
}

namespace {

// The simple-walk searches' test bed: paper-9x9 random, reference, k = 25, the states of a game
// (seed 5) whose DP's own walk is not a plan. Calls `check(state, problem, dp)` on each until it
// returns false; returns how many it checked.
struct SearchBed {
  Scenario s = load_scenario("paper-9x9", Movement::kRandom);
  OnlineConfig config = [this] {
    OnlineConfig c = reference_online_config(s);
    c.observations = 25;
    return c;
  }();
  TransitionEstimate estimate = [this] {
    auto observed = observe_adversaries(s, config, 5);
    REQUIRE(observed.ok());
    return *observed;
  }();

  template <class Check>
  int for_each_searched_step(Check&& check) const {
    int searched = 0;
    for (const State& state : states_along_a_game(s, config, estimate, 20, 5)) {
      const walks::Problem problem(s, config, estimate, state);
      const walks::Dp dp(problem);
      if (dp.walk_is_plan() || dp.bound() == kInfinity) continue;  // nothing to search
      CAPTURE(state.t);
      ++searched;
      if (!check(state, problem, dp)) break;
    }
    return searched;
  }
};

// A plan of the simple-walk formulations: from the agent to a destination, no cell twice.
void check_simple_walk(const walks::Problem& problem, const State& state, const walks::Walk& walk) {
  const std::vector<int>& cells = walk.cells;
  CHECK(cells.front() == state.agent);
  CHECK(problem.is_destination(cells.back()));
  CHECK(std::set<int>(cells.begin(), cells.end()).size() == cells.size());
}

}  // namespace

TEST_CASE("out of budget before any walk, the search still returns a simple walk, unproven") {
  const SearchBed bed;
  const int searched = bed.for_each_searched_step([](const State& state,
                                                     const walks::Problem& problem,
                                                     const walks::Dp& dp) {
    const walks::SimpleWalkSearch full = walks::best_simple_walk(dp, kSearchBudget);
    REQUIRE(full.exhaustive);
    REQUIRE(full.walk.has_value());
    CHECK_FALSE(full.fallback);
    // One extension: the rounds stop at once, and the fallback pass finds a walk on its own.
    const walks::SimpleWalkSearch capped = walks::best_simple_walk(dp, 1);
    CHECK_FALSE(capped.exhaustive);
    CHECK(capped.nodes <= 1 + walks::kFallbackBudget + 2);  // each stop counts the one past it
    REQUIRE(capped.walk.has_value());
    CHECK(capped.fallback);
    check_simple_walk(problem, state, *capped.walk);
    CHECK(capped.walk->objective >= full.walk->objective - 1e-9 * std::abs(full.walk->objective));
    return true;
  });
  CHECK(searched > 0);
}

TEST_CASE(
    "visit penalties keep the DP's bound below every simple walk; a second search keeps or beats "
    "its walk") {
  const SearchBed bed;
  const int searched = bed.for_each_searched_step(
      [&bed](const State& state, const walks::Problem& problem, const walks::Dp& dp) {
        const walks::SimpleWalkSearch full = walks::best_simple_walk(dp, kSearchBudget);
        REQUIRE(full.exhaustive);
        const double optimum = full.walk->objective;
        const double tolerance = 1e-9 * std::abs(optimum);
        walks::Problem penalized = problem;
        const int cells = bed.s.grid().cell_count();
        std::vector<double> penalties(cells);
        for (int i = 0; i < cells; ++i) penalties[i] = 20.0 * ((i * 37) % 11);
        penalized.set_visit_penalties(penalties);
        const walks::Dp penalized_dp(penalized);
        CHECK(penalized_dp.bound() <= optimum + tolerance);
        const walks::SimpleWalkSearch capped = walks::best_simple_walk(dp, 1);  // the fallback walk
        REQUIRE(capped.walk.has_value());
        for (const walks::Dp* under : {&dp, &penalized_dp}) {
          const walks::SimpleWalkSearch again =
              walks::better_simple_walk(*under, 20'000, *capped.walk);
          REQUIRE(again.walk.has_value());
          check_simple_walk(problem, state, *again.walk);
          CHECK(again.walk->objective <= capped.walk->objective);
          CHECK(again.walk->objective >= optimum - tolerance);
          if (again.exhaustive)
            CHECK(again.walk->objective == doctest::Approx(optimum).epsilon(1e-9));
        }
        // A known walk that meets the lower bound given ends the search at once.
        const walks::SimpleWalkSearch known =
            walks::better_simple_walk(dp, 20'000, *full.walk, optimum);
        CHECK(known.exhaustive);
        CHECK(known.nodes == 0);
        return true;
      });
  CHECK(searched > 0);
}

TEST_CASE(
    "steps the first search leaves unproven are proven under the LP's penalties; GLPK agrees") {
  const SearchBed bed;
  OnlineConfig starved = bed.config;
  starved.search.first = 1;  // the first search proves nothing: every step goes to the second
  starved.search.second = 20'000;
  int proven = 0;
  int checked = 0;
  const int searched = bed.for_each_searched_step(
      [&](const State& state, const walks::Problem& /*problem*/, const walks::Dp& dp) {
        const double optimum = walks::best_simple_walk(dp, kSearchBudget).walk->objective;
        const OnlineModel model = build_online_model(bed.s, starved, bed.estimate, state);
        REQUIRE_FALSE(model.incumbent.empty());
        CHECK(model.relaxation_bound <= optimum + 1e-7 * std::abs(optimum));
        CHECK(model.incumbent_objective >= optimum - 1e-9 * std::abs(optimum));
        if (model.incumbent_optimal) {
          CHECK(model.incumbent_objective == doctest::Approx(optimum).epsilon(1e-9));
          ++proven;
        }
        const SolveResult solved = solve_mip(model.mip, {}, model.incumbent);
        REQUIRE(solved.status == SolveStatus::kOptimal);
        CHECK(solved.objective == doctest::Approx(optimum).epsilon(1e-9));
        return ++checked < 3;  // each LP takes a while on the models a fallback walk prunes
      });
  CHECK(searched == 3);
  CHECK(proven > 0);
}

TEST_CASE("the improved profile plays any layout; the reference's shared estimate refuses some") {
  const Scenario odd = casevac::testing::scenario_from(R"({
    "name": "odd", "size": 6, "start": [0, 0], "exits": [[5, 5]], "rewards": [{"cell": [2, 2]}],
    "adversaries": [
      {"start": [1, 1], "territory": {"ring": {"center": [2, 2]}}, "movement": "random"},
      {"start": [4, 4], "territory": {"cells": [[4, 4], [4, 5], [3, 5]]}, "movement": "random"}]})");
  auto refused = run_online_replication(odd, reference_online_config(odd), std::nullopt, 1);
  REQUIRE_FALSE(refused.ok());
  CHECK(refused.error().message.find("--profile improved") != std::string::npos);
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    auto game = run_online_replication(odd, improved_online_config(odd), std::nullopt, seed);
    REQUIRE(game.ok());
    CHECK(game->outcome == Ending::kSuccess);
    CHECK(game->final_state.collected == odd.all_rewards());
  }
  // Too many (time, cell, rewards) states for the exact layer: the ordered layer plans it.
  std::string rewards;
  for (int c = 0; c < 16; ++c) {
    rewards += std::string(c ? ", " : "") + "{\"cell\": [10, " + std::to_string(c + 5) + "]}";
  }
  const Scenario crowded = casevac::testing::scenario_from(
      R"({"name": "crowded", "size": 32, "start": [0, 0], "exits": [[31, 31]], "rewards": [)" +
      rewards + R"(], "adversaries": []})");
  CHECK(check_online_scenario(crowded, improved_online_config(crowded)).ok());
  auto game = run_online_replication(crowded, improved_online_config(crowded), std::nullopt, 1);
  REQUIRE(game.ok());
  CHECK(game->outcome == Ending::kSuccess);
  CHECK(game->solves.front().layer == PlanLayer::kOrdered);
  CHECK(game->total_reward == 16 * 200 + 100 - (shortest_route(crowded).length - 17));
}

TEST_CASE("unpruned reference models have the sizes of spec 5.4 at t0 = 0") {
  struct Case {
    const char* name;
    Movement movement;
    int columns;
  };
  for (const Case& c : {Case{"paper-5x5", Movement::kClockwise, 2000 + 650},
                        Case{"paper-9x9", Movement::kClockwise, 23328 + 6642},
                        Case{"paper-9x9", Movement::kRandom, 26208 + 7452}}) {
    const Scenario s = load_scenario(c.name, c.movement);
    OnlineConfig config = reference_online_config(s);
    config.prune = false;
    const OnlineModel model = build_online_model(s, config, exact_estimate(s), initial_state(s));
    CHECK(model.mip.column_count() == c.columns);
    config.prune = true;
    const OnlineModel pruned = build_online_model(s, config, exact_estimate(s), initial_state(s));
    CHECK(pruned.mip.column_count() < model.mip.column_count() / 4);
  }
}

namespace {

// Whether 5.4's unconstrained arcs (out of the current cell after t0) could carry a "teleport"
// through an uncollected reward other than the destination that pays in the horizon's last
// steps (online_model.cpp): only within a few cells of such a reward when T is short.
bool teleport_may_pay(const Scenario& s, const OnlineConfig& config, const State& state) {
  if (config.formulation != OnlineFormulation::kLegByLeg) return false;
  int first = -1;
  for (int r = 0; r < s.reward_count(); ++r) {
    if (state.collected & (1u << r)) continue;
    if (first < 0) {
      first = r;
    } else if (s.grid().distance(state.agent, s.reward_cell(r)) < 6) {
      return true;
    }
  }
  return false;
}

}  // namespace

TEST_CASE("pruning (reachability and the DP's bound) keeps the optimum") {
  struct Case {
    const char* name;
    Movement movement;
    Profile profile;
    int horizon;  // a shorter T keeps the unpruned 9x9 solves quick (from t = 6 on)
    int observations;
    int first_t;
  };
  int compared = 0;
  for (const Case& c : {Case{"paper-5x5", Movement::kClockwise, Profile::kReference, 25, 8, 0},
                        Case{"paper-5x5", Movement::kRandom, Profile::kReference, 25, 25, 0},
                        Case{"paper-5x5", Movement::kClockwise, Profile::kPaper, 10, 8, 0},
                        Case{"paper-5x5", Movement::kRandom, Profile::kPaper, 6, 25, 0},
                        Case{"paper-9x9", Movement::kRandom, Profile::kReference, 24, 50, 6},
                        Case{"paper-9x9", Movement::kClockwise, Profile::kPaper, 2, 8, 9},
                        Case{"paper-5x5", Movement::kRandom, Profile::kImproved, 4, 10, 0},
                        Case{"paper-9x9", Movement::kRandom, Profile::kImproved, 1, 25, 0}}) {
    const Scenario s = load_scenario(c.name, c.movement);
    OnlineConfig config = online_config(c.profile, s);
    config.horizon = c.horizon;
    config.observations = c.observations;
    auto estimate = observe_adversaries(s, config, 5);
    REQUIRE(estimate.ok());
    for (const State& state : states_along_a_game(s, config, *estimate, 12, 9)) {
      if (state.t % 4 != 0 || state.t < c.first_t || teleport_may_pay(s, config, state)) continue;
      CAPTURE(std::string(c.name));
      CAPTURE(profile_name(c.profile));
      CAPTURE(state.t);
      OnlineConfig unpruned = config;
      unpruned.prune = false;
      OnlineConfig unbounded = config;
      unbounded.prune_by_bound = false;
      const SolveResult all = solve(s, unpruned, *estimate, state);
      const SolveResult reachable = solve(s, unbounded, *estimate, state);
      OnlinePlanner planner(s, config, *estimate);
      const Plan plan = planner.plan(state);
      REQUIRE(all.status == SolveStatus::kOptimal);
      REQUIRE(reachable.status == SolveStatus::kOptimal);
      REQUIRE(plan.stats.status == SolveStatus::kOptimal);
      CHECK(reachable.objective == doctest::Approx(all.objective).epsilon(1e-9));
      CHECK(plan.stats.objective == doctest::Approx(all.objective).epsilon(1e-9));
      const OnlineModel model = build_online_model(s, unbounded, *estimate, state);
      CHECK(model.relaxation_bound <= all.objective + 1e-6);
      ++compared;
    }
  }
  CHECK(compared >= 10);
}

namespace {

struct Tally {
  int games = 0;
  int steps = 0;
  int infeasible = 0;
};

// Plays `games` games with the planner. At every step GLPK also solves the model pruned by
// reachability only, without the DP's bound or plan, and its optimum must be the DP's (the same
// objective, or both find no plan); the planner's own solve, seeded with the DP's plan, agrees.
void certify(const Scenario& s, const OnlineConfig& config, int games, Tally& tally) {
  OnlineConfig unbounded = config;
  unbounded.prune_by_bound = false;
  const auto certified = [&](uint64_t seed, const State& state,
                             OnlinePlanner& planner) -> std::optional<Action> {
    CAPTURE(seed);
    CAPTURE(state.t);
    const OnlineModel model = build_online_model(s, unbounded, planner.estimate(), state);
    REQUIRE(model.incumbent_optimal == !model.incumbent.empty());  // the DP decided
    const SolveResult glpk = solve_to_the_end(model.mip, config);
    const Plan plan = planner.plan(state);
    ++tally.steps;
    if (model.incumbent.empty()) {
      CHECK(glpk.status == SolveStatus::kInfeasible);
      CHECK(plan.stats.status == SolveStatus::kInfeasible);
      ++tally.infeasible;
      return std::nullopt;
    }
    REQUIRE(glpk.status == SolveStatus::kOptimal);
    CHECK(glpk.objective == doctest::Approx(model.incumbent_objective).epsilon(1e-9));
    CHECK(plan.stats.objective == doctest::Approx(glpk.objective).epsilon(1e-9));
    CHECK(plan.stats.dp_optimal);
    REQUIRE(plan.action.has_value());
    return plan.action;
  };
  tally.games += static_cast<int>(testing::play_planner_games(s, config, games, certified).size());
}

}  // namespace

TEST_CASE("the DP certifies GLPK: the same optimum on every step of 264 games") {
  // Small budgets keep GLPK's unbounded models small: short horizons (the improved and paper
  // profiles' slack beyond the shortest route; the reference's T on 9x9). The sanitizer build
  // plays a quarter of each case's games (66 in all).
  struct Case {
    const char* name;
    Movement movement;
    Profile profile;
    int observations;
    int horizon;
    int games;
  };
  Tally tally;
  for (const Case& c : {Case{"paper-5x5", Movement::kRandom, Profile::kImproved, 10, 2, 100},
                        Case{"paper-5x5", Movement::kClockwise, Profile::kImproved, 8, 2, 20},
                        Case{"paper-9x9", Movement::kRandom, Profile::kImproved, 25, 2, 20},
                        Case{"ace", Movement::kRandom, Profile::kImproved, 25, 2, 20},
                        Case{"paper-5x5", Movement::kRandom, Profile::kReference, 25, 12, 60},
                        Case{"paper-9x9", Movement::kRandom, Profile::kReference, 50, 29, 4},
                        Case{"paper-5x5", Movement::kRandom, Profile::kPaper, 10, 2, 40}}) {
    CAPTURE(c.name);
    CAPTURE(profile_name(c.profile));
    const Scenario s = load_scenario(c.name, c.movement);
    OnlineConfig config = online_config(c.profile, s);
    config.observations = c.observations;
    config.horizon = c.horizon;
    certify(s, config, casevac::testing::sized(c.games, c.games / 4), tally);
  }
  CHECK(tally.games == casevac::testing::sized(264, 66));
  CHECK(tally.steps > casevac::testing::sized(2500, 500));
  MESSAGE("certified " << tally.steps << " steps, " << tally.infeasible << " without a plan");
}

TEST_CASE("5.4's free arcs out of the current cell: a teleport through the other reward") {
  // With a short T, the unpruned model starts a second walk from the current cell late in the
  // horizon (arcs leaving cur after t0 need no presence) to collect the bottom-left reward's
  // planning reward; the agent never makes that walk. The pruned model leaves those arcs out:
  // its optimum is higher by exactly that walk's cost, and the first move is the same.
  const Scenario s = load_scenario("paper-9x9", Movement::kRandom);
  OnlineConfig config = reference_online_config(s);
  config.horizon = 24;
  auto estimate = estimate_transitions(s, 50, config.observed, 5);
  REQUIRE(estimate.ok());
  State state = initial_state(s);  // on the way to the top-right reward, 4 cells above the other
  state.agent = static_cast<int16_t>(s.grid().index(Cell{3, 1}));
  state.adversaries[0] = static_cast<int16_t>(s.grid().index(Cell{0, 6}));
  state.adversaries[1] = static_cast<int16_t>(s.grid().index(Cell{6, 0}));
  state.t = 6;
  REQUIRE(teleport_may_pay(s, config, state));
  OnlineConfig unpruned = config;
  unpruned.prune = false;
  const OnlineModel model = build_online_model(s, unpruned, *estimate, state);
  const SolveResult all = solve_mip(model.mip);
  OnlinePlanner planner(s, config, *estimate);
  const Plan plan = planner.plan(state);
  REQUIRE(all.status == SolveStatus::kOptimal);
  // Out of (3, 1) at t = 19, down to (7, 1) at t = 23: (19 + 20 + 21 + 22) - 100 = -18.
  CHECK(plan.stats.objective - all.objective == doctest::Approx(18.0));
  int first = -1;
  for (Action a : kActions) {
    const int column = model.first_move[static_cast<int>(a)];
    if (column >= 0 && all.values[column] > 0.5) first = static_cast<int>(a);
  }
  CHECK(first == static_cast<int>(*plan.action));
}

TEST_CASE("8 observations win the clockwise games: 294 (5x5) and 475 (9x9) every time") {
  for (Movement m : {Movement::kClockwise, Movement::kCounterclockwise}) {
    const Scenario five = load_scenario("paper-5x5", m);
    const OnlineConfig config = reference_online_config(five);
    auto shared = estimate_transitions(five, 8, config.observed, 2026);
    REQUIRE(shared.ok());
    for (uint64_t seed = 1; seed <= 6; ++seed) {
      // Odd seeds share the run's estimate (the authors' way), even ones estimate their own.
      auto game = run_online_replication(five, config,
                                         seed % 2 ? std::optional(*shared) : std::nullopt, seed);
      REQUIRE(game.ok());
      CHECK(game->outcome == Ending::kSuccess);
      CHECK(game->total_reward == 294);
      CHECK(game->steps == 8);
      CHECK(game->moves.size() == 8);
      CHECK(game->solves.size() == 8);
    }
    const Scenario nine = load_scenario("paper-9x9", m);
    for (uint64_t seed = 1; seed <= 1; ++seed) {
      auto game = run_online_replication(nine, reference_online_config(nine), std::nullopt, seed);
      REQUIRE(game.ok());
      CHECK(game->outcome == Ending::kSuccess);
      CHECK(game->total_reward == 475);
      CHECK(game->steps == 28);
    }
  }
}

namespace {

// A game played through the Method interface (play_episode), estimated from k observations.
struct PlayedGame {
  EpisodeSummary episode;
  Plan last_plan;
  TransitionEstimate estimate;  // as the planner left it
};

PlayedGame play_planner(const Scenario& s, const OnlineConfig& config, int observations,
                        uint64_t seed) {
  auto estimate = estimate_transitions(s, observations, config.observed, seed);
  REQUIRE(estimate.ok());
  OnlinePlanner planner(s, config, *estimate);
  Rng adversary(seed);
  Rng own(seed + 1);
  const EpisodeSummary episode = play_episode(s, online_rules(s, config), planner, adversary, own);
  return {episode, planner.last_plan(), planner.estimate()};
}

}  // namespace

TEST_CASE("the planner plays through the Method interface too") {
  const Scenario s = load_scenario("paper-5x5", Movement::kCounterclockwise);
  const PlayedGame game = play_planner(s, reference_online_config(s), 8, 1);
  CHECK(game.episode.final_state.status == Status::kSuccess);
  CHECK(game.episode.final_state.score == 294);
  CHECK(game.last_plan.stats.status == SolveStatus::kOptimal);
}

TEST_CASE("a reference horizon too short to finish: the replication ends as infeasible") {
  const Scenario s = load_scenario("paper-5x5", Movement::kClockwise);
  OnlineConfig config = reference_online_config(s);
  config.horizon = 6;  // the reward at t = 4 leaves 2 steps for an exit 4 steps away
  auto game = run_online_replication(s, config, std::nullopt, 1);
  REQUIRE(game.ok());
  CHECK(game->outcome == Ending::kInfeasible);
  CHECK(game->steps == 4);
  CHECK(game->total_reward == 197);
  CHECK(game->solves.back().status == SolveStatus::kInfeasible);
  CHECK(game->message.find("T = 6") != std::string::npos);
}

TEST_CASE("without observations the planner ignores the adversary and gets captured") {
  const Scenario s = load_scenario("paper-5x5", Movement::kRandom);
  OnlineConfig config = reference_online_config(s);
  config.observations = 0;
  int captured = 0;
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    auto game = run_online_replication(s, config, std::nullopt, seed);
    REQUIRE(game.ok());
    if (game->outcome != Ending::kCaptured) continue;
    ++captured;
    CHECK(game->total_reward <= -1000 + 200);
    CHECK(game->final_state.status == Status::kCaptured);
  }
  CHECK(captured > 0);
}

TEST_CASE("the paper profile refreshes its estimate with every adversary move it sees") {
  const Scenario s = load_scenario("paper-5x5", Movement::kRandom);
  const PlayedGame game = play_planner(s, paper_online_config(s), 10, 4);
  double seen = 0;
  for (double w : game.estimate.counts[0].weights) seen += w;
  CHECK(seen == 10.0 + game.episode.final_state.t);
  const PlayedGame frozen = play_planner(s, reference_online_config(s), 10, 4);
  seen = 0;
  for (double w : frozen.estimate.counts[0].weights) seen += w;
  CHECK(seen == 10.0);  // O6: the reference never updates its estimate
}

TEST_CASE("a model can be written as CPLEX LP with named variables and constraints") {
  const Scenario s = load_scenario("paper-5x5", Movement::kClockwise);
  const OnlineConfig config = reference_online_config(s);
  ModelOptions options;
  options.with_names = true;
  const OnlineModel model =
      build_online_model(s, config, exact_estimate(s), initial_state(s), options);
  const std::string path =
      (std::filesystem::temp_directory_path() / "casevac_test_online.lp").string();
  REQUIRE(write_cplex_lp(model.mip, path).ok());
  const std::string lp = casevac::testing::read_text(path);
  std::remove(path.c_str());
  CHECK(lp.find(" e: ") != std::string::npos);
  CHECK(lp.find(" f: ") != std::string::npos);
  CHECK(lp.find("x_0_0_0_1_t0") != std::string::npos);
}

namespace {

struct GoldenCase {
  const char* name;
  Movement movement;
  Profile profile;
  int observations;
  int games;
};

// A hash of the moves, outcomes and returns of the cases' games (seeds 100 on).
uint64_t hash_games(std::initializer_list<GoldenCase> cases) {
  uint64_t hash = 0xcbf29ce484222325ULL;
  for (const GoldenCase& c : cases) {
    const Scenario s = load_scenario(c.name, c.movement);
    OnlineConfig config = online_config(c.profile, s);
    config.observations = c.observations;
    for (int g = 0; g < c.games; ++g) {
      auto game = run_online_replication(s, config, std::nullopt, 100 + g);
      REQUIRE(game.ok());
      for (Action a : game->moves) hash = mix(hash, static_cast<uint64_t>(a));
      hash = mix(hash, static_cast<uint64_t>(game->outcome));
      hash = mix(hash, static_cast<uint64_t>(game->total_reward));
    }
  }
  return hash;
}

}  // namespace

// The reference and paper profiles' games as they have been played since the DP (the improved
// profile's hash changes with its planner; it is pinned apart).
TEST_CASE("golden hash of the moves played (the same natively and in WebAssembly)") {
  CHECK(hash_games({{"paper-5x5", Movement::kRandom, Profile::kReference, 25, 6},
                    {"paper-5x5", Movement::kRandom, Profile::kPaper, 10, 4},
                    {"paper-9x9", Movement::kRandom, Profile::kPaper, 50, 2},
                    {"paper-9x9", Movement::kCounterclockwise, Profile::kReference, 8, 1}}) ==
        0x3ee90f7b4642a323ULL);
  CHECK(hash_games({{"paper-9x9", Movement::kRandom, Profile::kImproved, 25, 2},
                    {"ace", Movement::kRandom, Profile::kImproved, 25, 1}}) ==
        0x3be2b29292790f9cULL);
}

TEST_CASE("the true-model forecast is each adversary's exact marginal, shared coin or not") {
  const Scenario s = load_scenario("paper-9x9", Movement::kRandom);
  const int cells = s.grid().cell_count();
  const State start = initial_state(s);
  const int steps = 3;
  const std::vector<double> forecast =
      forecast_risk(s, exact_estimate(s), start.adversaries, steps);
  REQUIRE(forecast.size() == static_cast<std::size_t>(steps * cells));
  // The same marginals by enumerating the joint distribution, with and without the shared coin.
  for (const bool shared : {false, true}) {
    Rules rules = default_rules(s);
    rules.shared_random_coin = shared;
    std::map<AdversaryCells, double> joint{{start.adversaries, 1.0}};
    for (int t = 1; t <= steps; ++t) {
      std::map<AdversaryCells, double> next;
      for (const auto& [cells_now, p] : joint) {
        const double weight = p;  // clang 14 cannot capture structured bindings
        for_each_adversary_outcome(
            s, rules, cells_now, [&](const AdversaryCells& c, double q) { next[c] += weight * q; });
      }
      joint = std::move(next);
      std::vector<double> marginal(cells, 0.0);
      for (const auto& [cells_now, p] : joint) {
        for (int k = 0; k < s.adversary_count(); ++k) marginal[cells_now[k]] += p;
      }
      for (int cell = 0; cell < cells; ++cell) {
        CHECK(forecast[(t - 1) * cells + cell] == doctest::Approx(marginal[cell]).epsilon(1e-12));
      }
    }
  }
  // One move of a random adversary on a ring: its two neighbours, 1/2 each.
  const int a = s.grid().index({0, 7});
  const int b = s.grid().index({1, 6});
  CHECK(forecast[a] == 0.5);
  CHECK(forecast[b] == 0.5);
}

TEST_CASE("a clockwise adversary's true-model forecast is certain") {
  const Scenario s = load_scenario("paper-5x5");  // clockwise from (1, 1): (1, 2), (1, 3), (2, 3)
  const std::vector<double> forecast =
      forecast_risk(s, exact_estimate(s), initial_state(s).adversaries, 3);
  const int cells = s.grid().cell_count();
  CHECK(forecast[0 * cells + s.grid().index({1, 2})] == 1.0);
  CHECK(forecast[1 * cells + s.grid().index({1, 3})] == 1.0);
  CHECK(forecast[2 * cells + s.grid().index({2, 3})] == 1.0);
  double total = 0;
  for (double p : forecast) total += p;
  CHECK(total == 3.0);
  CHECK(forecast_risk(s, exact_estimate(s), initial_state(s).adversaries, 0).empty());
}
