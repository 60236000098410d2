// The ordered layer's order of visits: the shortest route through the uncollected casualties
// (game/route.h), kept while the UAV walks along it.
#include <algorithm>
#include <bit>

#include "casevac/game/route.h"
#include "casevac/plan/online.h"

namespace casevac {

const std::vector<int>& OnlinePlanner::visit_order(const State& state) {
  const Scenario& s = *scenario_;
  std::vector<int> kept;  // the last order without the casualties collected since
  for (int cell : order_) {
    if (!(state.collected & (1u << s.reward_at(cell)))) kept.push_back(cell);
  }
  const int left = s.reward_count() - std::popcount(state.collected);
  if (!order_.empty() && static_cast<int>(kept.size()) == left &&
      route_length(s.grid(), state.agent, kept, s.exits()) == order_length_ - 1 &&
      s.grid().distance(order_cell_, state.agent) == 1) {
    order_ = std::move(kept);  // a move along the route: every order got shorter by one at most
  } else {
    std::vector<int> cells;
    for (int r = 0; r < s.reward_count(); ++r) {
      if (!(state.collected & (1u << r))) cells.push_back(s.reward_cell(r));
    }
    const Route route = best_route(s.grid(), state.agent, cells, s.exits());
    order_.clear();
    for (int k : route.order) order_.push_back(cells[k]);
  }
  order_cell_ = state.agent;
  order_length_ = route_length(s.grid(), state.agent, order_, s.exits());
  return order_;
}

}  // namespace casevac
