// The time-expanded MIP of one planning step: spec 5.4 (kLegByLeg), (1a)-(1h) (kWholeRoute) or
// the improved profile's shortest path over (time, cell, collected rewards) (kExpectedReturn).
//
// Variables of the simple-walk formulations: x_a^t for arc a = (i -> j) of the grid and t = t0 ..
// E-1 (move during step t, arriving at t+1), y_i^t for t = t0 .. E (on node i at time t); E is the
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
// kExpectedReturn (D = the exits): one binary x_{(i,m)(j,m')}^t per move from cell i holding the
// rewards m to cell j at time t+1, m' = m plus j's reward if j holds an uncollected one; its cost
// is what entering j pays in the game, negated (minus the step reward, or the reward's value, or
// the exit's when j is an exit and m' holds every reward), plus phi p_j^{t+1}.
//   (start) sum_out x_{(cur,m0)}^{t0} = 1
//   (flow)  sum_in x_{(i,m)}^{t-1} = sum_out x_{(i,m)}^t   every (i, m, t > t0) but the ends: an
//                                                          exit with every reward
//   An exit before every reward is an ordinary step when the early-exit rule lets the game go
//   on (the profile's), else it is left out. The constraint matrix is a network's, so the LP
//   relaxation is integral: GLPK's root LP proves the optimum.
//
// Pruning keeps y_i^t only when some walk can be on i at t (online_walks.h, Problem::on_walk),
// x_a^t only when its tail and head can be on the walk at t and t+1 and the tail may be left;
// kExpectedReturn keeps the moves of states the DP reaches from the current state and can leave
// for an exit with every reward. y^E in kLegByLeg is linked to nothing: it stays, so the optimum of
// the pruned model equals the unpruned one (its best y^E are a constant).
//
// With a bound (the objective of a known plan: the DP's, or ModelOptions::bound), pruning also
// leaves out every y_i^t and x_a^t through which even the DP costs more (Dp::through). Every
// optimal solution survives, so the optimum is unchanged.
#include <algorithm>
#include <cmath>
#include <string>

#include "casevac/plan/online.h"
#include "casevac/plan/online_walks.h"

namespace casevac {
namespace {

using walks::Dp;
using walks::Network;
using walks::Problem;

std::string cell_name(const Grid& grid, int cell) {
  const Cell c = grid.cell(cell);
  return std::to_string(c.row) + "_" + std::to_string(c.col);
}

// Builds one model: the DP and its plan (with pruning), the columns and the rows of the
// formulation, and the DP's plan as column values.
class Builder {
 public:
  Builder(const Problem& problem, const OnlineConfig& config, const ModelOptions& options)
      : p_(problem),
        config_(config),
        options_(options),
        grid_(problem.grid()),
        net_(problem.network()),
        cells_(grid_.cell_count()),
        arcs_(net_.arc_count()),
        layers_(problem.revisits() ? problem.masks() : 1) {
    model_.t0 = p_.t0();
    model_.horizon_end = p_.end();
    model_.destinations = p_.destinations();
    model_.shortest_walk = p_.shortest_walk();
  }

  OnlineModel build() {
    if (config_.prune) plan_by_dp();
    assemble();
    if (config_.prune && config_.prune_by_bound && config_.search.second > 0 && !p_.revisits() &&
        walk_ && !model_.incumbent_optimal) {
      search_again();  // only a seeded GLPK uses its plan (online.cpp)
    }
    if (walk_) set_incumbent(*walk_);
    return std::move(model_);
  }

 private:
  // The columns and rows (from scratch: a model may be assembled twice).
  void assemble() {
    model_.mip = MipModel{};
    model_.arcs.clear();
    model_.first_move.fill(-1);
    visit_rows_.assign(cells_, -1);
    if (p_.revisits()) {
      add_route_state_columns();
      add_route_state_rows();
    } else {
      if (config_.prune) mark_kept();
      add_columns();
      if (p_.leg_by_leg()) {
        add_leg_rows();
      } else {
        add_route_rows();
      }
    }
    for (int arc : net_.out[p_.cur()]) {
      const int column = x(arc, p_.t0(), 0);
      if (column >= 0) model_.first_move[net_.action[arc]] = column;
    }
  }

  // After a search that proved no plan: the search again under the DP with the LP relaxation's
  // visit penalties, by Warnsdorff's rule, twice (ties to the move the LP uses most, then in the
  // first search's order: each finds plans the other misses); the model is pruned again against
  // a better plan.
  void search_again() {
    const std::optional<LpGuide> lp = penalize_by_lp();
    if (!lp) return;
    bool better = improve(lp->objective, &lp->moves);
    if (!model_.incumbent_optimal) better = improve(lp->objective, nullptr) || better;
    if (better) assemble();
  }

  // What the LP relaxation tells the second search: its optimum, a lower bound, and the value of
  // each x_a^t, by (t - t0) * arcs + a.
  struct LpGuide {
    double objective;
    std::vector<double> moves;
  };

  // The LP relaxation of the model as assembled: its duals on the simple-walk rows ((b2) /
  // (1c)) become the DP's visit penalties, a Lagrangian bound as high as the LP's for these duals
  // (online_walks.h, Problem::set_visit_penalties). None when the LP has no optimum.
  std::optional<LpGuide> penalize_by_lp() {
    const LpSolution lp = solve_relaxation(model_.mip);
    model_.lp_seconds = lp.seconds;
    if (lp.status != SolveStatus::kOptimal) return std::nullopt;
    model_.second_search = true;
    std::vector<double> penalties(cells_, 0.0);
    for (int i = 0; i < cells_; ++i) {
      if (visit_rows_[i] >= 0) penalties[i] = std::max(0.0, -lp.row_duals[visit_rows_[i]]);
    }
    penalized_.emplace(p_);
    penalized_->set_visit_penalties(penalties);
    dp_.reset();
    dp_.emplace(*penalized_);
    LpGuide guide{lp.objective, std::vector<double>(static_cast<std::size_t>(p_.steps()) * arcs_)};
    for (const OnlineModel::ArcColumn& arc : model_.arcs) {
      guide.moves[static_cast<std::size_t>(arc.t - p_.t0()) * arcs_ + arc_of(arc.from, arc.to)] =
          lp.values[arc.column];
    }
    model_.relaxation_bound = std::max({model_.relaxation_bound, dp_->bound(), lp.objective});
    return guide;
  }

  // better_simple_walk under the penalized DP from the plan so far, done at a walk that meets
  // `lower_bound`; true when it found a cheaper one (then the new limit to prune against).
  bool improve(double lower_bound, const std::vector<double>* move_values) {
    const walks::SimpleWalkSearch search =
        walks::better_simple_walk(*dp_, config_.search.second, *walk_, lower_bound, move_values);
    model_.search_nodes += search.nodes;
    model_.incumbent_optimal = search.exhaustive;
    if (!(search.walk->objective < walk_->objective)) return false;
    walk_ = search.walk;
    set_limit(walk_->objective);
    return true;
  }

  // The DP, its best plan (the simple-walk search's, for the simple-walk formulations) and the
  // objective to prune against.
  void plan_by_dp() {
    dp_.emplace(p_);
    model_.relaxation_bound = dp_->bound();
    if (p_.revisits()) {
      if (dp_->bound() < kInfinity) walk_ = dp_->walk();
      model_.incumbent_optimal = true;
    } else {
      const walks::SimpleWalkSearch search = walks::best_simple_walk(*dp_, config_.search.first);
      walk_ = search.walk;
      model_.incumbent_optimal = search.exhaustive;
      model_.search_nodes = search.nodes;
      model_.fallback_walk = search.fallback;
    }
    set_limit(walk_ ? walk_->objective : kInfinity);
    if (walk_ && walk_->objective > limit_) walk_.reset();  // a lower bound cuts the DP's plan out
    model_.incumbent_optimal = model_.incumbent_optimal && walk_;
  }

  // The objective to prune against: options_.bound, or the plan's when lower (with
  // prune_by_bound).
  void set_limit(double plan_objective) {
    std::optional<double> bound = options_.bound;
    if (config_.prune_by_bound && plan_objective < kInfinity) {
      bound = std::min(bound.value_or(kInfinity), plan_objective);
    }
    model_.bound = bound;
    limit_ = bound ? *bound + 1e-7 * std::max(1.0, std::abs(*bound)) : kInfinity;
  }

  int y(int cell, int t) const {
    if (t < p_.t0() || t > p_.end()) return -1;
    return y_[static_cast<std::size_t>(t - p_.t0()) * cells_ + cell];
  }
  // Column of the move along `arc` during step t (from rewards `mask` in kExpectedReturn).
  int x(int arc, int t, int mask) const {
    if (t < p_.t0() || t >= p_.end()) return -1;
    return x_[x_slot(arc, t, mask)];
  }
  std::size_t x_slot(int arc, int t, int mask) const {
    return (static_cast<std::size_t>(t - p_.t0()) * arcs_ + arc) * layers_ + mask;
  }
  std::size_t slot(int cell, int t) const {
    return static_cast<std::size_t>(t - p_.t0()) * cells_ + cell;
  }

  // Whether a column through which the DP's cheapest walk costs `least` stays: some walk uses
  // it, and (with a bound) one that may cost no more than the bound.
  bool kept(double least) const { return least < kInfinity && least <= limit_; }

  // keep_y_ / keep_x_: on some feasible walk, and (with a bound) on one that may cost no more.
  void mark_kept() {
    keep_y_.assign(static_cast<std::size_t>(p_.steps() + 1) * cells_, false);
    keep_x_.assign(static_cast<std::size_t>(p_.steps()) * arcs_, false);
    for (int t = p_.t0(); t <= p_.end(); ++t) {
      for (int i = 0; i < cells_; ++i) {
        keep_y_[slot(i, t)] = p_.on_walk(i, t) && kept(dp_->through(i, t));
      }
    }
    for (int t = p_.t0(); t < p_.end(); ++t) {
      for (int a : p_.walk_arcs(t)) {
        keep_x_[static_cast<std::size_t>(t - p_.t0()) * arcs_ + a] = kept(dp_->through_arc(a, t));
      }
    }
  }

  void name_column(const std::string& name) {
    if (options_.with_names) model_.mip.column_names.push_back(name);
  }
  int add_arc_column(double cost, int arc, int t, int mask) {
    const int column = model_.mip.add_binary(cost);
    x_[x_slot(arc, t, mask)] = column;
    model_.arcs.push_back({column, t, net_.tail[arc], net_.head[arc]});
    return column;
  }

  void add_columns() {
    const bool prune = config_.prune;
    const bool leg_by_leg = p_.leg_by_leg();
    y_.assign(static_cast<std::size_t>(p_.steps() + 1) * cells_, -1);
    x_.assign(static_cast<std::size_t>(p_.steps()) * arcs_, -1);
    if (p_.end() < p_.t0()) return;
    for (int t = p_.t0(); t <= p_.end(); ++t) {
      for (int i = 0; i < cells_; ++i) {
        const bool unlinked = leg_by_leg && t == p_.end();  // 5.4: y^T is tied to nothing
        if (prune && !unlinked && !keep_y_[slot(i, t)]) continue;
        const int column = model_.mip.add_binary(p_.cost(i, t));
        y_[slot(i, t)] = column;
        if (!leg_by_leg && t == p_.t0()) {  // the start, as bounds
          model_.mip.column_lower[column] = model_.mip.column_upper[column] = i == p_.cur() ? 1 : 0;
        }
        name_column("y_" + cell_name(grid_, i) + "_t" + std::to_string(t));
      }
    }
    for (int t = p_.t0(); t < p_.end(); ++t) {
      for (int a = 0; a < arcs_; ++a) {
        const int i = net_.tail[a];
        const int j = net_.head[a];
        if (!leg_by_leg && !p_.may_leave(i, t)) continue;  // an exit ends the route
        if (prune && !keep_x_[static_cast<std::size_t>(t - p_.t0()) * arcs_ + a]) continue;
        add_arc_column(0.0, a, t, 0);
        name_column("x_" + cell_name(grid_, i) + "_" + cell_name(grid_, j) + "_t" +
                    std::to_string(t));
      }
    }
  }

  // kExpectedReturn: a column per move between (time, cell, rewards) states; with pruning, only
  // the moves the DP can use (and, with a bound, those through which it costs no more).
  void add_route_state_columns() {
    x_.assign(static_cast<std::size_t>(p_.steps()) * arcs_ * layers_, -1);
    for (int t = p_.t0(); t < p_.end(); ++t) {
      for (int a = 0; a < arcs_; ++a) {
        const int from = net_.tail[a];
        if (t == p_.t0() && from != p_.cur()) continue;
        for (int mask = 0; mask < (t == p_.t0() ? 1 : layers_); ++mask) {
          if (t > p_.t0() && p_.terminal(from, mask))
            continue;  // an exit with every reward ends it
          const auto [next_mask, cost] = p_.enter(net_.head[a], t + 1, mask);
          if (!p_.may_enter(net_.head[a], next_mask)) continue;
          if (config_.prune && !kept(dp_->through_arc(a, t, mask))) continue;
          add_arc_column(cost, a, t, mask);
          name_column("x_" + cell_name(grid_, from) + "_" + cell_name(grid_, net_.head[a]) + "_t" +
                      std::to_string(t) + "_m" + std::to_string(mask));
        }
      }
    }
  }

  // kExpectedReturn: the start's move and flow conservation at every state but the ends.
  void add_route_state_rows() {
    for (int arc : net_.out[p_.cur()]) entry(x(arc, p_.t0(), 0), 1.0);
    row(1.0, 1.0, "start");
    for (int t = p_.t0() + 1; t <= p_.end(); ++t) {
      for (int i = 0; i < cells_; ++i) {
        for (int mask = 0; mask < layers_; ++mask) {
          if (p_.terminal(i, mask)) continue;
          // Entering i sets its reward's bit: the moves in come from `mask`, or from it without
          // that bit; none come into a state of i without it.
          const int bit = p_.reward_bit(i);
          const bool has_bit = bit >= 0 && (mask & (1 << bit));
          for (int arc : net_.in[i]) {
            if (bit < 0 || has_bit) entry(x(arc, t - 1, mask), 1.0);
            if (has_bit) entry(x(arc, t - 1, mask & ~(1 << bit)), 1.0);
          }
          if (t < p_.end()) {
            for (int arc : net_.out[i]) entry(x(arc, t, mask), -1.0);
          }
          row(0.0, 0.0,
              named("flow", i, t) + (options_.with_names ? "_m" + std::to_string(mask) : ""));
        }
      }
    }
  }

  void entry(int column, double value) {
    if (column >= 0) model_.mip.add_entry(column, value);
  }
  void arrivals(int cell, int t, double value) {
    for (int arc : net_.in[cell]) entry(x(arc, t, 0), value);
  }
  void departures(int cell, int t, double value) {
    for (int arc : net_.out[cell]) entry(x(arc, t, 0), value);
  }
  // Appends the row of the entries added since the last one and returns its index; a row left
  // empty by pruning is dropped (-1) when 0 satisfies it (an empty row that 0 violates keeps the
  // model infeasible).
  int row(double lower, double upper, const std::string& name) {
    if (model_.mip.open_entries() == 0 && lower <= 0.0 && 0.0 <= upper) return -1;
    const int index = model_.mip.close_row(lower, upper);
    if (options_.with_names) model_.mip.row_names.push_back(name);
    return index;
  }
  std::string named(const char* prefix, int cell, int t) const {
    if (!options_.with_names) return {};
    std::string name = prefix;
    if (cell >= 0) name.append("_").append(cell_name(grid_, cell));
    if (t >= 0) name.append("_t").append(std::to_string(t));
    return name;
  }

  void add_leg_rows() {
    const int t0 = p_.t0();
    const int end = p_.end();
    entry(y(p_.cur(), t0), 1.0);
    row(1.0, 1.0, "a");
    for (int t = t0; t < end; ++t) {
      for (int i = 0; i < cells_; ++i) entry(y(i, t), 1.0);
      row(-kInfinity, 1.0, named("b1", -1, t));
    }
    for (int i = 0; i < cells_; ++i) {
      for (int t = t0; t < end; ++t) entry(y(i, t), 1.0);
      visit_rows_[i] = row(-kInfinity, 1.0, named("b2", i, -1));
    }
    for (int t = t0 + 1; t < end; ++t) {
      for (int i = 0; i < cells_; ++i) {
        entry(y(i, t), 1.0);
        arrivals(i, t - 1, -1.0);
        row(0.0, 0.0, named("c", i, t));
      }
    }
    for (int t = t0 + 1; t < end; ++t) {
      for (int i = 0; i < cells_; ++i) {
        if (p_.is_destination(i) || i == p_.cur()) continue;
        arrivals(i, t - 1, 1.0);
        departures(i, t, -1.0);
        row(0.0, 0.0, named("d", i, t));
      }
    }
    departures(p_.cur(), t0, 1.0);
    row(1.0, 1.0, "e");
    add_reach_destination_row();
  }

  void add_route_rows() {
    const int t0 = p_.t0();
    const int end = p_.end();
    for (int t = t0; t <= end; ++t) {
      for (int i = 0; i < cells_; ++i) {
        if (!p_.is_destination(i)) entry(y(i, t), 1.0);
      }
      row(-kInfinity, 1.0, named("p1b", -1, t));
    }
    for (int i = 0; i < cells_; ++i) {
      if (p_.is_destination(i)) continue;
      for (int t = t0; t <= end; ++t) entry(y(i, t), 1.0);
      visit_rows_[i] = row(-kInfinity, 1.0, named("p1c", i, -1));
    }
    for (int t = t0; t < end; ++t) {
      for (int i = 0; i < cells_; ++i) {
        if (p_.is_destination(i) && !(i == p_.cur() && t == t0)) continue;
        departures(i, t, 1.0);
        entry(y(i, t), -1.0);
        row(0.0, 0.0, named("p1d", i, t));
      }
    }
    for (int t = t0; t < end; ++t) {
      for (int i = 0; i < cells_; ++i) {
        arrivals(i, t, 1.0);
        entry(y(i, t + 1), -1.0);
        row(0.0, 0.0, named("p1e", i, t));
      }
    }
    add_reach_destination_row();
  }

  void add_reach_destination_row() {  // (f) / (1f)
    for (int t = p_.t0(); t < p_.end(); ++t) {
      for (int d : model_.destinations) arrivals(d, t, 1.0);
    }
    row(1.0, 1.0, p_.leg_by_leg() ? "f" : "p1f");
  }

  // The arc from `from` to `to` (neighbours).
  int arc_of(int from, int to) const {
    for (int arc : net_.out[from]) {
      if (net_.head[arc] == to) return arc;
    }
    CASEVAC_ASSERT(false);
    return -1;
  }
  // The column of the move from `from` to `to` during step t (with `mask`), or -1.
  int move_column(int from, int to, int t, int mask) const { return x(arc_of(from, to), t, mask); }

  // The walk as column values: its moves, its presence (the simple-walk formulations; the
  // unlinked y^E at their best), checked against the walk's objective.
  void set_incumbent(const walks::Walk& walk) {
    std::vector<double> values(model_.mip.column_count(), 0.0);
    int mask = 0;
    bool complete = true;
    for (std::size_t k = 0; k < walk.cells.size(); ++k) {
      const int t = p_.t0() + static_cast<int>(k);
      if (!p_.revisits() && (t < p_.end() || !p_.leg_by_leg())) {
        const int column = y(walk.cells[k], t);
        complete = complete && column >= 0;
        if (column >= 0) values[column] = 1.0;
      }
      if (k + 1 == walk.cells.size()) break;
      const int column = move_column(walk.cells[k], walk.cells[k + 1], t, layers_ > 1 ? mask : 0);
      complete = complete && column >= 0;
      if (column >= 0) values[column] = 1.0;
      mask = p_.enter(walk.cells[k + 1], t + 1, mask).first;
    }
    if (p_.leg_by_leg()) {
      for (int i = 0; i < cells_; ++i) {
        const int column = y(i, p_.end());
        if (column >= 0 && p_.cost(i, p_.end()) < 0.0) values[column] = 1.0;
      }
    }
    CASEVAC_ASSERT(complete);  // the bound keeps the plan it comes from
    double objective = model_.mip.objective_offset;
    for (int c = 0; c < model_.mip.column_count(); ++c)
      objective += model_.mip.objective[c] * values[c];
    CASEVAC_ASSERT(std::abs(objective - walk.objective) <=
                   1e-6 * std::max(1.0, std::abs(objective)));
    model_.incumbent = std::move(values);
    model_.incumbent_objective = objective;
  }

  const Problem& p_;
  const OnlineConfig& config_;
  const ModelOptions& options_;
  const Grid& grid_;
  const Network& net_;
  const int cells_;
  const int arcs_;
  const int layers_;                  // masks per state in the columns (kExpectedReturn), else 1
  std::optional<Problem> penalized_;  // the problem with the LP's visit penalties
  std::optional<Dp> dp_;
  std::optional<walks::Walk> walk_;
  double limit_ = kInfinity;
  std::vector<bool> keep_y_;
  std::vector<bool> keep_x_;
  std::vector<int> visit_rows_;  // the simple-walk row ((b2) / (1c)) of each cell, or -1
  std::vector<int> y_;           // column of y_i^t, or -1
  std::vector<int> x_;           // column of x_a^t (per mask in kExpectedReturn), or -1
  OnlineModel model_;
};

}  // namespace

OnlineModel build_online_model(const Scenario& scenario, const OnlineConfig& config,
                               const TransitionEstimate& estimate, const State& state,
                               const ModelOptions& options) {
  CASEVAC_ASSERT(state.status == Status::kOngoing);
  const walks::Problem problem(scenario, config, estimate, state);
  return Builder(problem, config, options).build();
}

}  // namespace casevac
