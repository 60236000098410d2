// The walks of one planning step (internal to plan/; online.h is the public face): the
// time-expanded grid a plan walks in, the dynamic program that prices every walk, and the search
// for the cheapest simple walk. online_model.cpp builds GLPK's model from them.
//
// A walk starts on the current cell at t0 and makes one move per time step until it enters a
// destination that ends it, at the latest at the horizon's end E. Entering cell j at time t costs
// the formulation's node cost (online.h), and the DP's state is
//
//   (t, cell, came, mask)   came: the move that entered the cell (or the start), mask: the rewards
//                           the walk has collected (those the formulation tracks, see below)
//
// Forward, the DP gives the least cost of reaching a state from (t0, cur); backward, the least
// cost of going on from it to a destination; their sum bounds every walk through the state.
//   - kExpectedReturn: walks may revisit; the mask holds every uncollected reward and a walk ends
//     on an exit once the mask is full, so the DP is the model's exact optimum (came is not
//     needed: one value).
//   - kLegByLeg, kWholeRoute: plans are simple walks ((b2) / (1c)); the DP forbids only turning
//     straight back and each reward pays once (a mask of the bonus rewards, those off the
//     destination, up to kMaskedRewards of them; past that the rest count as collected for free),
//     so it is a relaxation: a lower bound. best_simple_walk searches the walks that bound leaves
//     open for the cheapest simple one (branch and bound, the DP's backward cost as its bound).
#pragma once

#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include "casevac/plan/online.h"

namespace casevac::walks {

/// The grid's directed arcs, by tail cell then action; in/out lists per cell.
struct Network {
  std::vector<int> tail;
  std::vector<int> head;
  std::vector<int> action;  ///< the move's action id
  std::vector<std::vector<int>> in;
  std::vector<std::vector<int>> out;
  int arc_count() const { return static_cast<int>(tail.size()); }
};

/// One step's planning problem: the geometry of its walks and their costs.
class Problem {
 public:
  /// The problem of the ongoing `state` under the config's formulation.
  Problem(const Scenario& scenario, const OnlineConfig& config, const TransitionEstimate& estimate,
          const State& state);

  const Grid& grid() const { return *grid_; }
  const Network& network() const { return net_; }
  OnlineFormulation formulation() const { return formulation_; }
  bool revisits() const { return formulation_ == OnlineFormulation::kExpectedReturn; }
  bool leg_by_leg() const { return formulation_ == OnlineFormulation::kLegByLeg; }
  int t0() const { return t0_; }
  int end() const { return end_; }  ///< E, the horizon's end
  int cur() const { return cur_; }
  int steps() const { return steps_; }  ///< E - t0 (0 when the horizon has run out)
  const std::vector<int>& destinations() const { return destinations_; }
  bool is_destination(int cell) const { return is_destination_[cell]; }
  int shortest_walk() const { return to_destination_[cur_]; }

  /// Whether some feasible walk can be on `cell` at time t (distance and parity from the current
  /// cell, distance to a destination by E; the current cell only at t0, unless revisits or, in
  /// kWholeRoute, it is an exit).
  bool on_walk(int cell, int t) const { return t >= t0_ && t <= end_ && walkable_[slot(cell, t)]; }
  /// Whether a walk may leave `cell` at time t: destinations end walks (kExpectedReturn: an exit
  /// ends a walk only with every reward, see terminal()).
  bool may_leave(int cell, int t) const;
  /// The arcs a walk may take during step t (from a cell it can be on and leave, to one it can be
  /// on next), by arc id.
  const std::vector<int>& walk_arcs(int t) const { return walk_arcs_[t - t0_]; }

  /// The node cost of y_cell^t (the simple-walk formulations' objective coefficient): the time
  /// term, minus the planning reward, plus phi * p; kExpectedReturn: minus the step reward plus
  /// phi * p (rewards and the exit are priced by enter()). 0 at t0.
  double cost(int cell, int t) const;
  /// Cost of y_j^t as the walk pays it: 5.4's y^E is unlinked, so arriving at E costs nothing.
  double walk_cost(int cell, int t) const {
    return leg_by_leg() && t == end_ ? 0.0 : cost(cell, t);
  }
  /// What the columns linked to nothing (5.4's y^E) contribute at best, a constant of the model.
  double unlinked_floor() const;

  /// Masks the DP tracks (2^bits).
  int masks() const { return masks_; }
  /// The mask of kExpectedReturn when every reward is collected.
  int full_mask() const { return masks_ - 1; }
  /// Entering `cell` at time t with rewards `mask`: the new mask and what the DP pays. A reward
  /// pays once; in the simple-walk relaxation the loose rewards never and every entry pays its
  /// cell's credit (their sum is taken off the bound instead, `credit_total`); kExpectedReturn pays
  /// a reward's value on its first entry and the exit's on the entry that ends the walk, the step
  /// reward otherwise.
  std::pair<int, double> enter(int cell, int t, int mask) const;
  /// Whether a walk entering `cell` with `mask` ends there.
  bool terminal(int cell, int mask) const;
  /// Whether a walk may enter `cell` with `mask` at all (kExpectedReturn: an exit before every
  /// reward only when the early-exit rule lets the game go on).
  bool may_enter(int cell, int mask) const {
    return !revisits() || !exit_blocks_ || !is_destination_[cell] || mask == full_mask();
  }
  /// kExpectedReturn: the length of the shortest route from `cell` through the rewards not in
  /// `mask` to an exit (how far a walk still has to go).
  int route_to_go(int cell, int mask) const;
  /// The mask bit of the reward on `cell`, or -1 (no reward the DP tracks).
  int reward_bit(int cell) const { return reward_bit_[cell]; }
  /// Simple-walk relaxation: what the DP overcharges for entering `cell`, credited back to the
  /// bound as `credit_total` (a walk enters a cell once): a loose reward, which the DP never pays,
  /// plus the cell's visit penalty (set_visit_penalties).
  double credit(int cell) const { return credit_[cell]; }
  double credit_total() const { return credit_total_; }
  /// Lagrangian penalties on the simple-walk rule (b2) / (1c), one per cell, each >= 0: the DP
  /// pays penalties[i] on every entry of cell i and the bound takes their total off, which keeps
  /// it a lower bound on every simple walk (one that enters each cell once) for any penalties,
  /// and raises it toward the LP relaxation's for the LP's own duals. The current cell's is 0.
  void set_visit_penalties(const std::vector<double>& penalties);

 private:
  std::size_t slot(int cell, int t) const {
    return static_cast<std::size_t>(t - t0_) * grid_->cell_count() + cell;
  }
  bool reachable(int cell, int t) const;
  void assign_masks(const Scenario& scenario, const State& state);

  const Grid* grid_;
  Network net_;
  OnlineFormulation formulation_;
  double phi_;
  int time_offset_;
  int cur_;
  int t0_;
  int end_;
  int steps_;
  RiskForecast risk_;
  int risk_steps_;  // the later steps' risk counts at later_risk_weight_
  double later_risk_weight_;
  double step_reward_ = -1;  // kExpectedReturn: the scheme's step and exit rewards
  double exit_reward_ = 0;
  bool exit_blocks_ = false;  // kExpectedReturn: an early exit ends the game
  std::vector<int> destinations_;
  std::vector<uint8_t> is_destination_;
  std::vector<int> to_destination_;  // distance to the nearest destination
  std::vector<uint8_t> walkable_;    // on_walk, by slot
  std::vector<std::vector<int>> walk_arcs_;
  std::vector<double> reward_;
  std::vector<int> reward_bit_;  // the mask bit of a reward's cell, or -1
  std::vector<int> bit_cell_;    // the cell of each mask bit
  std::vector<uint8_t> loose_reward_;
  std::vector<double> credit_;
  double credit_total_ = 0.0;
  int masks_ = 1;
};

/// A walk: the cell at t0, t0 + 1, ... up to the one that ends it, and its objective.
struct Walk {
  std::vector<int> cells;
  double objective = kInfinity;
};

/// The DP of one problem: forward and backward least costs over (t, cell, came, mask).
class Dp {
 public:
  /// The moves that can enter a state: action ids, and kStart for the current cell at t0.
  static constexpr int kStart = kActionCount;

  /// Runs the DP (times t0 .. E).
  explicit Dp(const Problem& problem);
  ~Dp();
  Dp(const Dp&) = delete;
  Dp& operator=(const Dp&) = delete;

  const Problem& problem() const { return *problem_; }
  /// The least objective of any walk (the model's objective, constants included): exact for
  /// kExpectedReturn, a lower bound for the simple-walk formulations; +infinity when no walk
  /// reaches a destination in time.
  double bound() const { return bound_; }
  /// The cheapest walk (its cells; empty when there is none) and whether it is a plan (a walk
  /// that may revisit, or a simple one without loose rewards). kExpectedReturn breaks ties between
  /// equally cheap moves toward the one that leaves the shortest route to go (then the lowest
  /// action id): of two plans that differ only in where they wait, it takes the one that waits
  /// late, nearer the patrol it waits for, where the next forecasts can still change the plan.
  const Walk& walk() const { return walk_; }
  bool walk_is_plan() const { return walk_is_plan_; }

  /// How many `came` values a state has (1 when walks may turn back).
  int came_count() const { return came_count_; }
  /// Whether arc a may follow the move `came` (no straight reversal in a simple walk).
  bool follows(int arc, int came) const;
  /// The `came` value of a state entered by arc a.
  int came_by(int arc) const { return came_count_ == 1 ? 0 : problem_->network().action[arc]; }
  /// Least cost from (t0, cur) to the state, its own cost included (+infinity: unreachable).
  double forward(int cell, int t, int came, int mask) const {
    return forward_[state(cell, t, came, mask)];
  }
  /// Least cost from the state to a destination (+infinity: none).
  double backward(int cell, int t, int came, int mask) const {
    return backward_[state(cell, t, came, mask)];
  }
  /// The least objective of a walk on `cell` at t, or along arc a during step t (from `mask` only,
  /// or from any mask when `mask` is negative).
  double through(int cell, int t) const;
  double through_arc(int arc, int t, int mask = -1) const;

 private:
  std::size_t state(int cell, int t, int came, int mask) const {
    return ((static_cast<std::size_t>(t - problem_->t0()) * cells_ + cell) * came_count_ + came) *
               problem_->masks() +
           mask;
  }
  void run_forward(std::vector<uint32_t>& from);
  void run_backward();
  void read_walk(const std::vector<uint32_t>& from);
  void read_route();
  double constant() const { return problem_->unlinked_floor() - problem_->credit_total(); }

  const Problem* problem_;
  int cells_;
  int came_count_;
  std::vector<double> forward_;
  std::vector<double> backward_;
  double bound_ = kInfinity;
  Walk walk_;
  bool walk_is_plan_ = false;
};

/// The cheapest simple walk of a simple-walk problem: the DP's own walk when it is one, else a
/// depth-first branch and bound over simple walks, cheapest extension first, cut where the walk so
/// far plus the DP's backward cost reaches the best walk found. It stops at a walk that meets the
/// DP's bound, or after `node_budget` extensions; when those found no walk at all, a last pass of
/// kFallbackBudget extensions returns the best walk it finds, unproven.
struct SimpleWalkSearch {
  std::optional<Walk> walk;  ///< the cheapest found (none: no simple walk, or none in the budget)
  bool exhaustive = false;   ///< no simple walk is cheaper (the search ran to its end)
  int64_t nodes = 0;         ///< partial walks extended
  bool fallback = false;     ///< the walk is the last pass's (kFallbackBudget), found unproven
};
SimpleWalkSearch best_simple_walk(const Dp& dp, int64_t node_budget);

/// The search again, for a simple walk cheaper than `known` (the result when none is), after
/// best_simple_walk proved none optimal: among the moves that keep a walk as cheap as the bound,
/// the one into the cell with the fewest onward moves first (Warnsdorff's rule), which finds the
/// long simple walks of the reference's 81- or 91-step horizon that the cheapest-first order
/// misses. `lower_bound` is a bound known besides the DP's (the LP relaxation's): a walk that
/// meets either is optimal and ends the search, as does `known` if it meets one already. Ties
/// of Warnsdorff's rule go to the move of highest `move_values` (by (t - t0) * arcs + arc; e.g.
/// the LP relaxation's x_a^t), when given, else stay in best_simple_walk's order. No fallback
/// pass.
SimpleWalkSearch better_simple_walk(const Dp& dp, int64_t node_budget, const Walk& known,
                                    double lower_bound = -kInfinity,
                                    const std::vector<double>* move_values = nullptr);

/// The extensions of the last pass when the search's budget (online.h, kSearchBudget) found no
/// walk. Without any incumbent GLPK
/// branched on the whole model for minutes (seeds 2030, 2038 and 2071 of the same column); with
/// this pass's walk it starts from a plan, and online.h's kNodeLimit bounds its branching.
inline constexpr int64_t kFallbackBudget = 200'000;

/// The (time, cell, came, bonus rewards) states the DP of a simple-walk model (kLegByLeg,
/// kWholeRoute) of the ongoing `state` tracks.
int64_t walk_states(const Scenario& scenario, const OnlineConfig& config, const State& state);

/// The (time, cell, collected rewards) states a kExpectedReturn model of the ongoing `state`
/// would track under `config` (at least cells x 2^rewards left, the count where that alone
/// exceeds kMaxRouteStates).
int64_t route_states(const Scenario& scenario, const OnlineConfig& config, const State& state);

/// Length of the shortest route from `from` through every reward not in `collected` to an exit
/// (best_route: exact up to kExactRouteCells rewards, else the local search's).
int full_route_length(const Scenario& scenario, int from, uint32_t collected);

}  // namespace casevac::walks
