// Online optimization: model size and solve time of one step (5x5 and 9x9, at t0 = 0 and
// mid-game; unpruned, pruned by reachability, and the planner's default that also prunes by the
// relaxation bound), then whole games and the time a full Table 3, 4, 7 or 8 would take.
#include <algorithm>
#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "bench.h"
#include "casevac/plan/online.h"
#include "io/scenario_files.h"

namespace casevac::bench {
namespace {

constexpr uint64_t kSeed = 2026;

Scenario scenario(const char* name, Movement movement) {
  auto loaded = cli::load_scenario_file(scenario_path(name));
  CASEVAC_ASSERT(loaded.ok());
  return *with_movement(*loaded, movement);
}

// The state after the planner has played `moves` steps (or the last one before the game ended).
State state_after(const Scenario& s, const OnlineConfig& config, const TransitionEstimate& estimate,
                  int moves) {
  OnlinePlanner planner(s, config, estimate);
  Rng adversary = Rng::stream(kSeed, "adversary");
  const Rules rules = online_rules(s, config);
  State state = initial_state(s);
  for (int k = 0; k < moves; ++k) {
    const Plan plan = planner.plan(state);
    if (!plan.action) break;
    const State next = step(s, rules, state, *plan.action, adversary).next;
    if (next.status != Status::kOngoing) break;
    state = next;
  }
  return state;
}

void report_step(const std::string& label, const Scenario& s, const OnlineConfig& config,
                 const TransitionEstimate& estimate, const State& state) {
  const char* variants[] = {"unpruned", "reachable", "planner"};
  for (int v = 0; v < 3; ++v) {
    OnlineConfig c = config;
    c.prune = v > 0;
    c.prune_by_bound = v == 2;
    OnlinePlanner planner(s, c, estimate);
    Plan plan;
    const double seconds = best_seconds([&] { plan = planner.plan(state); }, v == 0 ? 1 : 3);
    const std::string name = label + " t0=" + std::to_string(state.t) + " " + variants[v];
    report("online", name + " columns", plan.stats.columns, "");
    report("online", name + " rows", plan.stats.rows, "");
    report("online", name + " nonzeros", static_cast<double>(plan.stats.nonzeros), "");
    report("online", name + " step", seconds * 1e3, "ms");
  }
}

// Wall seconds per game over `games` replications sharing one estimate, and the outcomes.
double seconds_per_game(const Scenario& s, const OnlineConfig& config, int games,
                        const std::string& label) {
  auto estimate = estimate_transitions(s, config.observations, config.observed, kSeed);
  CASEVAC_ASSERT(estimate.ok());
  int successes = 0;
  long total = 0;
  const double seconds = best_seconds(
      [&] {
        successes = 0;
        total = 0;
        for (int g = 0; g < games; ++g) {
          auto game = run_online_replication(s, config, *estimate, kSeed + g);
          CASEVAC_ASSERT(game.ok());
          if (game->outcome != Ending::kSuccess) continue;
          ++successes;
          total += game->total_reward;
        }
      },
      1);
  report("online", label + " successes", successes, "of " + std::to_string(games));
  if (successes > 0) report("online", label + " average reward", double(total) / successes, "");
  report("online", label + " game", seconds / games * 1e3, "ms");
  return seconds / games;
}

// A step this build plans differently from the build before the node limit (1c75b98): its GLPK
// solve hit the node limit, its first incumbent was the search's fallback walk, or a second
// search ran (under the LP relaxation's penalties). Every other step runs the same code as there.
struct ChangedStep {
  double seconds;  // this build's plan() call
  State state;
  TransitionEstimate estimate;  // the planner's, at the step
  OnlineConfig config;
  bool fallback_walk;  // the first search fell back to its last pass
};

// Every step's solve of a set of games: the planner's wall time (model, DP and GLPK) and GLPK's
// own clock, and the games' outcomes.
struct Steps {
  std::vector<double> plan;    // seconds per step, the whole plan() call
  std::vector<double> glpk;    // seconds per step, GLPK's clock
  int capped = 0;              // steps whose solve the node limit stopped (online.h, kNodeLimit)
  int second_searches = 0;     // steps whose first search proved no plan (a second one ran)
  double worst_unchanged = 0;  // seconds of the slowest step the previous build planned alike
  std::optional<ChangedStep> worst_changed;  // the slowest of the others
  int games = 0;
  int successes = 0;
  double total_return = 0;  // every game's score, captures included
};

// The previous build's solve of a changed step, emulated: no node limit, no second search and,
// where the first search fell back to its last pass, no incumbent and no bound (that build's
// search returned no walk). GLPK stops after kPreviousLimit seconds so that the benchmark ends.
constexpr double kPreviousLimit = 120.0;

Plan previous_build_plan(const Scenario& s, const ChangedStep& changed, double& seconds) {
  OnlineConfig config = changed.config;
  config.solve.node_limit.reset();
  config.solve.time_limit_seconds = kPreviousLimit;
  config.search.second = 0;
  if (changed.fallback_walk) config.prune_by_bound = false;
  OnlinePlanner planner(s, config, changed.estimate);
  Plan plan;
  seconds = best_seconds([&] { plan = planner.plan(changed.state); }, 1);
  return plan;
}

// Plays game `seed` with an estimate from its own seed (--estimate per-replication), timing
// every step.
void play(const Scenario& s, const OnlineConfig& config, uint64_t seed, Steps& steps) {
  auto estimate = observe_adversaries(s, config, seed);
  CASEVAC_ASSERT(estimate.ok());
  OnlinePlanner planner(s, config, *estimate);
  Rng adversary = Rng::stream(seed, "adversary");
  const Rules rules = online_rules(s, config);
  State state = initial_state(s);
  while (state.status == Status::kOngoing) {
    const auto start = std::chrono::steady_clock::now();
    const Plan plan = planner.plan(state);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    steps.plan.push_back(seconds);
    steps.glpk.push_back(plan.stats.seconds);
    const bool capped = plan.stats.status == SolveStatus::kNodeLimit;
    steps.capped += capped;
    steps.second_searches += plan.stats.second_search;
    if (!capped && !plan.stats.fallback_walk && !plan.stats.second_search) {
      steps.worst_unchanged = std::max(steps.worst_unchanged, seconds);
    } else if (!steps.worst_changed || seconds > steps.worst_changed->seconds) {
      steps.worst_changed =
          ChangedStep{seconds, state, planner.estimate(), config, plan.stats.fallback_walk};
    }
    if (!plan.action) break;
    const StepResult result = step(s, rules, state, *plan.action, adversary);
    planner.observe(state, *plan.action, result);
    state = result.next;
  }
  ++steps.games;
  steps.successes += state.status == Status::kSuccess;
  steps.total_return += state.score;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : (v[v.size() / 2 - 1] + v[v.size() / 2]) / 2;
}

void report_steps(const std::string& label, const Steps& steps) {
  report("online", label + " games", steps.games, "");
  report("online", label + " successes", steps.successes, "of " + std::to_string(steps.games));
  report("online", label + " mean return", steps.total_return / std::max(1, steps.games), "");
  report("online", label + " steps", static_cast<double>(steps.plan.size()), "");
  report("online", label + " worst step",
         *std::max_element(steps.plan.begin(), steps.plan.end()) * 1e3, "ms");
  report("online", label + " median step", median(steps.plan) * 1e3, "ms");
  report("online", label + " worst glpk solve",
         *std::max_element(steps.glpk.begin(), steps.glpk.end()) * 1e3, "ms");
  report("online", label + " median glpk solve", median(steps.glpk) * 1e3, "ms");
  report("online", label + " steps at the node limit", steps.capped,
         "(GLPK stopped after " + std::to_string(kNodeLimit) + " nodes; plan unproven)");
  report("online", label + " steps with a second search", steps.second_searches,
         "(the first proved no plan; LP relaxation's penalties)");
}

// The worst step against the previous build's on the same games: the steps it planned alike
// take the same time, so its worst is that of those or of its solve of this build's slowest
// changed step (a lower bound when GLPK ran into kPreviousLimit).
void report_previous_build(const std::string& label, const Scenario& s, const Steps& steps) {
  const double worst = *std::max_element(steps.plan.begin(), steps.plan.end());
  double previous = steps.worst_unchanged;
  std::string note = "(no step planned differently)";
  if (steps.worst_changed) {
    double seconds = 0;
    const Plan plan = previous_build_plan(s, *steps.worst_changed, seconds);
    const bool limited = plan.stats.status == SolveStatus::kTimeLimit;
    report("online", label + " previous build's solve of the slowest changed step", seconds * 1e3,
           limited ? "ms (GLPK's time limit: a lower bound)" : "ms");
    previous = std::max(previous, seconds);
    note = limited ? "(a lower bound)" : "";
  }
  report("online", label + " worst step, previous build / this build", previous / worst, note);
}

// The random-adversary tables' games with per-replication estimates (Table 4 on 5x5, Table 8 on
// 9x9: k = 10, 25, 50, 75, `games` each), in a profile.
void worst_steps(const char* name, Profile profile, int games, const std::string& label) {
  const Scenario s = scenario(name, Movement::kRandom);
  Steps all;
  for (int k : {10, 25, 50, 75}) {
    OnlineConfig config = online_config(profile, s);
    config.observations = k;
    for (int g = 0; g < games; ++g) play(s, config, kSeed + static_cast<uint64_t>(g), all);
  }
  report_steps(label, all);
  report_previous_build(label, s, all);
}

void run() {
  report("online", "solver " + solver_version() + " thread-safe", solver_is_thread_safe(), "");
  for (const char* name : {"paper-5x5", "paper-9x9"}) {
    const Scenario s = scenario(name, Movement::kRandom);
    OnlineConfig config = reference_online_config(s);
    auto estimate = estimate_transitions(s, 75, config.observed, kSeed);
    CASEVAC_ASSERT(estimate.ok());
    const std::string label = std::string(name) + " random k=75";
    report_step(label, s, config, *estimate, initial_state(s));
    report_step(label, s, config, *estimate, state_after(s, config, *estimate, 6));
  }
  // Whole games, reference profile, and the tables they make (50 replications per column).
  const int games = 10;
  double table3 = 0, table4 = 0, table7 = 0, table8 = 0;
  for (Movement m : {Movement::kClockwise, Movement::kCounterclockwise}) {
    const std::string dir(movement_name(m));
    const Scenario five = scenario("paper-5x5", m);
    table3 += 50 * seconds_per_game(five, reference_online_config(five), games, "5x5 " + dir);
    const Scenario nine = scenario("paper-9x9", m);
    table7 += 50 * seconds_per_game(nine, reference_online_config(nine), games, "9x9 " + dir);
  }
  for (int k : {10, 25, 50, 75}) {
    const std::string label = "random k=" + std::to_string(k);
    const Scenario five = scenario("paper-5x5", Movement::kRandom);
    OnlineConfig config5 = reference_online_config(five);
    config5.observations = k;
    table4 += 50 * seconds_per_game(five, config5, games, "5x5 " + label);
    const Scenario nine = scenario("paper-9x9", Movement::kRandom);
    OnlineConfig config9 = reference_online_config(nine);
    config9.observations = k;
    table8 += 50 * seconds_per_game(nine, config9, games, "9x9 " + label);
  }
  report("online", "table 3 projected (one thread)", table3, "s");
  report("online", "table 4 projected (one thread)", table4, "s");
  report("online", "table 7 projected (one thread)", table7, "s");
  report("online", "table 8 projected (one thread)", table8, "s");
  // Worst and median solve over the random tables' games, per-replication estimates.
  worst_steps("paper-5x5", Profile::kReference, 50, "table 4 reference per-replication");
  worst_steps("paper-9x9", Profile::kReference, 50, "table 8 reference per-replication");
  worst_steps("paper-9x9", Profile::kImproved, 50, "table 8 improved per-replication");
  // The improved profile against the exact optimum (casevac optimum): 200 games at k = 25.
  for (const char* name : {"paper-9x9", "paper-5x5", "ace"}) {
    const Scenario s = scenario(name, Movement::kRandom);
    OnlineConfig config = improved_online_config(s);
    config.observations = 25;
    Steps steps;
    for (int g = 0; g < 200; ++g) play(s, config, kSeed + static_cast<uint64_t>(g), steps);
    report_steps(std::string(name) + " improved random k=25", steps);
  }
  for (const char* name : {"paper-5x5", "paper-9x9"}) {
    const Scenario s = scenario(name, Movement::kRandom);
    OnlineConfig config = paper_online_config(s);
    config.observations = 75;
    seconds_per_game(s, config, games, std::string(name) + " paper profile random k=75");
  }
}

}  // namespace

Section online_section() {
  return {"online", "online-optimization planner: model size, step and game times", run};
}

}  // namespace casevac::bench
