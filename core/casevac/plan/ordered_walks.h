// The ordered layer of the improved planner (internal to plan/; online.h is the public face): a
// walk that visits the remaining casualties in a given order, planned over (time, cell, stage)
// against the forecast, with no sets of collected casualties. Stage s means the first s
// casualties of the order are collected; the walk's stage-s target is order[s].
//
//   cur --stage 0--> order[0] --stage 1--> order[1] ... --stage R--> an exit     (the whole route)
//   cur --stage 0--> order[0] ... --stage L-1--> order[L-1], then the rest at its route length
//
// Each move costs what the kExpectedReturn formulation charges (online.h: minus the game's
// reward of the move plus phi times the forecast risk), so for a given order the DP is that
// formulation's exact optimum among the walks that keep to the order; an uncollected casualty
// out of turn is not entered. When the whole route's states exceed the budget, only its first
// L stages are planned in time (a receding horizon: L >= 1), and entering order[L - 1] ends
// the walk at the cost of the rest of the route walked without risk (its route length).
//
// A (cell, stage) state exists at the times a walk can be there: from the shortest way there
// through the earlier stages, by steps of two (the grid is bipartite), until the slack is used
// up, the slack being how many moves a plan may spend beyond the shortest route on waits and
// detours. The states are kept per stage in the box around the stage's two ends widened by half
// the slack (a detour leaves the box by at most that much).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "casevac/plan/online.h"

namespace casevac::ordered {

/// One step's ordered problem: its states, moves and costs.
class Problem {
 public:
  /// The walk from the ongoing `state` through `order` (cells of the uncollected casualties, each
  /// once) with `slack` moves to spare; as many stages as `state_budget` states allow, at least
  /// one.
  Problem(const Scenario& scenario, const OnlineConfig& config, const TransitionEstimate& estimate,
          const State& state, const std::vector<int>& order, int slack, int64_t state_budget);

  const Grid& grid() const { return *grid_; }
  int t0() const { return t0_; }
  int end() const { return end_; }  ///< the last time a planned walk may end
  int cur() const { return cur_; }
  /// Stages planned: L of the order's R casualties, and whether the walk goes on to an exit.
  int planned() const { return planned_; }
  bool whole() const { return whole_; }
  ~Problem();
  Problem(const Problem&) = delete;
  Problem& operator=(const Problem&) = delete;

  int state_count() const { return static_cast<int>(t_.cell.size()); }
  int start() const { return start_; }  ///< the state (cur, stage 0, t0)
  int cell(int state) const { return t_.cell[state]; }
  int stage(int state) const { return t_.stage[state]; }
  int time(int state) const { return t_.time[state]; }
  /// The states at time t, t0 <= t <= end().
  std::span<const int> at_time(int t) const {
    return {t_.by_time.data() + t_.time_first[t - t0_],
            t_.by_time.data() + t_.time_first[t - t0_ + 1]};
  }
  /// Fewest moves from the state's cell to the end of the planned walk (its last target, or an
  /// exit), through the stage's remaining targets.
  int to_go(int state) const { return t_.to_go[state]; }

  /// The move by `action` out of a state: kNoMove when the walk may not take it, kEnds when it
  /// ends the walk (its cost then includes the rest of the route beyond the planned stages),
  /// else the state it enters.
  static constexpr int kNoMove = -2;
  static constexpr int kEnds = -1;
  int next(int state, Action action) const { return t_.next[slot(state, action)]; }
  double cost(int state, Action action) const { return t_.cost[slot(state, action)]; }

  /// The planned route's length (moves from cur to the end of the planned walk, Manhattan) and
  /// the rest's (from the last planned target through the others to an exit).
  int planned_length() const { return planned_length_; }
  int rest_length() const { return rest_length_; }

 private:
  struct Box {  // rows x cols cells from (row0, col0)
    int row0 = 0, col0 = 0, rows = 0, cols = 0;
  };
  struct Region {     // one stage's states
    int target = -1;  // the casualty this stage walks to (-1: an exit)
    Box box;
    std::vector<int> first;     // per box cell: its first state (-1: none)
    std::vector<int> earliest;  // per box cell: the time of its first state
    std::vector<int> latest;    // per box cell: the time of its last state
  };
  static std::size_t slot(int state, Action action) {
    return static_cast<std::size_t>(state) * kActionCount + static_cast<int>(action);
  }
  int state_at(int cell, int stage, int t) const;
  void add_moves();
  void sort_by_time();
  void add_stage(int stage, int from, int target, int before, int after, int slack);
  int64_t stage_states(int from, int target, int slack) const;
  Box stage_box(int from, int target, int slack) const;
  template <class Visit>
  void for_each_region_cell(const Box& box, int from, int target, int slack, Visit&& visit) const;
  double risk_cost(int cell, int t) const;

  const Scenario* scenario_;
  const Grid* grid_;
  int t0_;
  int cur_;
  int end_ = 0;
  int planned_ = 0;
  bool whole_ = false;
  int planned_length_ = 0;
  int rest_length_ = 0;
  double phi_;
  double step_reward_;
  double exit_reward_;
  double rest_cost_ = 0;  // the rest of the route beyond the planned stages, walked without risk
  bool exit_blocks_;      // an exit before every casualty ends the game
  int risk_steps_;
  double later_risk_weight_;
  std::vector<int> to_exit_;  // per cell: moves to the nearest exit
  std::vector<int> rank_;     // per cell: its casualty's place in the order, or -1
  int start_ = -1;
  std::vector<Region> regions_;
  std::optional<RiskForecast> risk_;

 public:
  /// The per-state tables, in buffers lent by the thread (a step of a large game holds
  /// hundreds of thousands of states, and fresh memory for them every step costs page faults).
  struct Tables {
    std::vector<int> cell, stage, time, to_go;
    std::vector<int> next;     // per state and action
    std::vector<double> cost;  // per state and action
    std::vector<int> by_time, time_first;
  };

 private:
  Tables t_;
};

/// The model of one step in the ordered layer: the DP's plan, and GLPK's model of the moves
/// through which the DP's cheapest walk costs no more than its plan (the kExpectedReturn
/// formulation restricted to the order, pruned by the DP's bound: its LP is a network's, so
/// GLPK's root LP proves the plan).
OnlineModel build_model(const Problem& problem, const ModelOptions& options);

}  // namespace casevac::ordered
