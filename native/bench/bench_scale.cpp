// Scaling: the improved online planner (k = 25) on seeded generated evacuations (game/generate.h)
// over grid sizes and casualty counts. Each game is a scenario of its own (generated from the
// game's seed) and is built and played as `casevac run --method online --profile improved
// --observations 25 --seed S` plays a unit (prepare_run, the decision clock of UnitHooks). One
// line per shape: games won, endings, refusals, mean and worst decision time, mean return and
// the decisions of each layer of the planner (online.h: exact, ordered, receding); then the
// growth of the mean decision time with the grid size, per casualty count.
//
// The sweep is every size in CASEVAC_SCALE_SIZES (default 16,32,64,128) times every count in
// CASEVAC_SCALE_CASUALTIES (default 4,8,16,24,32), CASEVAC_SCALE_GAMES games each (default 2);
// a shape whose patrols do not fit its grid is skipped with the generator's reason. Decisions
// are timed on the wall clock, as `casevac run` times them; CASEVAC_SCALE_CLOCK=cpu times them
// in this thread's CPU seconds instead, which other processes on a shared machine do not inflate.
#include <time.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "bench.h"
#include "casevac/game/generate.h"
#include "casevac/methods/json_forms.h"
#include "casevac/methods/run_spec.h"
#include "io/machine.h"

namespace casevac::bench {
namespace {

constexpr int kObservations = 25;
// The exact optimum run_unit scores each unit against is built only where it fits this, so that
// the sweep times the planner, not exact models (where it fits, the line gives the regret).
constexpr uint64_t kOptimumBytes = uint64_t{64} << 20;

// A comma list of positive integers from the environment variable `name`, else `fallback`.
std::vector<int> env_list(const char* name, std::vector<int> fallback) {
  const char* text = std::getenv(name);
  if (text == nullptr || *text == '\0') return fallback;
  std::vector<int> values;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    int value = 0;
    const auto [end, error] = std::from_chars(item.data(), item.data() + item.size(), value);
    if (error != std::errc{} || end != item.data() + item.size() || value <= 0) {
      std::fprintf(stderr, "casevac-bench: %s: '%s' is not a positive integer\n", name,
                   item.c_str());
      std::exit(2);
    }
    values.push_back(value);
  }
  return values;
}

bool cpu_clock() {
  const char* text = std::getenv("CASEVAC_SCALE_CLOCK");
  return text != nullptr && std::string(text) == "cpu";
}

double thread_cpu_seconds() {
  timespec now{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) + static_cast<double>(now.tv_nsec) * 1e-9;
}

// A third of the casualties guarded, as in evac-64 (24 casualties, 8 patrols).
EvacuationShape shape_of(int size, int casualties) {
  return {size, casualties, std::max(1, casualties / 3)};
}

// A generated scenario played as `casevac run` plays the improved planner's unit with `seed`;
// `trace` gets the unit's --trace lines.
Result<UnitOutcome> play_game(const std::string& scenario_json, uint64_t seed,
                              const std::function<void(std::string)>& trace) {
  CASEVAC_TRY(const Scenario scenario, parse_scenario(scenario_json));
  ExactOptions limits;
  limits.max_bytes = kOptimumBytes;
  CASEVAC_TRY(auto game, prepare_game(scenario, "scenario", limits));
  RunSpec spec;
  spec.scenario = scenario.name();
  spec.method = "online";
  spec.params.profile = Profile::kImproved;
  spec.params.observations = kObservations;
  spec.seed = seed;
  CASEVAC_TRY(const PreparedRun run, prepare_run(spec, std::move(game)));
  UnitHooks hooks;
  hooks.clock = cpu_clock() ? thread_cpu_seconds : cli::steady_seconds;
  hooks.trace = trace;
  return run.method->run_unit(seed, hooks);
}

// The games of one shape.
struct Tally {
  int games = 0;
  int won = 0;
  int refused = 0;                     // prepare_run or run_unit returned an error
  std::map<std::string, int> endings;  // every other game's ending (success aside)
  std::map<std::string, int> layers;   // decisions per layer of the planner (exact, ordered, ...)
  int64_t decisions = 0;
  double decision_seconds = 0;
  double worst_decision = 0;
  double total_return = 0;
  int with_optimum = 0;
  double total_regret = 0;

  void add(const UnitOutcome& unit) {
    ++games;
    won += unit.success;
    if (!unit.success) ++endings[std::string(outcome_name(unit))];
    // The game's record (online_method.cpp): the decisions' total and one solve per decision.
    const nlohmann::json record = nlohmann::json::parse(unit.record);
    for (const auto& [status, count] : record["solve_statuses"].items())
      decisions += count.get<int>();
    decision_seconds += record["decision_seconds"].get<double>();
    worst_decision = std::max(worst_decision, unit.decision_seconds_max.value_or(0));
    total_return += unit.reward.value_or(0);
    if (unit.optimum && unit.reward) {
      ++with_optimum;
      total_regret += *unit.optimum - *unit.reward;
    }
  }
  double mean_decision_ms() const {
    return decisions ? decision_seconds / static_cast<double>(decisions) * 1e3 : 0;
  }
};

void print_tally(const EvacuationShape& shape, const Tally& t) {
  const auto truncated = t.endings.find("truncated");
  std::printf(
      "scale: %dx%d casualties=%d patrols=%d games=%d won=%d truncated=%d refused=%d "
      "decisions=%lld clock=%s mean_decision_ms=%.3f worst_decision_ms=%.3f "
      "mean_return=%.2f",
      shape.size, shape.size, shape.casualties, shape.patrols, t.games + t.refused, t.won,
      truncated == t.endings.end() ? 0 : truncated->second, t.refused,
      static_cast<long long>(t.decisions), cpu_clock() ? "cpu" : "wall", t.mean_decision_ms(),
      t.worst_decision * 1e3, t.games ? t.total_return / t.games : 0.0);
  if (t.with_optimum) std::printf(" mean_regret=%.2f", t.total_regret / t.with_optimum);
  for (const auto& [layer, count] : t.layers) std::printf(" layer_%s=%d", layer.c_str(), count);
  for (const auto& [ending, count] : t.endings) {
    if (ending != "truncated") std::printf(" %s=%d", ending.c_str(), count);
  }
  std::printf("\n");
  std::fflush(stdout);
}

// The least-squares slope of log(mean decision) against log(size): decision ~ size^slope.
void print_growth(int casualties, const std::vector<std::pair<int, double>>& points) {
  if (points.size() < 2) return;
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (const auto& [size, ms] : points) {
    const double x = std::log(size), y = std::log(ms);
    sx += x, sy += y, sxx += x * x, sxy += x * y;
  }
  const double n = static_cast<double>(points.size());
  const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  std::printf("scale: casualties=%d mean decision ~ size^%.2f (least squares, sizes %d to %d)\n",
              casualties, slope, points.front().first, points.back().first);
}

// Games 1..`games` of `shape`, game g on the scenario generated from seed g with unit seed g;
// the generator's error when a game's patrols or casualties do not fit the grid.
Result<Tally> play_shape(const EvacuationShape& shape, int games) {
  Tally tally;
  for (int g = 1; g <= games; ++g) {
    const auto seed = static_cast<uint64_t>(g);
    CASEVAC_TRY(const std::string scenario_json, generate_evacuation(shape, seed));
    auto unit = play_game(scenario_json, seed, [&tally](const std::string& line) {
      ++tally.layers[nlohmann::json::parse(line)["solve"]["layer"].get<std::string>()];
    });
    if (unit) {
      tally.add(*unit);
      continue;
    }
    ++tally.refused;
    std::fprintf(stderr, "casevac-bench: scale: game %d of %dx%d refused: %s\n", g, shape.size,
                 shape.size, unit.error().message.c_str());
  }
  return tally;
}

void run_scale() {
  const std::vector<int> sizes = env_list("CASEVAC_SCALE_SIZES", {16, 32, 64, 128});
  const std::vector<int> counts = env_list("CASEVAC_SCALE_CASUALTIES", {4, 8, 16, 24, 32});
  const int games = env_list("CASEVAC_SCALE_GAMES", {2}).front();
  for (int casualties : counts) {
    std::vector<std::pair<int, double>> growth;
    for (int size : sizes) {
      const EvacuationShape shape = shape_of(size, casualties);
      const auto tally = play_shape(shape, games);
      if (!tally) {
        std::printf("scale: %dx%d casualties=%d patrols=%d skipped (%s)\n", size, size, casualties,
                    shape.patrols, tally.error().message.c_str());
        continue;
      }
      print_tally(shape, *tally);
      if (tally->decisions > 0) growth.emplace_back(size, tally->mean_decision_ms());
    }
    print_growth(casualties, growth);
  }
}

}  // namespace

Section scale_section() {
  return {"scale", "improved online planner (k = 25) on generated evacuations by size", run_scale};
}

}  // namespace casevac::bench
