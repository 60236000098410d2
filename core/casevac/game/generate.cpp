// Generated evacuations (generate.h).
#include "casevac/game/generate.h"

#include <algorithm>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <vector>

#include "casevac/game/rng.h"
#include "casevac/game/scenario.h"

namespace casevac {
namespace {

using Json = nlohmann::json;

constexpr int kApart = 6;   // Chebyshev distance between guarded casualties, at least
constexpr int kMargin = 3;  // from a guarded casualty to the border, at least
constexpr int kTries = 20'000;

Json cell_json(Cell c) {
  return Json::array({c.row, c.col});
}

// The 3x4 loop around `c` (rows c.row - 1 .. c.row + 1, columns c.col - 1 .. c.col + 2).
std::vector<Cell> loop_cells(Cell c) {
  std::vector<Cell> cells;
  for (int col = c.col - 1; col <= c.col + 2; ++col) cells.push_back({c.row - 1, col});
  cells.push_back({c.row, c.col + 2});
  for (int col = c.col + 2; col >= c.col - 1; --col) cells.push_back({c.row + 1, col});
  cells.push_back({c.row, c.col - 1});
  return cells;
}

// Patrol k around casualty `c`: its territory's JSON and its cells.
std::pair<Json, std::vector<Cell>> territory(int k, Cell c) {
  if (k % 2 == 1) {
    const std::vector<Cell> cells = loop_cells(c);
    Json list = Json::array();
    for (Cell cell : cells) list.push_back(cell_json(cell));
    return {Json{{"cells", list}}, cells};
  }
  const int width = k % 3 == 2 && k % 4 == 2 ? 2 : 1;  // a band: random movement only
  std::vector<Cell> cells;
  for (int row = c.row - width; row <= c.row + width; ++row) {
    for (int col = c.col - width; col <= c.col + width; ++col) {
      if (row != c.row || col != c.col) cells.push_back({row, col});
    }
  }
  Json ring = {{"center", cell_json(c)}};
  if (width > 1) ring["width"] = width;
  return {Json{{"ring", ring}}, cells};
}

}  // namespace

Result<std::string> generate_evacuation(const EvacuationShape& shape, uint64_t seed) {
  const int n = shape.size;
  if (n < 2 * kMargin + 2 || n > kMaxSize) {
    return invalid_input("generate: size must be between " + std::to_string(2 * kMargin + 2) +
                         " and " + std::to_string(kMaxSize) + " (got " + std::to_string(n) + ")");
  }
  if (shape.casualties < 1 || shape.casualties > kMaxRewards || shape.patrols < 0 ||
      shape.patrols > std::min(shape.casualties, kMaxAdversaries)) {
    return invalid_input("generate: 1-" + std::to_string(kMaxRewards) +
                         " casualties and at most as many patrols (at most " +
                         std::to_string(kMaxAdversaries) + ")");
  }
  Rng rng = Rng::stream(seed, "generate");
  const auto draw = [&rng](int low, int high) {  // low .. high, inclusive
    return low + static_cast<int>(rng.uniform_int(static_cast<uint64_t>(high - low + 1)));
  };
  std::vector<Cell> guarded;
  for (int tries = 0; static_cast<int>(guarded.size()) < shape.patrols; ++tries) {
    if (tries == kTries) {
      return invalid_input("generate: " + std::to_string(shape.patrols) + " patrols do not fit a " +
                           std::to_string(n) + "x" + std::to_string(n) + " grid");
    }
    const Cell c{draw(kMargin, n - 1 - kMargin), draw(kMargin, n - 1 - kMargin)};
    const bool apart = std::all_of(guarded.begin(), guarded.end(), [&](Cell g) {
      return std::max(std::abs(g.row - c.row), std::abs(g.col - c.col)) >= kApart;
    });
    if (apart) guarded.push_back(c);
  }
  Json adversaries = Json::array();
  std::vector<std::vector<Cell>> territories;
  for (int k = 0; k < shape.patrols; ++k) {
    auto [json, cells] = territory(k, guarded[k]);
    const Cell start = cells[rng.uniform_int(cells.size())];
    adversaries.push_back({{"start", cell_json(start)},
                           {"territory", json},
                           {"movement", movement_name(kMovements[k % 3])}});
    territories.push_back(std::move(cells));
  }
  std::vector<Cell> casualties = guarded;
  const auto free = [&](Cell c) {
    if (std::find(casualties.begin(), casualties.end(), c) != casualties.end()) return false;
    for (const std::vector<Cell>& t : territories) {
      if (std::find(t.begin(), t.end(), c) != t.end()) return false;
    }
    return true;
  };
  for (int tries = 0; static_cast<int>(casualties.size()) < shape.casualties; ++tries) {
    if (tries == kTries) {
      return invalid_input("generate: " + std::to_string(shape.casualties) +
                           " casualties do not fit the grid");
    }
    const Cell c{draw(1, n - 2), draw(1, n - 2)};
    if (free(c)) casualties.push_back(c);
  }
  Json rewards = Json::array();
  for (Cell c : casualties) rewards.push_back({{"cell", cell_json(c)}});
  const std::string name = "evac-" + std::to_string(n) + "-" + std::to_string(shape.casualties) +
                           "-" + std::to_string(shape.patrols) + "-" + std::to_string(seed);
  const Json scenario = {
      {"name", name},
      {"description",
       "A generated evacuation (casevac/game/generate.h): " + std::to_string(shape.casualties) +
           " casualties on a " + std::to_string(n) + "x" + std::to_string(n) + " grid, " +
           std::to_string(shape.patrols) + " of them guarded by a patrol, seed " +
           std::to_string(seed) + "."},
      {"size", n},
      {"start", cell_json({0, 0})},
      {"exits", "periphery"},
      {"rewards", rewards},
      {"adversaries", adversaries}};
  return scenario.dump();
}

}  // namespace casevac
