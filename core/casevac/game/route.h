// Routes through cells of the grid: from a start cell through every cell of a set, in the best
// order, to the nearest of a set of exits, ignoring the adversaries. The grid has no walls, so a
// leg is as long as the Manhattan distance between its ends.
//
//   from --> c[order[0]] --> c[order[1]] --> ... --> c[order[n-1]] --> nearest exit
//
// Up to kExactRouteCells cells every order is tried (Held-Karp's dynamic program over subsets):
// the route is the shortest, its length exact. Beyond that the order comes from a heuristic
// (nearest neighbour, then 2-opt and or-opt moves until none shortens it) and its length is an
// upper bound; `lower` is a lower bound (the minimum spanning tree of the start and the cells,
// plus the shortest last leg to an exit). Every consumer says which it needs: the scenario's
// step-cap check refuses only a cap below `lower`.
#pragma once

#include <span>
#include <vector>

#include "casevac/game/grid.h"

namespace casevac {

/// The most cells whose every order is tried: 2^16 x 16 subsets and ends, 4 MiB.
inline constexpr int kExactRouteCells = 16;

/// A route and its length.
struct Route {
  std::vector<int> order;  ///< positions in `cells`, in visiting order
  int length = 0;          ///< the order's length, to the nearest exit
  int lower = 0;           ///< no route is shorter (== length when the order is proven shortest)
  bool proven() const { return lower == length; }
};

/// The best route from `from` through every cell of `cells` to one of `exits` (non-empty); with
/// no cells, the distance to the nearest exit (0 on one).
Route best_route(const Grid& grid, int from, std::span<const int> cells,
                 std::span<const int> exits);

/// The length of the route from `from` through `visits` in that order to the nearest exit.
int route_length(const Grid& grid, int from, std::span<const int> visits,
                 std::span<const int> exits);

}  // namespace casevac
