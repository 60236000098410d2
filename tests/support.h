// Helpers shared by the doctest suites: reading assets (natively and under node, whose build
// maps the real file system with NODERAWFS) and building scenarios inline.
#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "casevac/game/exact.h"
#include "casevac/game/method.h"
#include "casevac/game/scenario.h"

namespace casevac::testing {

inline std::string assets_dir() {
  return CASEVAC_ASSETS_DIR;
}

/// True in the AddressSanitizer build, where long learning runs are 20 times slower: tests that
/// only measure learning skip there (they run in the release and WebAssembly builds).
/// (GCC defines __SANITIZE_ADDRESS__; clang, which builds the native-debug preset, answers
/// __has_feature.)
#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kSanitizerBuild = true;
#elif defined(__has_feature)
inline constexpr bool kSanitizerBuild = __has_feature(address_sanitizer);
#else
inline constexpr bool kSanitizerBuild = false;
#endif

/// True where long learning runs are several times slower than the native release build: the
/// sanitizer build, and WebAssembly (a DQN training step about seven times slower, measured under
/// node). Tests that measure learning over a thousand games or more run in the native release
/// build only; the golden tests hold the WebAssembly build to the same numbers on short runs.
#ifdef __EMSCRIPTEN__
inline constexpr bool kSlowLearningBuild = true;
#else
inline constexpr bool kSlowLearningBuild = kSanitizerBuild;
#endif

/// A test's size in the sanitizer build, where training and planning run several times slower:
/// the same assertions on a smaller instance there (`sanitized`), the full size in the release
/// and WebAssembly builds.
inline constexpr int sized(int full, int sanitized) {
  return kSanitizerBuild ? sanitized : full;
}

inline std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  REQUIRE_MESSAGE(in.good(), "cannot open " << path);
  std::ostringstream content;
  content << in.rdbuf();
  return content.str();
}

/// Every scenario file in assets/scenarios/, sorted.
inline std::vector<std::string> scenario_files() {
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(assets_dir() + "/scenarios")) {
    if (entry.path().extension() == ".json") files.push_back(entry.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

/// A scenario from assets/scenarios/NAME.json, with an optional movement override.
inline Scenario load_scenario(const std::string& name,
                              std::optional<Movement> movement = std::nullopt) {
  auto scenario = parse_scenario(read_text(assets_dir() + "/scenarios/" + name + ".json"));
  REQUIRE_MESSAGE(scenario.ok(), (scenario.ok() ? "" : scenario.error().message));
  if (!movement) return *scenario;
  auto moved = with_movement(*scenario, *movement);
  REQUIRE_MESSAGE(moved.ok(), (moved.ok() ? "" : moved.error().message));
  return *moved;
}

/// A scenario from inline JSON that must be valid.
inline Scenario scenario_from(const std::string& json) {
  auto scenario = parse_scenario(json);
  REQUIRE_MESSAGE(scenario.ok(), (scenario.ok() ? "" : scenario.error().message));
  return *scenario;
}

/// The error message of inline JSON that must be invalid.
inline std::string error_of(const std::string& json) {
  auto scenario = parse_scenario(json);
  REQUIRE_MESSAGE(!scenario.ok(), "expected an error for: " << json);
  return scenario.error().message;
}

/// A scenario's exact model and optimum under `rules`.
struct SolvedGame {
  ExactModel model;
  ExactSolution solution;
};

inline SolvedGame solve_game(const Scenario& scenario, const Rules& rules) {
  auto model = ExactModel::build(scenario, rules);
  REQUIRE_MESSAGE(model.ok(), (model.ok() ? "" : model.error().message));
  auto solution = solve_optimum(*model);
  REQUIRE_MESSAGE(solution.ok(), (solution.ok() ? "" : solution.error().message));
  return {std::move(model).value(), std::move(solution).value()};
}

/// Plays `games` games of uniformly random legal moves (streams "adversary" and "method" of
/// `seed`, games truncated at `step_cap`), calling `on_step` after every step.
inline void play_random_games(const Scenario& scenario, uint64_t seed, int games, int step_cap,
                              const StepObserver& on_step) {
  Rules rules = default_rules(scenario);
  rules.step_cap = step_cap;
  RandomMethod random(scenario);
  Rng adversary = Rng::stream(seed, "adversary");
  Rng own = Rng::stream(seed, "method");
  for (int g = 0; g < games; ++g) play_episode(scenario, rules, random, adversary, own, on_step);
}

}  // namespace casevac::testing
