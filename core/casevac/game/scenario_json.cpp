// Scenario files: JSON <-> ScenarioSpec. Syntax, field names and types are checked here; the
// meaning (cells on the grid, connected territories...) is checked by make_scenario.
//
// nlohmann-json is used without exceptions: parse errors come back from parse_strict_json, and
// every value's type is checked before it is read.
#include <initializer_list>
#include <limits>
#include <set>
#include <tuple>

#include <nlohmann/json.hpp>

#include "casevac/game/scenario.h"
#include "casevac/game/strict_json.h"

namespace casevac {
namespace {

using Json = nlohmann::json;

Error read_error(const std::string& path, const std::string& problem) {
  return invalid_input((path.empty() ? std::string("scenario") : path) + ": " + problem);
}

Error wrong_type(const std::string& path, std::string_view expected, const Json& value) {
  return read_error(
      path, "must be " + std::string(expected) + " (got " + std::string(value.type_name()) + ")");
}

// Checks that `value` is an object holding only `allowed` keys and every `required` one.
Result<Ok> check_object(const Json& value, const std::string& path,
                        std::initializer_list<std::string_view> allowed,
                        std::initializer_list<std::string_view> required) {
  if (!value.is_object()) return wrong_type(path, "an object", value);
  for (const auto& item : value.items()) {
    bool known = false;
    for (std::string_view key : allowed) known = known || key == item.key();
    if (!known) return read_error(json_member(path, item.key()), "unknown field");
  }
  for (std::string_view key : required) {
    if (!value.contains(key)) return read_error(json_member(path, key), "missing field");
  }
  return Ok{};
}

Result<int> read_int(const Json& value, const std::string& path) {
  if (!value.is_number_integer()) return wrong_type(path, "an integer", value);
  if (value.is_number_unsigned() &&
      value.get<uint64_t>() > uint64_t{std::numeric_limits<int>::max()}) {
    return read_error(path, "is out of range");
  }
  const auto wide = value.get<int64_t>();
  if (wide < std::numeric_limits<int>::min() || wide > std::numeric_limits<int>::max()) {
    return read_error(path, "is out of range");
  }
  return static_cast<int>(wide);
}

Result<std::string> read_string(const Json& value, const std::string& path) {
  if (!value.is_string()) return wrong_type(path, "a string", value);
  return value.get<std::string>();
}

Result<Cell> read_cell(const Json& value, const std::string& path) {
  if (!value.is_array() || value.size() != 2) {
    return read_error(path, "must be a cell [row, col]");
  }
  CASEVAC_TRY(const int row, read_int(value[0], json_element(path, 0)));
  CASEVAC_TRY(const int col, read_int(value[1], json_element(path, 1)));
  return Cell{row, col};
}

Result<std::vector<Cell>> read_cells(const Json& value, const std::string& path) {
  if (!value.is_array()) return wrong_type(path, "an array of cells", value);
  std::vector<Cell> cells;
  for (std::size_t i = 0; i < value.size(); ++i) {
    CASEVAC_TRY(const Cell cell, read_cell(value[i], json_element(path, i)));
    cells.push_back(cell);
  }
  return cells;
}

// Every cell of the grid's border, row-major.
std::vector<Cell> periphery(int size) {
  std::vector<Cell> cells;
  for (int row = 0; row < size; ++row) {
    for (int col = 0; col < size; ++col) {
      if (row == 0 || col == 0 || row == size - 1 || col == size - 1) cells.push_back({row, col});
    }
  }
  return cells;
}

Result<std::vector<Cell>> read_exits(const Json& value, const std::string& path, int size) {
  if (value.is_string()) {
    if (value.get<std::string>() == "periphery") return periphery(size);
    return read_error(path, "must be an array of cells or \"periphery\"");
  }
  return read_cells(value, path);
}

// The cells whose Chebyshev distance from `center` is radius .. radius + width - 1, row-major.
std::vector<Cell> ring_cells(Cell center, int radius, int width) {
  std::vector<Cell> cells;
  const int outer = radius + width - 1;
  for (int row = center.row - outer; row <= center.row + outer; ++row) {
    for (int col = center.col - outer; col <= center.col + outer; ++col) {
      const int distance = std::max(std::abs(row - center.row), std::abs(col - center.col));
      if (distance >= radius) cells.push_back({row, col});
    }
  }
  return cells;
}

// {"ring": {"center": [r, c], "radius": R, "width": W}}: the cells whose Chebyshev distance
// from the center is R .. R + W - 1 (R and W default to 1: the 8 cells around the center). A
// ring centred off the grid reaches further off it, so its center must be on the grid.
Result<std::vector<Cell>> read_ring(const Json& value, const std::string& path, int size) {
  CASEVAC_CHECK_OK(check_object(value, path, {"center", "radius", "width"}, {"center"}));
  CASEVAC_TRY(const Cell center, read_cell(value["center"], json_member(path, "center")));
  if (!Grid(size).contains(center)) {
    return read_error(json_member(path, "center"), to_string(center) + " is off the " +
                                                       std::to_string(size) + "x" +
                                                       std::to_string(size) + " grid");
  }
  int radius = 1;
  int width = 1;
  if (value.contains("radius")) {
    CASEVAC_TRY(radius, read_int(value["radius"], json_member(path, "radius")));
    if (radius < 1 || radius > kMaxSize) {
      return read_error(json_member(path, "radius"),
                        "must be between 1 and " + std::to_string(kMaxSize));
    }
  }
  if (value.contains("width")) {
    CASEVAC_TRY(width, read_int(value["width"], json_member(path, "width")));
    if (width < 1 || width > kMaxSize) {
      return read_error(json_member(path, "width"),
                        "must be between 1 and " + std::to_string(kMaxSize));
    }
  }
  return ring_cells(center, radius, width);
}

Result<std::vector<Cell>> read_territory(const Json& value, const std::string& path, int size) {
  CASEVAC_CHECK_OK(check_object(value, path, {"cells", "ring"}, {}));
  if (value.contains("cells") == value.contains("ring")) {
    return read_error(path, "must have exactly one of \"cells\" or \"ring\"");
  }
  if (value.contains("cells")) return read_cells(value["cells"], json_member(path, "cells"));
  return read_ring(value["ring"], json_member(path, "ring"), size);
}

Result<AdversarySpec> read_adversary(const Json& value, const std::string& path, int size) {
  CASEVAC_CHECK_OK(check_object(value, path, {"start", "territory", "movement"},
                                {"start", "territory", "movement"}));
  AdversarySpec adversary;
  CASEVAC_TRY(adversary.start, read_cell(value["start"], json_member(path, "start")));
  CASEVAC_TRY(adversary.territory,
              read_territory(value["territory"], json_member(path, "territory"), size));
  CASEVAC_TRY(const std::string movement,
              read_string(value["movement"], json_member(path, "movement")));
  const auto parsed = parse_movement(movement);
  if (!parsed) {
    return read_error(
        json_member(path, "movement"),
        "must be \"clockwise\", \"counterclockwise\" or \"random\" (got \"" + movement + "\")");
  }
  adversary.movement = *parsed;
  return adversary;
}

Result<RewardScheme> read_scheme(const Json& value, const std::string& path) {
  CASEVAC_CHECK_OK(check_object(value, path, {"step", "reward", "capture", "exit"}, {}));
  RewardScheme scheme;
  const std::pair<std::string_view, int*> fields[] = {{"step", &scheme.step},
                                                      {"reward", &scheme.reward},
                                                      {"capture", &scheme.capture},
                                                      {"exit", &scheme.exit}};
  for (const auto& [key, target] : fields) {
    if (value.contains(key)) {
      CASEVAC_TRY(*target, read_int(value[std::string(key)], json_member(path, key)));
    }
  }
  return scheme;
}

Result<std::vector<RewardSpec>> read_rewards(const Json& value, const std::string& path,
                                             int default_value) {
  if (!value.is_array()) return wrong_type(path, "an array", value);
  std::vector<RewardSpec> rewards;
  for (std::size_t i = 0; i < value.size(); ++i) {
    const std::string item = json_element(path, i);
    CASEVAC_CHECK_OK(check_object(value[i], item, {"cell", "value"}, {"cell"}));
    RewardSpec reward{.cell = {}, .value = default_value};
    CASEVAC_TRY(reward.cell, read_cell(value[i]["cell"], json_member(item, "cell")));
    if (value[i].contains("value")) {
      CASEVAC_TRY(reward.value, read_int(value[i]["value"], json_member(item, "value")));
    }
    rewards.push_back(reward);
  }
  return rewards;
}

Json cell_json(Cell cell) {
  return Json::array({cell.row, cell.col});
}

Json cells_json(const std::vector<Cell>& cells) {
  Json array = Json::array();
  for (Cell cell : cells) array.push_back(cell_json(cell));
  return array;
}

std::set<std::pair<int, int>> cell_set(const std::vector<Cell>& cells) {
  std::set<std::pair<int, int>> set;
  for (Cell cell : cells) set.emplace(cell.row, cell.col);
  return set;
}

// A territory as the compact form writes it: {"ring": ...} when its cells are exactly a ring's,
// each once (radius and width left out where they are 1), else {"cells": ...}.
Json compact_territory(const std::vector<Cell>& cells) {
  const Json listed = {{"cells", cells_json(cells)}};
  const auto set = cell_set(cells);
  if (cells.empty() || set.size() != cells.size()) return listed;
  const int top = set.begin()->first, bottom = set.rbegin()->first;
  int left = cells[0].col, right = left;
  for (Cell c : cells) left = std::min(left, c.col), right = std::max(right, c.col);
  const int outer = (bottom - top) / 2;
  if (bottom - top != right - left || (bottom - top) % 2 != 0) return listed;
  const Cell center{top + outer, left + outer};
  int radius = outer;
  for (Cell c : cells)
    radius = std::min(radius, std::max(std::abs(c.row - center.row), std::abs(c.col - center.col)));
  const int width = outer - radius + 1;
  if (radius < 1 || cell_set(ring_cells(center, radius, width)) != set) return listed;
  Json ring = {{"center", cell_json(center)}};
  if (radius != 1) ring["radius"] = radius;
  if (width != 1) ring["width"] = width;
  return {{"ring", ring}};
}

bool is_periphery(const std::vector<Cell>& exits, int size) {
  const std::vector<Cell> border = periphery(size);
  return exits.size() == border.size() && cell_set(exits) == cell_set(border);
}

// The spec as scenario-file JSON: every field, territories as explicit cells; or `compact`, the
// shortest form parse_scenario_spec reads back the same (defaults left out, rings and the
// periphery by name), for share links.
Json spec_json(const ScenarioSpec& spec, bool compact) {
  Json root;
  root["name"] = spec.name;
  if (!spec.description.empty()) root["description"] = spec.description;
  root["size"] = spec.size;
  root["start"] = cell_json(spec.start);
  root["exits"] =
      compact && is_periphery(spec.exits, spec.size) ? Json("periphery") : cells_json(spec.exits);
  root["rewards"] = Json::array();
  for (const RewardSpec& reward : spec.rewards) {
    Json item = {{"cell", cell_json(reward.cell)}};
    if (!compact || reward.value != spec.scheme.reward) item["value"] = reward.value;
    root["rewards"].push_back(item);
  }
  root["adversaries"] = Json::array();
  for (const AdversarySpec& adversary : spec.adversaries) {
    root["adversaries"].push_back(
        {{"start", cell_json(adversary.start)},
         {"territory", compact ? compact_territory(adversary.territory)
                               : Json{{"cells", cells_json(adversary.territory)}}},
         {"movement", std::string(movement_name(adversary.movement))}});
  }
  const RewardScheme defaults;
  const std::tuple<const char*, int, int> scheme[] = {
      {"step", spec.scheme.step, defaults.step},
      {"reward", spec.scheme.reward, defaults.reward},
      {"capture", spec.scheme.capture, defaults.capture},
      {"exit", spec.scheme.exit, defaults.exit}};
  root["scheme"] = Json::object();
  for (const auto& [key, value, fallback] : scheme) {
    if (!compact || value != fallback) root["scheme"][key] = value;
  }
  if (compact && root["scheme"].empty()) root.erase("scheme");
  if (!compact || spec.step_cap)
    root["step_cap"] = spec.step_cap ? Json(*spec.step_cap) : Json(nullptr);
  return root;
}

}  // namespace

Result<ScenarioSpec> parse_scenario_spec(std::string_view text) {
  if (const auto nul = text.find('\0'); nul != std::string_view::npos) {
    return invalid_input("scenario: holds a NUL byte (at byte " + std::to_string(nul) +
                         "): not a text file");
  }
  CASEVAC_TRY(StrictJson parsed, parse_strict_json(text));
  if (!parsed.duplicates.empty()) return invalid_input(parsed.duplicates.front());
  const Json& root = parsed.value;
  CASEVAC_CHECK_OK(check_object(root, "",
                                {"name", "description", "size", "start", "exits", "rewards",
                                 "adversaries", "scheme", "step_cap"},
                                {"name", "size", "start", "exits", "rewards", "adversaries"}));
  ScenarioSpec spec;
  CASEVAC_TRY(spec.name, read_string(root["name"], "name"));
  if (root.contains("description")) {
    CASEVAC_TRY(spec.description, read_string(root["description"], "description"));
  }
  CASEVAC_TRY(spec.size, read_int(root["size"], "size"));
  CASEVAC_CHECK_OK(check_grid_size(spec.size));  // before "periphery" and rings use it
  CASEVAC_TRY(spec.start, read_cell(root["start"], "start"));
  if (root.contains("scheme")) {
    CASEVAC_TRY(spec.scheme, read_scheme(root["scheme"], "scheme"));
  }
  CASEVAC_TRY(spec.exits, read_exits(root["exits"], "exits", spec.size));
  CASEVAC_TRY(spec.rewards, read_rewards(root["rewards"], "rewards", spec.scheme.reward));
  const Json& adversaries = root["adversaries"];
  if (!adversaries.is_array()) return wrong_type("adversaries", "an array", adversaries);
  for (std::size_t i = 0; i < adversaries.size(); ++i) {
    CASEVAC_TRY(AdversarySpec adversary,
                read_adversary(adversaries[i], json_element("adversaries", i), spec.size));
    spec.adversaries.push_back(std::move(adversary));
  }
  if (root.contains("step_cap") && !root["step_cap"].is_null()) {
    CASEVAC_TRY(spec.step_cap, read_int(root["step_cap"], "step_cap"));
  }
  return spec;
}

std::string scenario_to_json(const ScenarioSpec& spec) {
  return spec_json(spec, false).dump(2) + "\n";
}

std::string scenario_to_compact_json(const ScenarioSpec& spec) {
  return spec_json(spec, true).dump();
}

}  // namespace casevac
