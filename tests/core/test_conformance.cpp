// The conformance battery: every scenario in assets/ (with every movement its territories
// allow) must satisfy the game's invariants under random play, and every registry method must
// play (or refuse on one line) a battery of valid scenario files.
#include <algorithm>
#include <map>

#include <nlohmann/json.hpp>

#include "casevac/game/exact.h"
#include "casevac/game/method.h"
#include "casevac/methods/registry.h"
#include "casevac/session/session.h"
#include "support.h"

using namespace casevac;

namespace {

std::vector<Scenario> every_variant() {
  std::vector<Scenario> variants;
  for (const std::string& file : casevac::testing::scenario_files()) {
    const Scenario base = casevac::testing::scenario_from(casevac::testing::read_text(file));
    variants.push_back(base);
    for (Movement m : kMovements) {
      auto moved = with_movement(base, m);
      if (moved.ok()) variants.push_back(*moved);
    }
  }
  return variants;
}

bool is_allowed_reward(const Scenario& s, int reward) {
  if (reward == s.scheme().step || reward == s.scheme().capture || reward == s.scheme().exit) {
    return true;
  }
  for (int r = 0; r < s.reward_count(); ++r) {
    if (reward == s.reward_value(r)) return true;
  }
  return false;
}

// Plays random games and checks every step; returns a hash of the whole trace.
uint64_t check_random_play(const Scenario& s, uint64_t seed, int games) {
  uint64_t trace = 0;
  casevac::testing::play_random_games(
      s, seed, games, 400, [&](const State& before, Action, const StepResult& r) {
        const State& next = r.next;
        REQUIRE(s.grid().distance(before.agent, next.agent) == 1);
        for (int k = 0; k < s.adversary_count(); ++k) {
          REQUIRE(s.patrol(k).position(next.adversaries[k]) >= 0);
          REQUIRE(s.grid().distance(before.adversaries[k], next.adversaries[k]) == 1);
        }
        REQUIRE(is_allowed_reward(s, r.reward));
        REQUIRE((next.collected & ~s.all_rewards()) == 0u);
        REQUIRE((before.collected & ~next.collected) == 0u);  // never uncollected
        REQUIRE(r.terminated ==
                (next.status != Status::kOngoing && next.status != Status::kTruncated));
        REQUIRE(next.t == before.t + 1);
        REQUIRE(next.score == before.score + r.reward);
        trace = hash_state(next, trace ^ 0x9e3779b97f4a7c15ULL);
      });
  return trace;
}

}  // namespace

TEST_CASE(
    "conformance: random play keeps every invariant, and the same seed gives the same trace") {
  for (const Scenario& s : every_variant()) {
    CAPTURE(s.name());
    CAPTURE(movement_name(s.patrol(0).movement()));
    const uint64_t first = check_random_play(s, 17, 30);
    CHECK(check_random_play(s, 17, 30) == first);
    CHECK(check_random_play(s, 18, 30) != first);
  }
}

// The exact models this battery solves stay this small (the paper's games and ace; the larger
// shipped evacuations have their own tests in the CLI suite, which runs release builds only).
constexpr uint64_t kExactBatteryStates = 200'000;

TEST_CASE("conformance: the exact optimum exists and is bounded by the best conceivable route") {
  int solved = 0;
  for (const Scenario& s : every_variant()) {
    CAPTURE(s.name());
    if (game_state_count(s) > kExactBatteryStates) continue;
    ++solved;
    auto model = ExactModel::build(s, default_rules(s));
    REQUIRE(model.ok());
    auto solution = solve_optimum(*model);
    REQUIRE(solution.ok());
    int ceiling = s.scheme().exit;
    for (int r = 0; r < s.reward_count(); ++r) ceiling += s.reward_value(r);
    CHECK(solution->expected_return <= ceiling);
    CHECK(solution->success_probability >= 0.0);
    CHECK(solution->success_probability <= 1.0);
  }
  CHECK(solved >= 10);  // the paper's two grids (four variants each) and ace (two)
}

// ---- The method battery ----------------------------------------------------------------------
//
// Every registry method, every profile, on a battery of valid scenario files: a few written to
// order (a 2x2 grid, no adversaries, no rewards, four adversaries, cell-list territories,
// periphery exits, step caps) and 16 generated ones (sizes 3-6, 0-4 adversaries on rings or
// random cell lists with every movement, 0-3 rewards, exit lists or "periphery", some step caps;
// a fixed seed, kept when the validator accepts them). Each must run a unit and drive a
// page Session, or refuse with a one-line bad-input or limit message; never crash. Small budgets
// keep it to seconds, natively and under node.

namespace {

using nlohmann::json;

json cell_json(int row, int col) {
  return json::array({row, col});
}

// A valid scenario file written to order.
std::vector<std::string> written_scenarios() {
  return {
      R"({"name":"2x2","size":2,"start":[0,0],"exits":[[1,1]],"rewards":[],"adversaries":[]})",
      R"({"name":"noadv","size":4,"start":[0,0],"exits":[[3,3]],"rewards":[{"cell":[1,2],"value":200}],"adversaries":[]})",
      R"({"name":"noreward","size":4,"start":[0,0],"exits":"periphery","rewards":[],
          "adversaries":[{"start":[1,1],"territory":{"cells":[[1,1],[1,2],[2,2],[2,1]]},"movement":"clockwise"}]})",
      R"({"name":"four","size":6,"start":[0,0],"exits":[[5,5]],"rewards":[{"cell":[0,5]},{"cell":[5,0]}],
          "adversaries":[
            {"start":[1,1],"territory":{"cells":[[1,1],[1,2]]},"movement":"random"},
            {"start":[1,4],"territory":{"cells":[[1,4],[2,4],[3,4]]},"movement":"random"},
            {"start":[4,1],"territory":{"cells":[[4,1],[4,2]]},"movement":"random"},
            {"start":[3,3],"territory":{"cells":[[3,3],[3,2],[2,2],[2,3]]},"movement":"counterclockwise"}]})",
      R"({"name":"capped","size":6,"start":[4,4],"exits":"periphery","step_cap":9,
          "scheme":{"step":-2,"capture":-100,"exit":50},"rewards":[{"cell":[4,3],"value":30}],
          "adversaries":[{"start":[1,2],"territory":{"ring":{"center":[2,2]}},"movement":"random"}]})",
  };
}

// A random adversary: on a ring (any movement), a 2x2 square of cells (a loop: any movement) or
// a random walk's cells (random movement), starting on its territory's first cell.
json random_adversary(Rng& rng, int size) {
  const char* movements[] = {"random", "clockwise", "counterclockwise"};
  const auto at = [&](int lowest, int highest) {
    return lowest + static_cast<int>(rng.uniform_int(static_cast<uint64_t>(highest - lowest + 1)));
  };
  const int kind = static_cast<int>(rng.uniform_int(3));
  if (kind == 0 && size >= 3) {
    const int row = at(1, size - 2);
    const int col = at(1, size - 2);
    return {{"start", cell_json(row - 1, col - 1)},
            {"territory", {{"ring", {{"center", cell_json(row, col)}}}}},
            {"movement", movements[rng.uniform_int(3)]}};
  }
  int row = at(0, size - 2);
  int col = at(0, size - 2);
  json cells = json::array();
  if (kind == 1) {
    cells = {cell_json(row, col), cell_json(row, col + 1), cell_json(row + 1, col + 1),
             cell_json(row + 1, col)};
    return {{"start", cells[0]},
            {"territory", {{"cells", cells}}},
            {"movement", movements[rng.uniform_int(3)]}};
  }
  cells.push_back(cell_json(row, col));
  for (int i = at(2, 6); i > 0; --i) {
    const int direction = static_cast<int>(rng.uniform_int(4));
    row = std::clamp(row + (direction == 0) - (direction == 1), 0, size - 1);
    col = std::clamp(col + (direction == 2) - (direction == 3), 0, size - 1);
    if (std::find(cells.begin(), cells.end(), cell_json(row, col)) == cells.end()) {
      cells.push_back(cell_json(row, col));
    }
  }
  return {{"start", cells[0]}, {"territory", {{"cells", cells}}}, {"movement", "random"}};
}

// A generated file's exact model stays this small: every method of the battery builds or solves
// it, some several times, in the sanitizer and WebAssembly builds too (6x6 grids with four
// adversaries reached millions of states, and the battery took minutes there). The written files
// and the exact tests cover the large models.
constexpr uint64_t kBatteryStates = 20'000;

// A random scenario file that the validator accepts, or "": the start and exits first, then
// each random adversary (three tries), reward and the step cap kept only if the file stays valid
// and its exact model within kBatteryStates.
std::string random_scenario(Rng& rng, int index) {
  const int size = 3 + static_cast<int>(rng.uniform_int(4));
  const auto any_cell = [&] {
    return cell_json(static_cast<int>(rng.uniform_int(size)),
                     static_cast<int>(rng.uniform_int(size)));
  };
  json file = {
      {"name", "generated-" + std::to_string(index)}, {"size", size}, {"start", any_cell()}};
  file["exits"] = rng.bernoulli(0.3) ? json("periphery") : json::array({any_cell()});
  file["rewards"] = json::array();
  file["adversaries"] = json::array();
  const auto valid = [&] {
    const auto scenario = parse_scenario(file.dump());
    return scenario.ok() && game_state_count(*scenario) <= kBatteryStates;
  };
  if (!valid()) return "";
  const auto keep_if_valid = [&](json& list, const auto& make, int tries) {
    for (int attempt = 0; attempt < tries; ++attempt) {
      list.push_back(make());
      if (valid()) return;
      list.erase(list.size() - 1);
    }
  };
  for (int k = static_cast<int>(rng.uniform_int(5)); k > 0; --k) {
    keep_if_valid(
        file["adversaries"], [&] { return random_adversary(rng, size); }, 3);
  }
  for (int r = static_cast<int>(rng.uniform_int(4)); r > 0; --r) {
    keep_if_valid(
        file["rewards"],
        [&] {
          return json{{"cell", any_cell()}};
        },
        1);
  }
  if (rng.bernoulli(0.25)) {
    file["step_cap"] = 4 + static_cast<int>(rng.uniform_int(40));
    if (!valid()) file.erase("step_cap");
  }
  return file.dump();
}

// The battery: the written scenarios and 16 generated ones.
std::vector<Scenario> battery() {
  std::vector<Scenario> scenarios;
  for (const std::string& text : written_scenarios())
    scenarios.push_back(casevac::testing::scenario_from(text));
  Rng rng(20240518);
  for (int attempt = 0; scenarios.size() < written_scenarios().size() + 16; ++attempt) {
    REQUIRE(attempt < 1000);
    const std::string text = random_scenario(rng, attempt);
    if (!text.empty()) scenarios.push_back(casevac::testing::scenario_from(text));
  }
  return scenarios;
}

// Small budgets: one epoch (a network's training dominates the battery's time), a few
// observations.
MethodParams small_params(const MethodEntry& entry, Profile profile) {
  MethodParams params;
  params.profile = profile;
  if (entry.uses(Param::kEpochs)) params.epochs = 1;
  if (entry.uses(Param::kObservations)) params.observations = 4;
  return params;
}

std::vector<Profile> profiles_of(const MethodEntry& entry) {
  if (entry.profiles.empty()) return {Profile::kReference};
  return {entry.profiles.begin(), entry.profiles.end()};
}

// A unit's record without its clock readings (the planner's solve seconds).
json without_timings(const std::string& record) {
  json j = json::parse(record);
  for (auto it = j.begin(); it != j.end();) {
    it = it.key().find("seconds") != std::string::npos ? j.erase(it) : std::next(it);
  }
  return j;
}

// A refusal must be bad input or a limit, on one line.
void check_refusal(const Error& error) {
  CAPTURE(error.message);
  CHECK((error.code == ErrorCode::kInvalidInput || error.code == ErrorCode::kLimitExceeded));
  CHECK(!error.message.empty());
  CHECK(error.message.find('\n') == std::string::npos);
}

template <class T>
void works_or_refuses(const Result<T>& result) {
  if (!result) check_refusal(result.error());
}

}  // namespace

TEST_CASE("battery: the scenarios cover every kind the issue lists") {
  int sizes_of_two = 0, without_adversaries = 0, with_four = 0, without_rewards = 0, capped = 0,
      periphery = 0, cell_lists = 0, random = 0, loops = 0;
  for (const Scenario& s : battery()) {
    sizes_of_two += s.size() == 2;
    without_adversaries += s.adversary_count() == 0;
    with_four += s.adversary_count() == 4;
    without_rewards += s.reward_count() == 0;
    capped += s.step_cap().has_value();
    periphery += static_cast<int>(s.exits().size()) == 4 * s.size() - 4 && s.size() > 2;
    for (int k = 0; k < s.adversary_count(); ++k) {
      cell_lists += s.patrol(k).territory().size() != 8;  // a ring of radius 1 has 8 cells
      random += s.patrol(k).movement() == Movement::kRandom;
      loops += s.patrol(k).movement() != Movement::kRandom;
    }
  }
  MESSAGE(battery().size() << " scenarios: " << sizes_of_two << " 2x2, " << without_adversaries
                           << " without adversaries, " << with_four << " with four, "
                           << without_rewards << " without rewards, " << capped
                           << " with a step cap, " << periphery << " with periphery exits");
  for (const int count : {sizes_of_two, without_adversaries, with_four, without_rewards, capped,
                          periphery, cell_lists, random, loops}) {
    CHECK(count >= 1);
  }
}

TEST_CASE("battery: every method runs a unit on every valid scenario, or refuses it on one line") {
  std::map<std::string, int> refused;
  int units = 0;
  for (const Scenario& scenario : battery()) {
    CAPTURE(scenario_to_json(scenario.spec()));
    ExactOptimum optimum(scenario, default_rules(scenario));
    for (const MethodEntry& entry : method_registry()) {
      if (!entry.has_cli) continue;
      for (const Profile profile : profiles_of(entry)) {
        CAPTURE(entry.name);
        CAPTURE(profile_name(profile));
        const MethodParams params = small_params(entry, profile);
        auto method = make_method(entry, {scenario, params, 7, optimum});
        auto unit = method ? (*method)->run_unit(7, {}) : Result<UnitOutcome>(method.error());
        if (!unit) {
          check_refusal(unit.error());
          ++refused[std::string(entry.name) + "/" + std::string(profile_name(profile))];
          continue;
        }
        ++units;
        CHECK(unit->seed == 7u);
        CHECK(unit->steps >= 0);
        CHECK(unit->success == (outcome_name(*unit) == "success"));
        CHECK(json::parse(unit->record).is_object());
        CHECK(json::parse(unit->report).is_object());
        // Same seed, same unit (checked in the release and WebAssembly builds; the sanitizer
        // build, several times slower, plays each unit once).
        if (casevac::testing::kSanitizerBuild) continue;
        const auto again = (*method)->run_unit(7, {});
        REQUIRE(again.ok());
        CHECK(without_timings(again->record) == without_timings(unit->record));
      }
    }
  }
  std::string summary;
  for (const auto& [name, count] : refused) summary += " " + name + ":" + std::to_string(count);
  MESSAGE(units << " units; refused:" << (summary.empty() ? " none" : summary));
  // Only the reference planner's one shared estimate refuses layouts (spec O5); everything else
  // plays every valid file.
  for (const auto& [name, count] : refused) CHECK(name == "online/reference");
}

// One Session per scenario, switching from method to method as the page does (so the scenario's
// exact model is solved once, not once per method).
TEST_CASE("battery: the page's Session plays every method on every valid scenario") {
  for (const Scenario& scenario : battery()) {
    const std::string text = scenario_to_json(scenario.spec());
    CAPTURE(text);
    Session session;
    REQUIRE(session.load(text).ok());
    for (const MethodEntry& entry : method_registry()) {
      for (const Profile profile : profiles_of(entry)) {
        CAPTURE(entry.name);
        CAPTURE(profile_name(profile));
        auto chosen = session.set_method(entry.name, small_params(entry, profile));
        if (!chosen) {
          check_refusal(chosen.error());
          continue;
        }
        REQUIRE(session.reset(11).ok());
        if (entry.learns) REQUIRE(session.train(casevac::testing::sized(1000, 100)).ok());
        for (int step = 0; step < 12 && session.snapshot().status == "ongoing"; ++step) {
          const bool manual = entry.name == "manual";
          const auto action = manual
                                  ? std::optional<Action>(nth_action(
                                        legal_action_mask(session.scenario(), session.state()), 0))
                                  : std::nullopt;
          const auto stepped = session.step(action);
          works_or_refuses(stepped);
          if (!stepped) break;
        }
        works_or_refuses(session.optimum());
        works_or_refuses(session.action_values());
        works_or_refuses(session.evaluation());
        CHECK(session.forecast(3).size() == 3u);
        (void)session.planned_path();
        (void)session.transitions();
        if (entry.has_cli) works_or_refuses(session.replicate_next());
      }
    }
  }
}
