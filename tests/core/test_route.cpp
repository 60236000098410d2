// Routes through cells (route.h): every order tried up to kExactRouteCells cells, a local search
// with a lower bound beyond; and scenarios at the largest sizes the limits allow.
#include <algorithm>
#include <numeric>

#include "casevac/game/game.h"
#include "casevac/game/route.h"
#include "support.h"

using namespace casevac;

namespace {

// `count` distinct cells of an n x n grid drawn from `rng`, none equal to `avoid`.
std::vector<int> random_cells(int n, int count, int avoid, Rng& rng) {
  std::vector<int> cells;
  while (static_cast<int>(cells.size()) < count) {
    const int cell = static_cast<int>(rng.uniform_int(static_cast<uint64_t>(n) * n));
    if (cell != avoid && std::find(cells.begin(), cells.end(), cell) == cells.end()) {
      cells.push_back(cell);
    }
  }
  return cells;
}

int brute_force_length(const Grid& grid, int from, std::vector<int> cells,
                       const std::vector<int>& exits) {
  std::sort(cells.begin(), cells.end());
  int best = std::numeric_limits<int>::max();
  do {
    best = std::min(best, route_length(grid, from, cells, exits));
  } while (std::next_permutation(cells.begin(), cells.end()));
  return best;
}

// The order's cells.
std::vector<int> visits(const Route& route, const std::vector<int>& cells) {
  std::vector<int> out;
  for (int k : route.order) out.push_back(cells[k]);
  return out;
}

bool is_permutation_of(const std::vector<int>& order, std::size_t count) {
  std::vector<int> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  std::vector<int> expected(count);
  std::iota(expected.begin(), expected.end(), 0);
  return sorted == expected;
}

}  // namespace

TEST_CASE("best_route tries every order up to kExactRouteCells cells") {
  Rng rng = Rng::stream(7, "route");
  for (int trial = 0; trial < 40; ++trial) {
    const Grid grid(9);
    const int from = 0;
    const std::vector<int> exits = random_cells(9, 1 + trial % 3, from, rng);
    const std::vector<int> cells = random_cells(9, 1 + trial % 7, from, rng);
    const Route route = best_route(grid, from, cells, exits);
    CHECK(route.proven());
    CHECK(is_permutation_of(route.order, cells.size()));
    CHECK(route.length == route_length(grid, from, visits(route, cells), exits));
    CHECK(route.length == brute_force_length(grid, from, cells, exits));
  }
  const Grid grid(5);
  const std::vector<int> exits{24};
  CHECK(best_route(grid, 24, {}, exits).length == 0);
  CHECK(best_route(grid, 0, {}, exits).length == 8);
}

TEST_CASE("beyond kExactRouteCells cells best_route gives a local optimum and a lower bound") {
  Rng rng = Rng::stream(8, "route");
  for (int count : {kExactRouteCells + 1, 24, kMaxRewards}) {
    const Grid grid(64);
    const std::vector<int> exits{63 * 64 + 63, 63 * 64};
    const std::vector<int> cells = random_cells(64, count, 0, rng);
    const Route route = best_route(grid, 0, cells, exits);
    CHECK(is_permutation_of(route.order, cells.size()));
    CHECK(route.length == route_length(grid, 0, visits(route, cells), exits));
    CHECK(route.lower <= route.length);
    CHECK(route.lower > 0);
    // No single 2-opt reversal shortens it.
    for (int i = 0; i < count; ++i) {
      for (int j = i + 1; j < count; ++j) {
        std::vector<int> reversed = visits(route, cells);
        std::reverse(reversed.begin() + i, reversed.begin() + j + 1);
        CHECK(route_length(grid, 0, reversed, exits) >= route.length);
      }
    }
  }
  // Cells on a line: the local search finds the straight route, and the bound proves it.
  const Grid grid(40);
  std::vector<int> line;
  for (int k = 0; k < 20; ++k) line.push_back(k * 2 + 1);  // row 0, every other column
  std::reverse(line.begin(), line.end());
  const Route straight = best_route(grid, 0, line, std::vector<int>{39});
  CHECK(straight.length == 39);
  CHECK(straight.proven());
}

TEST_CASE("a scenario at the limits: 128x128, 32 rewards, 16 adversaries") {
  nlohmann::json json = {
      {"name", "limits"}, {"size", kMaxSize}, {"start", {0, 0}}, {"exits", "periphery"}};
  json["rewards"] = nlohmann::json::array();
  for (int r = 0; r < kMaxRewards; ++r) json["rewards"].push_back({{"cell", {4 + 3 * r, 60}}});
  json["adversaries"] = nlohmann::json::array();
  for (int k = 0; k < kMaxAdversaries; ++k) {
    json["adversaries"].push_back({{"start", {3 + 7 * k, 99}},
                                   {"territory", {{"ring", {{"center", {4 + 7 * k, 100}}}}}},
                                   {"movement", k % 3 == 0   ? "random"
                                                : k % 3 == 1 ? "clockwise"
                                                             : "counterclockwise"}});
  }
  const Scenario s = testing::scenario_from(json.dump());
  CHECK(s.reward_count() == kMaxRewards);
  CHECK(s.adversary_count() == kMaxAdversaries);
  CHECK(s.all_rewards() == 0xffffffffu);
  // The UAV walks down column 60 collecting every reward, then out through the bottom border;
  // every adversary moves each step, the last slot too.
  Rng rng = Rng::stream(1, "adversary");
  State state = initial_state(s);
  CHECK(state.adversaries[kMaxAdversaries - 1] == s.patrol(kMaxAdversaries - 1).start());
  for (int col = 0; col < 60; ++col)
    state = step(s, default_rules(s), state, Action::kRight, rng).next;
  const int16_t last_before = state.adversaries[kMaxAdversaries - 1];
  while (state.status == Status::kOngoing) {
    state = step(s, default_rules(s), state, Action::kDown, rng).next;
  }
  CHECK(state.adversaries[kMaxAdversaries - 1] != last_before);
  CHECK(state.collected == s.all_rewards());
  CHECK(state.status == Status::kSuccess);
  CHECK(state.score == 32 * 200 + 100 - (60 + 127 - 33));  // 33 moves pay a reward or the exit
}
