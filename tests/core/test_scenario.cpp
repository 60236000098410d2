// Scenario files: the shipped layouts, the derived patrol cycles, and one test per class of bad
// input (each error must name the field and the problem).
#include <algorithm>
#include <nlohmann/json.hpp>

#include "casevac/game/generate.h"
#include "casevac/game/input_limits.h"
#include "casevac/game/scenario.h"
#include "support.h"

using namespace casevac;
using casevac::testing::error_of;
using casevac::testing::load_scenario;
using Json = nlohmann::json;

namespace {

// The paper's 5x5 game as JSON, to be broken one field at a time.
Json paper_5x5() {
  return Json::parse(R"({
    "name": "t", "size": 5, "start": [0, 0], "exits": [[4, 4]],
    "rewards": [{"cell": [2, 2], "value": 200}],
    "adversaries": [{"start": [1, 1], "territory": {"ring": {"center": [2, 2]}},
                     "movement": "clockwise"}]
  })");
}

std::string error_with(const std::function<void(Json&)>& edit) {
  Json json = paper_5x5();
  edit(json);
  return error_of(json.dump());
}

std::vector<Cell> follow(const Scenario& scenario, int adversary, bool clockwise) {
  const Patrol& patrol = scenario.patrol(adversary);
  std::vector<Cell> cycle;
  int cell = patrol.start();
  for (int i = 0; i <= 8; ++i) {
    cycle.push_back(scenario.grid().cell(cell));
    cell = clockwise ? patrol.clockwise_next(cell) : patrol.counterclockwise_next(cell);
  }
  return cycle;
}

}  // namespace

TEST_CASE("the paper's layouts load as spec section 2.1 describes") {
  const Scenario five = load_scenario("paper-5x5");
  CHECK(five.size() == 5);
  CHECK(five.start() == 0);
  CHECK(five.exits() == std::vector<int>{24});
  CHECK(five.reward_count() == 1);
  CHECK(five.reward_cell(0) == 12);
  CHECK(five.patrol(0).territory().size() == 8);
  CHECK(five.patrol(0).start() == five.grid().index({1, 1}));
  const Scenario nine = load_scenario("paper-9x9");
  CHECK(nine.reward_cell(0) == nine.grid().index({1, 7}));  // top-right first
  CHECK(nine.reward_cell(1) == nine.grid().index({7, 1}));
  CHECK(nine.patrol(0).start() == nine.grid().index({0, 6}));
  CHECK(nine.patrol(1).start() == nine.grid().index({6, 0}));
  CHECK(nine.all_rewards() == 3u);
}

TEST_CASE("patrol cycles are exactly those of spec section 2.2") {
  using C = std::vector<Cell>;
  const Scenario five = load_scenario("paper-5x5");
  CHECK(follow(five, 0, true) ==
        C{{1, 1}, {1, 2}, {1, 3}, {2, 3}, {3, 3}, {3, 2}, {3, 1}, {2, 1}, {1, 1}});
  CHECK(follow(five, 0, false) ==
        C{{1, 1}, {2, 1}, {3, 1}, {3, 2}, {3, 3}, {2, 3}, {1, 3}, {1, 2}, {1, 1}});
  const Scenario nine = load_scenario("paper-9x9");
  CHECK(follow(nine, 0, true) ==
        C{{0, 6}, {0, 7}, {0, 8}, {1, 8}, {2, 8}, {2, 7}, {2, 6}, {1, 6}, {0, 6}});
  CHECK(follow(nine, 0, false) ==
        C{{0, 6}, {1, 6}, {2, 6}, {2, 7}, {2, 8}, {1, 8}, {0, 8}, {0, 7}, {0, 6}});
  CHECK(follow(nine, 1, true) ==
        C{{6, 0}, {6, 1}, {6, 2}, {7, 2}, {8, 2}, {8, 1}, {8, 0}, {7, 0}, {6, 0}});
  CHECK(follow(nine, 1, false) ==
        C{{6, 0}, {7, 0}, {8, 0}, {8, 1}, {8, 2}, {7, 2}, {6, 2}, {6, 1}, {6, 0}});
}

TEST_CASE("the evacuation scenario has a random band and periphery exits") {
  const Scenario ace = load_scenario("ace");
  CHECK(ace.size() == 13);
  CHECK(ace.exits().size() == 48);
  CHECK(ace.patrol(0).territory().size() == 40);
  CHECK_FALSE(ace.patrol(0).is_loop());
  CHECK(ace.is_stochastic());
  CHECK(with_movement(ace, Movement::kClockwise)
            .error()
            .message.find(
                "adversaries[0].movement: clockwise needs a territory that is a simple loop") == 0);
}

TEST_CASE("a spec written back to JSON reads back identically") {
  for (const char* name : {"paper-5x5", "paper-9x9", "ace"}) {
    const Scenario original = load_scenario(name);
    const Scenario again = casevac::testing::scenario_from(scenario_to_json(original.spec()));
    CHECK(scenario_to_json(again.spec()) == scenario_to_json(original.spec()));
    CHECK(again.patrol(0).territory() == original.patrol(0).territory());
  }
}

TEST_CASE("the compact form of a scenario reads back as the same game, in a fraction of the text") {
  for (const std::string& file : casevac::testing::scenario_files()) {
    CAPTURE(file);
    const Scenario original = casevac::testing::scenario_from(casevac::testing::read_text(file));
    const std::string full = scenario_to_json(original.spec());
    const std::string compact = scenario_to_compact_json(original.spec());
    const Scenario again = casevac::testing::scenario_from(compact);
    // The same spec, but for the order in which a ring lists its cells (row by row).
    ScenarioSpec sorted = again.spec();
    ScenarioSpec expected = original.spec();
    for (ScenarioSpec* spec : {&sorted, &expected}) {
      for (AdversarySpec& a : spec->adversaries) {
        std::sort(a.territory.begin(), a.territory.end(),
                  [](Cell x, Cell y) { return std::pair(x.row, x.col) < std::pair(y.row, y.col); });
      }
      std::sort(spec->exits.begin(), spec->exits.end(),
                [](Cell x, Cell y) { return std::pair(x.row, x.col) < std::pair(y.row, y.col); });
    }
    CHECK(scenario_to_json(sorted) == scenario_to_json(expected));
    CHECK(compact.size() * 2 < full.size());
  }
  // A territory that only looks like a ring, and a changed scheme, stay as they are.
  const std::string text =
      R"({"name":"c","size":5,"start":[0,0],"exits":[[4,4]],"rewards":[],)"
      R"("adversaries":[{"start":[1,1],"territory":{"cells":[[1,1],[1,2],[2,2]]},)"
      R"("movement":"random"}],"scheme":{"capture":-100}})";
  CHECK(
      scenario_to_compact_json(casevac::testing::scenario_from(text).spec()) ==
      R"({"adversaries":[{"movement":"random","start":[1,1],"territory":{"cells":[[1,1],[1,2],[2,2]]}}],)"
      R"("exits":[[4,4]],"name":"c","rewards":[],"scheme":{"capture":-100},"size":5,"start":[0,0]})");
}

TEST_CASE("bad input: malformed JSON reports where") {
  const std::string message = error_of("{\"name\": \"t\",\n \"size\": }");
  CHECK(message.find("malformed JSON: parse error at line 2") == 0);
}

TEST_CASE("bad input: integers beyond int, NUL bytes and repeated keys") {
  CHECK(error_with([](Json& j) {
          j["scheme"] = {{"step", 18446744073709551614ULL}};
        }) == "scheme.step: is out of range");
  CHECK(error_with([](Json& j) { j["size"] = 4294967301LL; }) == "size: is out of range");
  const std::string text =
      casevac::testing::read_text(casevac::testing::assets_dir() + "/scenarios/paper-5x5.json");
  CHECK(error_of(text + std::string(1, '\0') + "{}").find("scenario: holds a NUL byte (at byte ") ==
        0);
  CHECK(error_of(R"({"name":"a","name":"b","size":3})") == "name: appears twice (duplicate key)");
  CHECK(
      error_of(
          R"({"name":"a","size":3,"start":[0,0],"exits":[[2,2]],"rewards":[{"cell":[1,1],"cell":[1,2]}],"adversaries":[]})") ==
      "rewards[0].cell: appears twice (duplicate key)");
  CHECK(error_of(R"({"adversaries":[{},{"territory":{"ring":{"radius":1,"radius":2}}}]})") ==
        "adversaries[1].territory.ring.radius: appears twice (duplicate key)");
}

TEST_CASE("bad input: a missing field") {
  CHECK(error_with([](Json& j) { j.erase("size"); }) == "size: missing field");
  CHECK(error_with([](Json& j) { j["adversaries"][0].erase("movement"); }) ==
        "adversaries[0].movement: missing field");
}

TEST_CASE("bad input: an unknown field") {
  CHECK(error_with([](Json& j) { j["colour"] = "red"; }) == "colour: unknown field");
  CHECK(error_with([](Json& j) { j["adversaries"][0]["speed"] = 2; }) ==
        "adversaries[0].speed: unknown field");
  // A key is shown on one line (found by fuzz_scenario: a key holding newlines) and cut.
  CHECK(error_with([](Json& j) { j["scheme"]["a\r\nb"] = 1; }) ==
        "scheme.a\\x0d\\nb: unknown field");
  CHECK(error_with([](Json& j) { j[std::string(100, 'k')] = 1; }) ==
        std::string(80, 'k') + "...: unknown field");
}

TEST_CASE("bad input: wrong types") {
  CHECK(error_with([](Json& j) { j["size"] = "five"; }) == "size: must be an integer (got string)");
  CHECK(error_with([](Json& j) { j["size"] = 5.5; }) == "size: must be an integer (got number)");
  CHECK(error_with([](Json& j) { j["start"] = {0}; }) == "start: must be a cell [row, col]");
  CHECK(error_with([](Json& j) { j["rewards"] = 3; }) == "rewards: must be an array (got number)");
  CHECK(error_with([](Json& j) { j["adversaries"][0]["movement"] = "zigzag"; }) ==
        "adversaries[0].movement: must be \"clockwise\", \"counterclockwise\" or \"random\" "
        "(got \"zigzag\")");
}

TEST_CASE("bad input: size out of range") {
  CHECK(error_with([](Json& j) { j["size"] = 1; }) == "size: must be between 2 and 128 (got 1)");
  CHECK(error_with([](Json& j) { j["size"] = 129; }) ==
        "size: must be between 2 and 128 (got 129)");
}

TEST_CASE("bad input: cells off the grid") {
  CHECK(error_with([](Json& j) {
          j["exits"] = {{5, 4}};
        }) == "exits[0]: (5, 4) is off the 5x5 grid");
  CHECK(error_with([](Json& j) { j["start"] = {-1, 0}; }) == "start: (-1, 0) is off the 5x5 grid");
  CHECK(error_with([](Json& j) {
          j["rewards"][0]["cell"] = {2, 9};
        }) == "rewards[0].cell: (2, 9) is off the 5x5 grid");
  CHECK(error_with([](Json& j) {
          j["adversaries"][0]["territory"]["ring"]["center"] = {0, 0};
        }).find("adversaries[0].territory: (-1, -1) is off the 5x5 grid") == 0);
}

TEST_CASE("bad input: the UAV starts on an adversary's cell") {
  CHECK(error_with([](Json& j) {
          j["adversaries"][0] = {{"start", {0, 0}},
                                 {"territory", {{"cells", {{0, 0}, {0, 1}}}}},
                                 {"movement", "random"}};
        }) == "adversaries[0].start: (0, 0) is the UAV's start");
}

TEST_CASE("bad input: a reward on an exit or on the start") {
  CHECK(error_with([](Json& j) {
          j["rewards"][0]["cell"] = {4, 4};
        }) == "rewards[0].cell: (4, 4) is an exit");
  CHECK(error_with([](Json& j) {
          j["rewards"][0]["cell"] = {0, 0};
        }) == "rewards[0].cell: (0, 0) is the UAV's start");
  CHECK(error_with([](Json& j) { j["rewards"][0]["value"] = 0; }) ==
        "rewards[0].value: must be positive (got 0)");
}

TEST_CASE("bad input: a territory that is not connected") {
  CHECK(error_with([](Json& j) {
          j["adversaries"][0]["territory"] = {{"cells", {{1, 1}, {1, 2}, {3, 3}}}};
          j["adversaries"][0]["movement"] = "random";
        }) == "adversaries[0].territory: cells are not connected: (1, 1) cannot reach (3, 3)");
}

TEST_CASE("bad input: a territory holding a reward or an exit") {
  CHECK(error_with([](Json& j) {
          j["adversaries"][0]["territory"]["ring"]["width"] = 2;
          j["adversaries"][0]["territory"]["ring"]["radius"] = 0;
        }) == "adversaries[0].territory.ring.radius: must be between 1 and 128");
  CHECK(error_with([](Json& j) {
          j["adversaries"][0]["territory"] = {{"cells", {{1, 1}, {1, 2}, {2, 2}}}};
        }) == "adversaries[0].territory: (2, 2) holds a reward");
  CHECK(error_with([](Json& j) {
          j["adversaries"][0]["territory"] = {{"cells", {{3, 4}, {4, 4}}}};
          j["adversaries"][0]["start"] = {3, 4};
        }) == "adversaries[0].territory: (4, 4) is an exit");
}

TEST_CASE("bad input: an exit that cannot be reached within the step cap") {
  CHECK(error_with([](Json& j) { j["step_cap"] = 7; }) ==
        "step_cap: the exit is unreachable: collecting every reward and exiting takes at least 8 "
        "steps, the cap is 7");
  CHECK(error_with([](Json& j) { j["exits"] = Json::array(); }) ==
        "exits: must list at least one cell");
}

TEST_CASE("bad input: duplicate cells") {
  CHECK(error_with([](Json& j) {
          j["exits"] = {{4, 4}, {4, 3}, {4, 4}};
        }) == "exits[2]: (4, 4) is listed twice");
  CHECK(error_with([](Json& j) {
          j["rewards"].push_back({{"cell", {2, 2}}});
        }) == "rewards[1].cell: (2, 2) is listed twice");
  CHECK(error_with([](Json& j) {
          j["adversaries"][0]["territory"] = {{"cells", {{1, 1}, {1, 2}, {1, 1}}}};
        }) == "adversaries[0].territory: (1, 1) is listed twice");
}

TEST_CASE("bad input: clockwise on a territory that is not a simple loop") {
  CHECK(error_with([](Json& j) {
          j["adversaries"][0]["territory"] = {{"cells", {{1, 1}, {1, 2}, {1, 3}}}};
        }) ==
        "adversaries[0].movement: clockwise needs a territory that is a simple loop, but "
        "(1, 1) touches 1 other territory cells, not 2");
}

TEST_CASE("bad input: an adversary starting outside its territory") {
  CHECK(error_with([](Json& j) {
          j["adversaries"][0]["start"] = {0, 4};
        }) == "adversaries[0].start: (0, 4) is not in its territory");
}

TEST_CASE("bad input: beyond the documented limits") {
  CHECK(error_with([](Json& j) {
          j["size"] = 40;
          j["rewards"] = Json::array();
          for (int i = 0; i < 33; ++i) j["rewards"].push_back({{"cell", {10, i}}});
        }) == "rewards: at most 32 rewards are supported (got 33)");
  CHECK(error_with([](Json& j) {
          for (int i = 0; i < 16; ++i) j["adversaries"].push_back(j["adversaries"][0]);
        }) == "adversaries: at most 16 adversaries are supported (got 17)");
}

TEST_CASE("bad input: an exit that pays less than a step") {
  // Wandering would then beat leaving, and the exact model's value iteration would take as many
  // sweeps as the difference (an exit of -1,000,000: a million).
  CHECK(
      error_with([](Json& j) {
        j["scheme"] = {{"step", -1}, {"exit", -2}};
      }) ==
      "scheme.exit: must be at least scheme.step (-1) (got -2): otherwise wandering beats leaving");
  CHECK(parse_scenario([] {
          Json j = paper_5x5();
          j["scheme"] = {{"step", -5}, {"exit", -5}};
          return j.dump();
        }())
            .ok());
  // A byte-order mark before the text is ignored, as JSON allows.
  CHECK(parse_scenario("\xEF\xBB\xBF" + paper_5x5().dump()).ok());
}

TEST_CASE("bad input: a non-negative step reward") {
  CHECK(error_with([](Json& j) {
          j["scheme"] = {{"step", 0}};
        }) == "scheme.step: must be negative (got 0): otherwise endless wandering pays");
}

TEST_CASE("bad input: nesting and length beyond the input limits, refused before parsing") {
  // A value nested 150,000 deep: refused at the 65th level, in time and memory linear in the text.
  std::string bomb = R"({"name":"t","description":)";
  bomb.append(150'000, '[').append(150'000, ']').append("}");
  CHECK(error_of(bomb) ==
        "arrays and objects nested deeper than the limit of 64 levels (at byte 89)");
  // Brackets inside strings, escaped quotes among them, do not count.
  Json deep_text = paper_5x5();
  deep_text["description"] = std::string(100, '[') + "\"\\" + std::string(100, '{');
  CHECK(parse_scenario(deep_text.dump()).ok());
  const std::string nested_64 = std::string(63, '[') + std::string(63, ']');
  CHECK(check_json_limits(R"({"a":)" + nested_64 + "}").ok());
  CHECK(!check_json_limits(R"({"a":[)" + nested_64 + "]}").ok());
  CHECK(check_json_limits(std::string(kMaxInputBytes + 1, ' ')).error().message ==
        "16777217 bytes, longer than the limit of 16 MiB");
}

TEST_CASE("bad input: the size is checked before \"periphery\" and rings use it") {
  CHECK(error_with([](Json& j) {
          j["size"] = 2147483647;
          j["exits"] = "periphery";
        }) == "size: must be between 2 and 128 (got 2147483647)");
  // A ring centred off the grid reaches further off it (and near INT_MAX would overflow).
  CHECK(error_with([](Json& j) {
          j["adversaries"][0]["territory"] = {{"ring", {{"center", {2147483646, 2}}}}};
        }) == "adversaries[0].territory.ring.center: (2147483646, 2) is off the 5x5 grid");
  CHECK(error_with([](Json& j) {
          j["adversaries"][0]["territory"] = {{"ring", {{"center", {-1, 2}}}}};
        }) == "adversaries[0].territory.ring.center: (-1, 2) is off the 5x5 grid");
}

TEST_CASE("bad input: scheme and reward values beyond +-1,000,000") {
  CHECK(error_with([](Json& j) {
          j["scheme"] = {{"exit", 2147483647}};
        }) == "scheme.exit: must be between -1000000 and 1000000 (got 2147483647)");
  CHECK(error_with([](Json& j) {
          j["scheme"] = {{"capture", -1000001}};
        }) == "scheme.capture: must be between -1000000 and 1000000 (got -1000001)");
  CHECK(error_with([](Json& j) { j["rewards"][0]["value"] = 1000001; }) ==
        "rewards[0].value: must be between -1000000 and 1000000 (got 1000001)");
  CHECK(parse_scenario([] {
          Json j = paper_5x5();
          j["scheme"] = {
              {"step", -1000000}, {"reward", 1000000}, {"capture", -1000000}, {"exit", 1000000}};
          return j.dump();
        }())
            .ok());
}

TEST_CASE("generated evacuations: valid, every movement and both territory kinds, seeded") {
  for (const EvacuationShape shape : {EvacuationShape{16, 4, 1}, EvacuationShape{16, 32, 2},
                                      EvacuationShape{64, 24, 8}, EvacuationShape{128, 32, 16}}) {
    auto text = generate_evacuation(shape, 3);
    REQUIRE(text.ok());
    CHECK(*text == *generate_evacuation(shape, 3));
    CHECK(*text != *generate_evacuation(shape, 4));
    const Scenario s = casevac::testing::scenario_from(*text);
    CHECK(s.size() == shape.size);
    CHECK(s.reward_count() == shape.casualties);
    CHECK(s.adversary_count() == shape.patrols);
    const Json json = Json::parse(*text);
    int rings = 0;
    for (int k = 0; k < shape.patrols; ++k) {
      CHECK(s.patrol(k).movement() == kMovements[k % 3]);
      rings += json["adversaries"][k]["territory"].contains("ring");
    }
    CHECK(rings == (shape.patrols + 1) / 2);
  }
  CHECK(generate_evacuation({16, 8, 8}, 1).error().message ==
        "generate: 8 patrols do not fit a 16x16 grid");
  CHECK(generate_evacuation({200, 8, 1}, 1).error().message.find("generate: size") == 0);
}
