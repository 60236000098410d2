// Routes through cells: Held-Karp up to kExactRouteCells, a local search beyond (route.h).
#include "casevac/game/route.h"

#include <algorithm>
#include <cstdint>
#include <limits>

namespace casevac {
namespace {

constexpr int kFar = std::numeric_limits<int>::max() / 4;

int to_exit(const Grid& grid, int cell, std::span<const int> exits) {
  int best = kFar;
  for (int e : exits) best = std::min(best, grid.distance(cell, e));
  return best;
}

// Every order: best[mask * n + last] is the shortest walk from `from` through the cells of
// `mask` ending on cells[last]; the order is read back along the best predecessors.
Route exact_route(const Grid& grid, int from, std::span<const int> cells,
                  std::span<const int> exits) {
  const int n = static_cast<int>(cells.size());
  const uint32_t full = (uint32_t{1} << n) - 1;
  const auto at = [n](uint32_t mask, int last) {
    return static_cast<std::size_t>(mask) * n + last;
  };
  std::vector<int> best(at(full, n - 1) + 1, kFar);
  for (int k = 0; k < n; ++k) best[at(1u << k, k)] = grid.distance(from, cells[k]);
  for (uint32_t mask = 1; mask < full; ++mask) {
    for (int last = 0; last < n; ++last) {
      const int length = best[at(mask, last)];
      if (length == kFar) continue;
      for (int k = 0; k < n; ++k) {
        if (mask & (1u << k)) continue;
        int& next = best[at(mask | (1u << k), k)];
        next = std::min(next, length + grid.distance(cells[last], cells[k]));
      }
    }
  }
  Route route;
  route.length = kFar;
  int last = 0;
  for (int k = 0; k < n; ++k) {
    const int length = best[at(full, k)] + to_exit(grid, cells[k], exits);
    if (length < route.length) {
      route.length = length;
      last = k;
    }
  }
  route.lower = route.length;
  uint32_t mask = full;
  route.order.push_back(last);
  while (mask != (1u << last)) {  // the predecessor that gives best[mask][last]
    const uint32_t before = mask & ~(1u << last);
    for (int k = 0; k < n; ++k) {
      if ((before & (1u << k)) &&
          best[at(before, k)] + grid.distance(cells[k], cells[last]) == best[at(mask, last)]) {
        mask = before;
        last = k;
        break;
      }
    }
    route.order.push_back(last);
  }
  std::reverse(route.order.begin(), route.order.end());
  return route;
}

// A route is a spanning tree of the start and the cells plus a last leg to an exit.
int lower_bound(const Grid& grid, int from, std::span<const int> cells,
                std::span<const int> exits) {
  std::vector<int> points{from};
  points.insert(points.end(), cells.begin(), cells.end());
  std::vector<int> link(points.size(), kFar);
  std::vector<bool> in_tree(points.size(), false);
  link[0] = 0;
  int tree = 0;
  for (std::size_t added = 0; added < points.size(); ++added) {  // Prim
    std::size_t next = 0;
    int nearest = kFar;
    for (std::size_t p = 0; p < points.size(); ++p) {
      if (!in_tree[p] && link[p] < nearest) {
        nearest = link[p];
        next = p;
      }
    }
    in_tree[next] = true;
    tree += nearest;
    for (std::size_t p = 0; p < points.size(); ++p) {
      if (!in_tree[p]) link[p] = std::min(link[p], grid.distance(points[next], points[p]));
    }
  }
  int last_leg = kFar;
  for (int cell : cells) last_leg = std::min(last_leg, to_exit(grid, cell, exits));
  return tree + last_leg;
}

// Nearest neighbour from the start (ties to the lower position), then first-improvement 2-opt
// (reversing a stretch) and or-opt (moving a stretch of 1-3 cells, either way round) until no
// move shortens the route.
Route local_search_route(const Grid& grid, int from, std::span<const int> cells,
                         std::span<const int> exits) {
  const int n = static_cast<int>(cells.size());
  std::vector<int> visits;  // cells in visiting order
  std::vector<bool> used(n, false);
  int at = from;
  for (int step = 0; step < n; ++step) {
    int chosen = -1;
    for (int k = 0; k < n; ++k) {
      if (!used[k] &&
          (chosen < 0 || grid.distance(at, cells[k]) < grid.distance(at, cells[chosen]))) {
        chosen = k;
      }
    }
    used[chosen] = true;
    visits.push_back(cells[chosen]);
    at = cells[chosen];
  }
  int length = route_length(grid, from, visits, exits);
  const auto try_move = [&](std::vector<int>& trial) {
    const int shorter = route_length(grid, from, trial, exits);
    if (shorter >= length) return false;
    visits.swap(trial);
    length = shorter;
    return true;
  };
  std::vector<int> trial;
  for (bool improved = true; improved;) {
    improved = false;
    for (int i = 0; i < n && !improved; ++i) {
      for (int j = i + 1; j < n && !improved; ++j) {
        trial = visits;
        std::reverse(trial.begin() + i, trial.begin() + j + 1);
        improved = try_move(trial);
      }
    }
    for (int span = 1; span <= 3 && !improved; ++span) {
      for (int i = 0; i + span <= n && !improved; ++i) {
        for (int to = 0; to + span <= n && !improved; ++to) {
          for (int reversed = 0; reversed < 2 && !improved && to != i; ++reversed) {
            trial = visits;
            std::vector<int> stretch(trial.begin() + i, trial.begin() + i + span);
            if (reversed) std::reverse(stretch.begin(), stretch.end());
            trial.erase(trial.begin() + i, trial.begin() + i + span);
            trial.insert(trial.begin() + to, stretch.begin(), stretch.end());
            improved = try_move(trial);
          }
        }
      }
    }
  }
  Route route;
  for (int cell : visits) {
    route.order.push_back(
        static_cast<int>(std::find(cells.begin(), cells.end(), cell) - cells.begin()));
  }
  route.length = length;
  route.lower = std::min(length, lower_bound(grid, from, cells, exits));
  return route;
}

}  // namespace

int route_length(const Grid& grid, int from, std::span<const int> visits,
                 std::span<const int> exits) {
  int length = 0;
  int at = from;
  for (int cell : visits) {
    length += grid.distance(at, cell);
    at = cell;
  }
  return length + to_exit(grid, at, exits);
}

Route best_route(const Grid& grid, int from, std::span<const int> cells,
                 std::span<const int> exits) {
  if (cells.empty()) {
    Route route;
    route.length = route.lower = to_exit(grid, from, exits);
    return route;
  }
  if (static_cast<int>(cells.size()) <= kExactRouteCells)
    return exact_route(grid, from, cells, exits);
  return local_search_route(grid, from, cells, exits);
}

}  // namespace casevac
