// The time-expanded MIP of one planning step: spec 5.4 (kLegByLeg) or (1a)-(1h) (kWholeRoute).
//
// Variables, both formulations: x_a^t for arc a = (i -> j) of the grid and t = t0 .. E-1 (move
// during step t, arriving at t+1), y_i^t for t = t0 .. E (on node i at time t); E is the
// horizon's end (the code's T). All binary. D is the set of destination cells.
//
// kLegByLeg, exactly 5.4 (D = the first uncollected reward in the scenario's order, else the
// exits; cost of y_i^t for t > t0 is (t - 1) - r_i + phi p_i^t, y^{t0} costs nothing):
//   (a)  y_cur^{t0} = 1
//   (b1) sum_i y_i^t <= 1                           t = t0 .. E-1 (every node, the exit too)
//   (b2) sum_{t=t0}^{E-1} y_i^t <= 1                every node i
//   (c)  y_i^t = sum_in x^{t-1}                     t = t0+1 .. E-1, every i (y^E is free)
//   (d)  sum_in x_i^{t-1} = sum_out x_i^t           t = t0+1 .. E-1, i not in D, not cur
//   (e)  sum_out x_cur^{t0} = 1
//   (f)  sum_t sum_{d in D} sum_in x_d^t = 1
// 5.4 leaves arcs out of cur after t0 and out of D unconstrained (no presence required), so a
// second "teleport" walk can start there late in the horizon and run out at T. It lowers the
// objective only by reaching an uncollected reward other than the destination for less than r
// in time terms: with T = 81 or 91 only when cur is next to that reward near T (T - 2 < r = 100),
// which the paper's games never come near (a test shows the case on a short horizon). The
// pruned model leaves these arcs out.
//
// kWholeRoute, (1a)-(1h) (D = the exits; cost of y_i^t for t > t0 is t - r_i + phi p_i^t):
//   start y_i^{t0} = 1 for i = cur, else 0 (as bounds)  "the agent knows its current location";
//                                                        the printed model has no start at all
//   (1b) sum_{i not in D} y_i^t <= 1                t = t0 .. E
//   (1c) sum_t y_i^t <= 1                           i not in D
//   (1d) sum_out x_i^t = y_i^t                      t = t0 .. E-1, i not in D, and cur at t0.
//                                                   Printed: x_i^{t+1} = y_i^t, which with (1e)
//                                                   makes each move take two time units.
//   (1e) sum_in x_i^t = y_i^{t+1}                   t = t0 .. E-1, every i
//   (1f) sum_t sum_{d in D} sum_in x_d^t = 1
//   No arc leaves an exit ("they no longer need to move"), except cur's at t0 (the game allows
//   no waiting). As printed, arcs out of d carry no constraint, so a plan could restart from d
//   at any time without being there. With these readings every feasible solution is a simple
//   walk from cur to an exit (an exit ends it) within the horizon.
//
// Pruning keeps y_i^t only when some walk can be on i at t: distance(cur, i) <= t - t0 with the
// same parity, distance(i, D) <= E - t, i = cur exactly at t0 (cur is never revisited, except
// an exit in kWholeRoute); x_a^t only when its tail and head can be on the walk at t and t+1
// and the tail may be left. y^E in kLegByLeg is linked to nothing: it stays, so the optimum of
// the pruned model equals the unpruned one (its best y^E are a constant).
//
// With a bound (the objective of a known plan), pruning also leaves out every y_i^t and x_a^t
// through which even the (node, time) relaxation costs more: the cheapest walks from (cur, t0)
// and on to D computed by dynamic programming over time, allowing revisits except that each
// reward pays once (a mask of the bonus rewards, i.e. those off the destination, is part of the
// relaxation's state). Every optimal solution survives, so the optimum is unchanged. When the
// relaxation's own cheapest walk is simple it is an optimal plan and gives the bound itself.
#include <algorithm>
#include <string>

#include "casevac/plan/online.h"

namespace casevac {
namespace {

// The grid's directed arcs, by tail cell then action; in/out lists per cell.
struct Network {
  std::vector<int> tail;
  std::vector<int> head;
  std::vector<int> action;  // the move's action id
  std::vector<std::vector<int>> in;
  std::vector<std::vector<int>> out;
};

Network make_network(const Grid& grid) {
  Network net;
  net.in.resize(grid.cell_count());
  net.out.resize(grid.cell_count());
  for (int i = 0; i < grid.cell_count(); ++i) {
    for (Action a : kActions) {
      const int j = grid.move(i, a);
      if (j < 0) continue;
      const int arc = static_cast<int>(net.tail.size());
      net.tail.push_back(i);
      net.head.push_back(j);
      net.action.push_back(static_cast<int>(a));
      net.out[i].push_back(arc);
      net.in[j].push_back(arc);
    }
  }
  return net;
}

// Bonus rewards the relaxation tracks exactly (2^k states per node and time).
constexpr int kMaskedRewards = 4;
// The relaxation remembers the move that entered a cell (action ids), or the start.
constexpr int kStart = kActionCount;
constexpr int kCame = kActionCount + 1;
constexpr uint32_t kNoState = 0xffffffffu;

// Length of the shortest route from `from` through every uncollected reward to an exit.
int full_route_length(const Scenario& scenario, int from, uint32_t collected) {
  const Grid& grid = scenario.grid();
  std::vector<int> cells;
  for (int r = 0; r < scenario.reward_count(); ++r) {
    if (!(collected & (1u << r))) cells.push_back(scenario.reward_cell(r));
  }
  const int n = static_cast<int>(cells.size());
  auto to_exit = [&](int cell) {
    int best = 1 << 30;
    for (int e : scenario.exits()) best = std::min(best, grid.distance(cell, e));
    return best;
  };
  if (n == 0) return to_exit(from);
  // best[mask][last]: shortest walk from `from` visiting `mask`, ending on cells[last].
  constexpr int kFar = 1 << 30;
  std::vector<int> best((static_cast<std::size_t>(1) << n) * n, kFar);
  const auto at = [n](uint32_t mask, int last) {
    return static_cast<std::size_t>(mask) * n + last;
  };
  for (int k = 0; k < n; ++k) best[at(1u << k, k)] = grid.distance(from, cells[k]);
  int shortest = kFar;
  for (uint32_t mask = 1; mask < (1u << n); ++mask) {
    for (int last = 0; last < n; ++last) {
      const int length = best[at(mask, last)];
      if (length == kFar) continue;
      if (mask == (1u << n) - 1) shortest = std::min(shortest, length + to_exit(cells[last]));
      for (int k = 0; k < n; ++k) {
        if (mask & (1u << k)) continue;
        int& next = best[at(mask | (1u << k), k)];
        next = std::min(next, length + grid.distance(cells[last], cells[k]));
      }
    }
  }
  return shortest;
}

std::vector<int> destinations_of(const Scenario& scenario, const OnlineConfig& config,
                                 const State& state) {
  if (config.formulation == OnlineFormulation::kLegByLeg) {
    for (int r = 0; r < scenario.reward_count(); ++r) {
      if (!(state.collected & (1u << r))) return {scenario.reward_cell(r)};
    }
  }
  return scenario.exits();
}

std::string cell_name(const Grid& grid, int cell) {
  const Cell c = grid.cell(cell);
  return std::to_string(c.row) + "_" + std::to_string(c.col);
}

// Builds one model: the columns (with pruning) and then the rows of its formulation.
class Builder {
 public:
  Builder(const Scenario& scenario, const OnlineConfig& config, const TransitionEstimate& estimate,
          const State& state, const ModelOptions& options)
      : config_(config),
        grid_(scenario.grid()),
        net_(make_network(scenario.grid())),
        leg_by_leg_(config.formulation == OnlineFormulation::kLegByLeg),
        with_names_(options.with_names),
        cur_(state.agent),
        t0_(state.t) {
    model_.t0 = t0_;
    model_.destinations = destinations_of(scenario, config, state);
    end_ = config.horizon_rule == HorizonRule::kAbsolute
               ? config.horizon
               : t0_ + full_route_length(scenario, cur_, state.collected) + config.horizon;
    model_.horizon_end = end_;
    is_destination_.assign(grid_.cell_count(), false);
    to_destination_.assign(grid_.cell_count(), 1 << 30);
    for (int d : model_.destinations) {
      is_destination_[d] = true;
      for (int i = 0; i < grid_.cell_count(); ++i) {
        to_destination_[i] = std::min(to_destination_[i], grid_.distance(i, d));
      }
    }
    model_.shortest_walk = to_destination_[cur_];
    latest_ = end_;
    if (config.prune && options.max_detour) {
      latest_ = std::min(end_, t0_ + model_.shortest_walk + std::max(*options.max_detour, 0));
    }
    model_.latest_arrival = latest_;
    bound_ = options.bound;
    by_relaxation_ = options.bound_by_relaxation;
    reward_.assign(grid_.cell_count(), 0.0);
    for (int r = 0; r < scenario.reward_count(); ++r) {
      if (state.collected & (1u << r)) continue;
      reward_[scenario.reward_cell(r)] = config.planning_reward.value_or(scenario.reward_value(r));
    }
    steps_ = std::max(end_ - t0_, 0);
    risk_ = forecast_risk(scenario, estimate, state.adversaries, steps_);
    walkable_.assign(static_cast<std::size_t>(steps_ + 1) * grid_.cell_count(), 0);
    for (int t = t0_; t <= end_; ++t) {
      for (int i = 0; i < grid_.cell_count(); ++i) walkable_[slot(i, t)] = reachable(i, t);
    }
    const int arcs = static_cast<int>(net_.tail.size());
    walk_arcs_.assign(static_cast<std::size_t>(steps_), {});
    for (int t = t0_; t < latest_; ++t) {
      for (int a = 0; a < arcs; ++a) {
        const int i = net_.tail[a];
        if (on_walk(i, t) && may_leave(i, t) && on_walk(net_.head[a], t + 1)) {
          walk_arcs_[t - t0_].push_back(a);
        }
      }
    }
  }

  OnlineModel build() {
    if (config_.prune) mark_kept();
    add_columns();
    if (leg_by_leg_) {
      add_leg_rows();
    } else {
      add_route_rows();
    }
    for (Action a : kActions) {
      const int j = grid_.move(cur_, a);
      if (j < 0 || steps_ == 0) continue;
      for (int arc : net_.out[cur_]) {
        if (net_.head[arc] == j) model_.first_move[static_cast<int>(a)] = x(arc, t0_);
      }
    }
    return std::move(model_);
  }

 private:
  int y(int cell, int t) const {
    if (t < t0_ || t > end_) return -1;
    return y_[static_cast<std::size_t>(t - t0_) * grid_.cell_count() + cell];
  }
  int x(int arc, int t) const {
    if (t < t0_ || t >= end_) return -1;
    return x_[static_cast<std::size_t>(t - t0_) * net_.tail.size() + arc];
  }

  // Whether some feasible walk can be on `cell` at time t (computed once: on_walk).
  bool reachable(int cell, int t) const {
    const int from_start = grid_.distance(cur_, cell);
    if (from_start > t - t0_ || (t - t0_ - from_start) % 2 != 0) return false;
    if (to_destination_[cell] > latest_ - t) return false;
    if (t == t0_) return cell == cur_;
    return cell != cur_ || (!leg_by_leg_ && is_destination_[cur_]);
  }
  bool on_walk(int cell, int t) const { return t >= t0_ && t <= end_ && walkable_[slot(cell, t)]; }

  // Whether the walk may leave `cell` at time t (destinations end it).
  bool may_leave(int cell, int t) const {
    if (leg_by_leg_) return !is_destination_[cell];
    return !is_destination_[cell] || (cell == cur_ && t == t0_);
  }

  double cost(int cell, int t) const {
    if (t == t0_) return 0.0;
    const double p = risk_[static_cast<std::size_t>(t - t0_ - 1) * grid_.cell_count() + cell];
    return (t - config_.time_offset) - reward_[cell] + config_.phi * p;
  }

  std::size_t slot(int cell, int t) const {
    return static_cast<std::size_t>(t - t0_) * grid_.cell_count() + cell;
  }

  // Cost of y_j^t as the walk pays it: 5.4's y^T is unlinked, so arriving at T costs nothing.
  double walk_cost(int cell, int t) const { return leg_by_leg_ && t == end_ ? 0.0 : cost(cell, t); }

  // The arcs a walk may take during step t (from a cell it can be on and leave, to one it can
  // be on next), by arc id.
  const std::vector<int>& walk_arcs(int t) const { return walk_arcs_[t - t0_]; }

  // The relaxation's state: (cell, time, the move that entered the cell or kStart, which bonus
  // rewards were collected).
  std::size_t state(int cell, int t, int came, int mask) const {
    return (slot(cell, t) * kCame + came) * masks_ + mask;
  }
  // Whether arc a may follow the move `came`: no immediate reversal (a walk never revisits).
  bool follows(int arc, int came) const {
    return came == kStart || net_.action[arc] != (came + 2) % kActionCount;
  }

  // Entering `cell` at time t having collected `mask`: the new mask and the relaxation's cost. A
  // bonus reward pays once; the loose ones never (their sum is taken off the bound instead).
  std::pair<int, double> enter(int cell, int t, int mask) const {
    const double c = walk_cost(cell, t);
    const int bit = bonus_bit_[cell];
    if (bit >= 0 && !(mask & (1 << bit))) return {mask | (1 << bit), c};
    if (bit >= 0 || loose_reward_[cell]) return {mask, c + reward_[cell]};
    return {mask, c};
  }

  // The (node, time) relaxation: walks that may revisit cells, though never by turning straight
  // back, and each reward pays at most once (the bonus rewards, i.e. those off the destination,
  // are tracked in a mask; past kMaskedRewards of them the rest count as collected for free).
  // forward_ is the least cost of reaching a state from (cur, t0), its cost included; backward_
  // of going on from it to a destination. Their sum bounds every walk through the state.
  void relax() {
    const int cells = grid_.cell_count();
    bonus_bit_.assign(cells, -1);
    loose_reward_.assign(cells, false);
    int masked = 0;
    for (int i = 0; i < cells; ++i) {
      if (reward_[i] <= 0.0 || is_destination_[i]) continue;
      if (masked < kMaskedRewards) {
        bonus_bit_[i] = masked++;
      } else {
        loose_reward_[i] = true;
        loose_total_ += reward_[i];
      }
    }
    masks_ = 1 << masked;
    // Times t0 .. latest only (the states of later times are never used).
    const std::size_t states =
        static_cast<std::size_t>(std::max(latest_ - t0_ + 1, 0)) * cells * kCame * masks_;
    forward_.assign(states, kInfinity);
    backward_.assign(states, kInfinity);
    std::vector<uint32_t>& from = scratch_.from;  // predecessor state on the cheapest walk
    CASEVAC_ASSERT(states < kNoState);
    from.assign(states, kNoState);
    if (end_ < t0_) return;
    forward_[state(cur_, t0_, kStart, 0)] = 0.0;
    for (int t = t0_; t < latest_; ++t) {
      for (int a : walk_arcs(t)) {
        for (int came = 0; came < kCame; ++came) {
          if (!follows(a, came)) continue;
          for (int mask = 0; mask < masks_; ++mask) {
            const std::size_t here = state(net_.tail[a], t, came, mask);
            if (forward_[here] == kInfinity) continue;
            const auto [next_mask, c] = enter(net_.head[a], t + 1, mask);
            const std::size_t next = state(net_.head[a], t + 1, net_.action[a], next_mask);
            if (forward_[here] + c < forward_[next]) {
              forward_[next] = forward_[here] + c;
              from[next] = static_cast<uint32_t>(here);
            }
          }
        }
      }
    }
    for (int t = latest_; t >= t0_; --t) {
      for (int i = 0; i < cells; ++i) {  // a walk may end on a destination it need not leave
        if (!on_walk(i, t) || may_leave(i, t) || !is_destination_[i]) continue;
        for (int k = 0; k < kCame * masks_; ++k) backward_[state(i, t, 0, 0) + k] = 0.0;
      }
      if (t == latest_) continue;
      for (int a : walk_arcs(t)) {
        for (int came = 0; came < kCame; ++came) {
          if (!follows(a, came)) continue;
          for (int mask = 0; mask < masks_; ++mask) {
            const auto [next_mask, c] = enter(net_.head[a], t + 1, mask);
            const double after = backward_[state(net_.head[a], t + 1, net_.action[a], next_mask)];
            double& here = backward_[state(net_.tail[a], t, came, mask)];
            here = std::min(here, c + after);
          }
        }
      }
    }
    // The cheapest relaxed walk ends at its first destination; it is a plan if it is simple.
    std::size_t best = states;
    for (int t = t0_ + 1; t <= latest_; ++t) {
      for (int d : model_.destinations) {
        for (int came = 0; came < kCame; ++came) {
          for (int mask = 0; mask < masks_; ++mask) {
            const std::size_t k = state(d, t, came, mask);
            if (forward_[k] < (best == states ? kInfinity : forward_[best])) best = k;
          }
        }
      }
    }
    if (best == states) return;  // no walk: infeasible
    model_.relaxation_bound = forward_[best] - loose_total_ + unlinked_floor();
    std::vector<bool> seen(cells, false);
    bool simple = true;
    for (std::size_t k = best; k != kNoState; k = from[k]) {
      const int cell = static_cast<int>(k / masks_ / kCame % cells);
      simple = simple && !seen[cell];
      seen[cell] = true;
    }
    model_.relaxed_walk_is_plan = simple && loose_total_ == 0.0;
  }

  // The least the relaxation pays through `cell` at t, or through arc a at t.
  double through(int cell, int t) const {
    double best = kInfinity;
    for (int came = 0; came < kCame; ++came) {
      for (int mask = 0; mask < masks_; ++mask) {
        const std::size_t k = state(cell, t, came, mask);
        best = std::min(best, forward_[k] + backward_[k]);
      }
    }
    return best - loose_total_;
  }
  double through_arc(int arc, int t) const {
    double best = kInfinity;
    for (int came = 0; came < kCame; ++came) {
      if (!follows(arc, came)) continue;
      for (int mask = 0; mask < masks_; ++mask) {
        const double before = forward_[state(net_.tail[arc], t, came, mask)];
        if (before == kInfinity) continue;
        const auto [next_mask, c] = enter(net_.head[arc], t + 1, mask);
        best = std::min(
            best,
            before + c + backward_[state(net_.head[arc], t + 1, net_.action[arc], next_mask)]);
      }
    }
    return best - loose_total_;
  }

  // What the columns linked to nothing (5.4's y^T) contribute at best.
  double unlinked_floor() const {
    double total = 0.0;
    if (leg_by_leg_ && end_ > t0_) {
      for (int i = 0; i < grid_.cell_count(); ++i) total += std::min(0.0, cost(i, end_));
    }
    return total;
  }

  // keep_y_ / keep_x_: on some feasible walk, and (with a bound) on one that may cost no more.
  void mark_kept() {
    const int cells = grid_.cell_count();
    const int arcs = static_cast<int>(net_.tail.size());
    relax();
    std::optional<double> bound = bound_;
    if (by_relaxation_ || (model_.relaxed_walk_is_plan && config_.prune_by_bound)) {
      bound = std::min(bound.value_or(kInfinity), model_.relaxation_bound);
    }
    model_.bound = bound;
    const double limit =
        bound ? *bound - unlinked_floor() + 1e-7 * std::max(1.0, std::abs(*bound)) : kInfinity;
    keep_y_.assign(static_cast<std::size_t>(steps_ + 1) * cells, false);
    keep_x_.assign(static_cast<std::size_t>(steps_) * arcs, false);
    for (int t = t0_; t <= std::min(end_, latest_); ++t) {
      for (int i = 0; i < cells; ++i) {
        keep_y_[slot(i, t)] = on_walk(i, t) && through(i, t) <= limit;
      }
    }
    for (int t = t0_; t < latest_; ++t) {
      for (int a : walk_arcs(t)) {
        keep_x_[static_cast<std::size_t>(t - t0_) * arcs + a] = through_arc(a, t) <= limit;
      }
    }
  }

  void add_columns() {
    const int cells = grid_.cell_count();
    const int arcs = static_cast<int>(net_.tail.size());
    const bool prune = config_.prune;
    y_.assign(static_cast<std::size_t>(steps_ + 1) * cells, -1);
    x_.assign(static_cast<std::size_t>(steps_) * arcs, -1);
    if (end_ < t0_) return;
    for (int t = t0_; t <= end_; ++t) {
      for (int i = 0; i < cells; ++i) {
        const bool unlinked = leg_by_leg_ && t == end_;  // 5.4: y^T is tied to nothing
        if (prune && !unlinked && !keep_y_[slot(i, t)]) continue;
        const int column = model_.mip.add_binary(cost(i, t));
        y_[static_cast<std::size_t>(t - t0_) * cells + i] = column;
        if (!leg_by_leg_ && t == t0_) {  // the start, as bounds
          model_.mip.column_lower[column] = model_.mip.column_upper[column] = i == cur_ ? 1 : 0;
        }
        if (with_names_)
          model_.mip.column_names.push_back("y_" + cell_name(grid_, i) + "_t" + std::to_string(t));
      }
    }
    for (int t = t0_; t < end_; ++t) {
      for (int a = 0; a < arcs; ++a) {
        const int i = net_.tail[a];
        const int j = net_.head[a];
        if (!leg_by_leg_ && !may_leave(i, t)) continue;  // an exit ends the route
        if (prune && !keep_x_[static_cast<std::size_t>(t - t0_) * arcs + a]) continue;
        const int column = model_.mip.add_binary(0.0);
        x_[static_cast<std::size_t>(t - t0_) * arcs + a] = column;
        model_.arcs.push_back({column, t, i, j});
        if (with_names_) {
          model_.mip.column_names.push_back("x_" + cell_name(grid_, i) + "_" + cell_name(grid_, j) +
                                            "_t" + std::to_string(t));
        }
      }
    }
  }

  void entry(int column, double value) {
    if (column >= 0) model_.mip.add_entry(column, value);
  }
  void arrivals(int cell, int t, double value) {
    for (int arc : net_.in[cell]) entry(x(arc, t), value);
  }
  void departures(int cell, int t, double value) {
    for (int arc : net_.out[cell]) entry(x(arc, t), value);
  }
  // Appends the row of the entries added since the last one; a row left empty by pruning is
  // dropped when 0 satisfies it (an empty row that 0 violates keeps the model infeasible).
  void row(double lower, double upper, const std::string& name) {
    if (model_.mip.open_entries() == 0 && lower <= 0.0 && 0.0 <= upper) return;
    model_.mip.close_row(lower, upper);
    if (with_names_) model_.mip.row_names.push_back(name);
  }
  std::string named(const char* prefix, int cell, int t) const {
    if (!with_names_) return {};
    std::string name = prefix;
    if (cell >= 0) name.append("_").append(cell_name(grid_, cell));
    if (t >= 0) name.append("_t").append(std::to_string(t));
    return name;
  }

  void add_leg_rows() {
    const int cells = grid_.cell_count();
    entry(y(cur_, t0_), 1.0);
    row(1.0, 1.0, "a");
    for (int t = t0_; t < end_; ++t) {
      for (int i = 0; i < cells; ++i) entry(y(i, t), 1.0);
      row(-kInfinity, 1.0, named("b1", -1, t));
    }
    for (int i = 0; i < cells; ++i) {
      for (int t = t0_; t < end_; ++t) entry(y(i, t), 1.0);
      row(-kInfinity, 1.0, named("b2", i, -1));
    }
    for (int t = t0_ + 1; t < end_; ++t) {
      for (int i = 0; i < cells; ++i) {
        entry(y(i, t), 1.0);
        arrivals(i, t - 1, -1.0);
        row(0.0, 0.0, named("c", i, t));
      }
    }
    for (int t = t0_ + 1; t < end_; ++t) {
      for (int i = 0; i < cells; ++i) {
        if (is_destination_[i] || i == cur_) continue;
        arrivals(i, t - 1, 1.0);
        departures(i, t, -1.0);
        row(0.0, 0.0, named("d", i, t));
      }
    }
    departures(cur_, t0_, 1.0);
    row(1.0, 1.0, "e");
    add_reach_destination_row();
  }

  void add_route_rows() {
    const int cells = grid_.cell_count();
    for (int t = t0_; t <= end_; ++t) {
      for (int i = 0; i < cells; ++i) {
        if (!is_destination_[i]) entry(y(i, t), 1.0);
      }
      row(-kInfinity, 1.0, named("p1b", -1, t));
    }
    for (int i = 0; i < cells; ++i) {
      if (is_destination_[i]) continue;
      for (int t = t0_; t <= end_; ++t) entry(y(i, t), 1.0);
      row(-kInfinity, 1.0, named("p1c", i, -1));
    }
    for (int t = t0_; t < end_; ++t) {
      for (int i = 0; i < cells; ++i) {
        if (is_destination_[i] && !(i == cur_ && t == t0_)) continue;
        departures(i, t, 1.0);
        entry(y(i, t), -1.0);
        row(0.0, 0.0, named("p1d", i, t));
      }
    }
    for (int t = t0_; t < end_; ++t) {
      for (int i = 0; i < cells; ++i) {
        arrivals(i, t, 1.0);
        entry(y(i, t + 1), -1.0);
        row(0.0, 0.0, named("p1e", i, t));
      }
    }
    add_reach_destination_row();
  }

  void add_reach_destination_row() {  // (f) / (1f)
    for (int t = t0_; t < end_; ++t) {
      for (int d : model_.destinations) arrivals(d, t, 1.0);
    }
    row(1.0, 1.0, leg_by_leg_ ? "f" : "p1f");
  }

  const OnlineConfig& config_;
  const Grid& grid_;
  const Network net_;
  const bool leg_by_leg_;
  const bool with_names_;
  const int cur_;
  const int t0_;
  int end_ = 0;
  int latest_ = 0;
  int steps_ = 0;
  std::vector<bool> is_destination_;
  std::vector<int> to_destination_;  // distance to the nearest destination
  std::vector<uint8_t> walkable_;    // on_walk, by slot
  std::vector<std::vector<int>> walk_arcs_;
  std::vector<double> reward_;
  std::vector<double> risk_;
  std::optional<double> bound_;
  bool by_relaxation_ = false;
  std::vector<int> bonus_bit_;      // mask bit of a bonus reward's cell, or -1
  std::vector<bool> loose_reward_;  // bonus rewards past kMaskedRewards
  double loose_total_ = 0.0;
  int masks_ = 1;
  // The relaxation's tables live in per-thread scratch buffers: they are rebuilt for every model
  // (several per step), and reusing their memory saves the allocator's page faults.
  struct Scratch {
    std::vector<double> forward;
    std::vector<double> backward;
    std::vector<uint32_t> from;
  };
  static Scratch& scratch() {
    thread_local Scratch buffers;
    return buffers;
  }
  Scratch& scratch_ = scratch();
  std::vector<double>& forward_ = scratch_.forward;
  std::vector<double>& backward_ = scratch_.backward;
  std::vector<bool> keep_y_;
  std::vector<bool> keep_x_;
  std::vector<int> y_;  // column of y_i^t, or -1
  std::vector<int> x_;  // column of x_a^t, or -1
  OnlineModel model_;
};

}  // namespace

OnlineModel build_online_model(const Scenario& scenario, const OnlineConfig& config,
                               const TransitionEstimate& estimate, const State& state,
                               const ModelOptions& options) {
  CASEVAC_ASSERT(state.status == Status::kOngoing);
  return Builder(scenario, config, estimate, state, options).build();
}

}  // namespace casevac
