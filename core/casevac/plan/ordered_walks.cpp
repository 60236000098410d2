// The ordered layer: the (time, cell, stage) states of a step, their DP and GLPK's model
// (ordered_walks.h).
#include "casevac/plan/ordered_walks.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace casevac::ordered {
namespace {

// Moves from every cell to the nearest exit (a breadth-first search from all of them).
std::vector<int> exit_distances(const Scenario& scenario) {
  const Grid& grid = scenario.grid();
  std::vector<int> distance(grid.cell_count(), -1);
  std::vector<int> frontier(scenario.exits().begin(), scenario.exits().end());
  for (int e : frontier) distance[e] = 0;
  for (std::size_t i = 0; i < frontier.size(); ++i) {
    for (Action a : kActions) {
      const int next = grid.move(frontier[i], a);
      if (next >= 0 && distance[next] < 0) {
        distance[next] = distance[frontier[i]] + 1;
        frontier.push_back(next);
      }
    }
  }
  return distance;
}

// Two walk objectives that differ by rounding only count as equal.
double tolerance(double objective) {
  return 1e-9 * std::max(1.0, std::abs(objective));
}

// The tables one Problem at a time borrows (a model is built every step).
Problem::Tables& lent_tables() {
  thread_local Problem::Tables tables;
  return tables;
}

}  // namespace

// The box around a stage's ends (the nearest exit: every cell it may reach), widened by what a
// detour of `slack` moves can leave it by.
Problem::Box Problem::stage_box(int from, int target, int slack) const {
  const Cell a = grid_->cell(from);
  const Cell b = grid_->cell(target >= 0 ? target : from);
  const int reach = target >= 0 ? slack / 2 : slack + to_exit_[from];
  Box box;
  box.row0 = std::max(0, std::min(a.row, b.row) - reach);
  box.col0 = std::max(0, std::min(a.col, b.col) - reach);
  box.rows = std::min(grid_->size() - 1, std::max(a.row, b.row) + reach) - box.row0 + 1;
  box.cols = std::min(grid_->size() - 1, std::max(a.col, b.col) + reach) - box.col0 + 1;
  return box;
}

// Calls visit(cell, box position) for every cell of the stage from `from` to `target` (-1: the
// nearest exit) whose detour, the moves it adds to the stage's shortest way, is at most `slack`.
template <class Visit>
void Problem::for_each_region_cell(const Box& box, int from, int target, int slack,
                                   Visit&& visit) const {
  const int shortest = target >= 0 ? grid_->distance(from, target) : to_exit_[from];
  for (int row = 0; row < box.rows; ++row) {
    for (int col = 0; col < box.cols; ++col) {
      const int cell = grid_->index({box.row0 + row, box.col0 + col});
      const int rest = target >= 0 ? grid_->distance(cell, target) : to_exit_[cell];
      const int detour = grid_->distance(from, cell) + rest - shortest;
      if (detour <= slack) visit(cell, detour, static_cast<std::size_t>(row) * box.cols + col);
    }
  }
}

Problem::Problem(const Scenario& scenario, const OnlineConfig& config,
                 const TransitionEstimate& estimate, const State& state,
                 const std::vector<int>& order, int slack, int64_t state_budget)
    : scenario_(&scenario),
      grid_(&scenario.grid()),
      t0_(state.t),
      cur_(state.agent),
      phi_(config.phi),
      step_reward_(scenario.scheme().step),
      exit_reward_(scenario.scheme().exit),
      exit_blocks_(config.early_exit != EarlyExit::kContinue),
      risk_steps_(config.risk_steps.value_or(std::numeric_limits<int>::max())),
      later_risk_weight_(config.later_risk_weight),
      to_exit_(exit_distances(scenario)) {
  std::swap(t_, lent_tables());
  for (std::vector<int>* v : {&t_.cell, &t_.stage, &t_.time, &t_.to_go}) v->clear();
  const int n = static_cast<int>(order.size());
  rank_.assign(grid_->cell_count(), -1);
  for (int s = 0; s < n; ++s) rank_[order[s]] = s;
  std::vector<int> points{cur_};  // cur, then the order
  points.insert(points.end(), order.begin(), order.end());
  // As many stages as the budget allows (at least one), then the exit stage if it fits too.
  int64_t states = 0;
  while (planned_ < n) {
    const int64_t more = stage_states(points[planned_], points[planned_ + 1], slack);
    if (planned_ >= 1 && states + more > state_budget) break;
    states += more;
    ++planned_;
  }
  whole_ = planned_ == n && (n == 0 || states + stage_states(points[n], -1, slack) <= state_budget);
  std::vector<int> before(planned_ + 1, 0);  // moves from cur to points[s]
  for (int s = 0; s < planned_; ++s)
    before[s + 1] = before[s] + grid_->distance(points[s], points[s + 1]);
  const int tail = whole_ ? to_exit_[points[planned_]] : 0;
  planned_length_ = before[planned_] + tail;
  if (!whole_) {  // the rest, walked without risk: its casualties, the exit and steps between
    rest_length_ = to_exit_[points[n]];
    for (int s = planned_; s < n; ++s) rest_length_ += grid_->distance(points[s], points[s + 1]);
    rest_cost_ = -exit_reward_ - step_reward_ * (rest_length_ - (n - planned_) - 1);
    for (int s = planned_; s < n; ++s) {
      rest_cost_ -= scenario.reward_value(scenario.reward_at(order[s]));
    }
  }
  end_ = t0_ + planned_length_ + slack;
  risk_.emplace(scenario, estimate, state.adversaries, end_ - t0_);
  for (int s = 0; s < planned_; ++s) {
    add_stage(s, points[s], points[s + 1], before[s], before[planned_] - before[s + 1] + tail,
              slack);
  }
  if (whole_) add_stage(planned_, points[planned_], -1, before[planned_], 0, slack);
  sort_by_time();
  add_moves();
  start_ = state_at(cur_, 0, t0_);
  CASEVAC_ASSERT(start_ >= 0);
}

Problem::~Problem() {
  std::swap(t_, lent_tables());
}

// The states by time (a counting sort).
void Problem::sort_by_time() {
  t_.time_first.assign(end_ - t0_ + 2, 0);
  for (int t : t_.time) ++t_.time_first[t - t0_ + 1];
  for (std::size_t k = 1; k < t_.time_first.size(); ++k) t_.time_first[k] += t_.time_first[k - 1];
  t_.by_time.resize(t_.time.size());
  std::vector<int> fill(t_.time_first.begin(), t_.time_first.end() - 1);
  for (int i = 0; i < state_count(); ++i) t_.by_time[fill[t_.time[i] - t0_]++] = i;
}

// Every state's four moves: where each leads and what it costs.
void Problem::add_moves() {
  t_.next.assign(static_cast<std::size_t>(state_count()) * kActionCount, kNoMove);
  t_.cost.assign(t_.next.size(), 0.0);
  for (int i = 0; i < state_count(); ++i) {
    const int t = t_.time[i] + 1;
    if (t > end_) continue;
    const int stage = t_.stage[i];
    const Region& region = regions_[stage];
    for (Action a : kActions) {
      const int cell = grid_->move(t_.cell[i], a);
      if (cell < 0) continue;
      const double risk = risk_cost(cell, t);
      int next = kNoMove;
      double cost = risk - step_reward_;
      if (region.target < 0 && scenario_->is_exit(cell)) {
        next = kEnds;
        cost = risk - exit_reward_;
      } else if (cell == region.target) {
        cost = risk - scenario_->reward_value(scenario_->reward_at(cell));
        if (stage + 1 == planned_ && !whole_) {
          next = kEnds;
          cost += rest_cost_;
        } else {
          next = state_at(cell, stage + 1, t);
        }
      } else {
        next = state_at(cell, stage, t);
      }
      t_.next[slot(i, a)] = next < 0 && next != kEnds ? kNoMove : next;
      t_.cost[slot(i, a)] = cost;
    }
  }
}

int64_t Problem::stage_states(int from, int target, int slack) const {
  int64_t states = 0;
  for_each_region_cell(stage_box(from, target, slack), from, target, slack,
                       [&](int, int detour, std::size_t) { states += (slack - detour) / 2 + 1; });
  return states;
}

void Problem::add_stage(int stage, int from, int target, int before, int after, int slack) {
  Region region;
  region.target = target;
  region.box = stage_box(from, target, slack);
  const std::size_t cells = static_cast<std::size_t>(region.box.rows) * region.box.cols;
  region.first.assign(cells, -1);
  region.earliest.assign(cells, 0);
  region.latest.assign(cells, -1);
  const bool exits = target < 0;
  for_each_region_cell(region.box, from, target, slack, [&](int cell, int, std::size_t at) {
    if (exits ? scenario_->is_exit(cell) : cell == target) return;   // entering it ends the stage
    if (rank_[cell] > stage) return;                                 // a casualty out of turn
    if (!exits && exit_blocks_ && scenario_->is_exit(cell)) return;  // an early exit would end it
    const int rest = exits ? to_exit_[cell] : grid_->distance(cell, target) + after;
    const int earliest = t0_ + before + grid_->distance(from, cell);
    const int latest = end_ - rest;
    if (latest < earliest) return;
    region.first[at] = state_count();
    region.earliest[at] = earliest;
    region.latest[at] = latest;
    for (int t = earliest; t <= latest; t += 2) {
      t_.cell.push_back(cell);
      t_.stage.push_back(stage);
      t_.time.push_back(t);
      t_.to_go.push_back(rest);
    }
  });
  regions_.push_back(std::move(region));
}

int Problem::state_at(int cell, int stage, int t) const {
  if (stage >= static_cast<int>(regions_.size())) return -1;
  const Region& region = regions_[stage];
  const Cell c = grid_->cell(cell);
  const int row = c.row - region.box.row0;
  const int col = c.col - region.box.col0;
  if (row < 0 || row >= region.box.rows || col < 0 || col >= region.box.cols) return -1;
  const std::size_t at = static_cast<std::size_t>(row) * region.box.cols + col;
  if (region.first[at] < 0 || t < region.earliest[at] || t > region.latest[at] ||
      (t - region.earliest[at]) % 2 != 0) {
    return -1;
  }
  return region.first[at] + (t - region.earliest[at]) / 2;
}

double Problem::risk_cost(int cell, int t) const {
  const int s = t - t0_;
  const double p = risk_->at(cell, s);
  return phi_ * (s > risk_steps_ ? p * later_risk_weight_ : p);
}

// ---------------------------------------------------------------------------------------------
// The DP and GLPK's model

namespace {

std::string cell_name(const Grid& grid, int cell) {
  const Cell c = grid.cell(cell);
  return std::to_string(c.row) + "_" + std::to_string(c.col);
}

class ModelBuilder {
 public:
  ModelBuilder(const Problem& problem, const ModelOptions& options)
      : p_(problem), options_(options), grid_(problem.grid()) {
    std::swap(forward_, lent().forward);
    std::swap(backward_, lent().backward);
  }
  ~ModelBuilder() {
    std::swap(forward_, lent().forward);
    std::swap(backward_, lent().backward);
  }
  ModelBuilder(const ModelBuilder&) = delete;
  ModelBuilder& operator=(const ModelBuilder&) = delete;

  OnlineModel build() {
    run_backward();
    run_forward();
    model_.t0 = p_.t0();
    model_.horizon_end = p_.end();
    model_.shortest_walk = p_.planned_length();
    const double least = backward_[p_.start()];
    model_.relaxation_bound = least;
    double limit = kInfinity;
    if (least < kInfinity) {
      model_.bound = least;
      limit = least + 1e-7 * std::max(1.0, std::abs(least));
    }
    add_columns(limit);
    add_rows();
    if (least < kInfinity) set_incumbent();
    return std::move(model_);
  }

 private:
  struct Buffers {
    std::vector<double> forward;
    std::vector<double> backward;
  };
  static Buffers& lent() {
    thread_local Buffers buffers;
    return buffers;
  }

  // The cost of the move by `a` and of the cheapest walk after it (+infinity: no such move).
  double through(int i, Action a) const {
    const int next = p_.next(i, a);
    if (next == Problem::kNoMove) return kInfinity;
    return p_.cost(i, a) + (next == Problem::kEnds ? 0.0 : backward_[next]);
  }

  void run_backward() {
    backward_.assign(p_.state_count(), kInfinity);
    for (int t = p_.end(); t >= p_.t0(); --t) {
      for (int i : p_.at_time(t)) {
        double best = kInfinity;
        for (Action a : kActions) best = std::min(best, through(i, a));
        backward_[i] = best;
      }
    }
  }

  void run_forward() {
    forward_.assign(p_.state_count(), kInfinity);
    forward_[p_.start()] = 0.0;
    for (int t = p_.t0(); t <= p_.end(); ++t) {
      for (int i : p_.at_time(t)) {
        if (forward_[i] == kInfinity) continue;
        for (Action a : kActions) {
          const int next = p_.next(i, a);
          if (next >= 0) forward_[next] = std::min(forward_[next], forward_[i] + p_.cost(i, a));
        }
      }
    }
  }

  // A column per move through which the DP's cheapest walk costs no more than `limit`.
  void add_columns(double limit) {
    for (int i = 0; i < p_.state_count(); ++i) {
      if (forward_[i] == kInfinity || forward_[i] + backward_[i] > limit) continue;
      for (Action a : kActions) {
        if (!(forward_[i] + through(i, a) <= limit)) continue;
        const int column = model_.mip.add_binary(p_.cost(i, a));
        const int to = grid_.move(p_.cell(i), a);
        model_.arcs.push_back({column, p_.time(i), p_.cell(i), to});
        kept_.push_back({i, p_.next(i, a), column});
        if (i == p_.start()) model_.first_move[static_cast<int>(a)] = column;
        if (options_.with_names) {
          model_.mip.column_names.push_back(
              "x_" + cell_name(grid_, p_.cell(i)) + "_" + cell_name(grid_, to) + "_t" +
              std::to_string(p_.time(i)) + "_s" + std::to_string(p_.stage(i)));
        }
      }
    }
  }

  // One move out of the start; flow conserved at every other state the columns touch (in the
  // order of the states).
  void add_rows() {
    struct Entry {
      int state;
      int column;
      double value;
    };
    std::vector<Entry> entries;
    for (const Kept& k : kept_) {
      entries.push_back({k.tail, k.column, -1.0});
      if (k.head >= 0) entries.push_back({k.head, k.column, 1.0});
    }
    std::stable_sort(entries.begin(), entries.end(),
                     [](const Entry& x, const Entry& y) { return x.state < y.state; });
    for (const Entry& e : entries) {
      if (e.state == p_.start()) model_.mip.add_entry(e.column, 1.0);
    }
    model_.mip.close_row(1.0, 1.0);
    if (options_.with_names) model_.mip.row_names.push_back("start");
    for (std::size_t k = 0; k < entries.size();) {
      const int state = entries[k].state;
      for (; k < entries.size() && entries[k].state == state; ++k) {
        if (state != p_.start()) model_.mip.add_entry(entries[k].column, entries[k].value);
      }
      if (state == p_.start()) continue;
      model_.mip.close_row(0.0, 0.0);
      if (options_.with_names) {
        model_.mip.row_names.push_back("flow_" + cell_name(grid_, p_.cell(state)) + "_t" +
                                       std::to_string(p_.time(state)) + "_s" +
                                       std::to_string(p_.stage(state)));
      }
    }
  }

  // The DP's plan: from the start along moves that keep the least cost, ties to the move that
  // leaves the least to go (of two plans that differ only in where they wait, the one that waits
  // late, nearer the patrol it waits for), then to the lowest action id.
  void set_incumbent() {
    std::vector<double> values(model_.mip.column_count(), 0.0);
    double objective = 0.0;
    for (int i = p_.start(); i >= 0;) {
      const double here = backward_[i];
      int chosen = -1;
      int chosen_to_go = 0;
      for (Action a : kActions) {
        if (!(through(i, a) <= here + tolerance(here))) continue;
        const int next = p_.next(i, a);
        const int to_go = next == Problem::kEnds ? 0 : p_.to_go(next);
        if (chosen < 0 || to_go < chosen_to_go) {
          chosen = static_cast<int>(a);
          chosen_to_go = to_go;
        }
      }
      CASEVAC_ASSERT(chosen >= 0);
      const Action a = static_cast<Action>(chosen);
      values[column_of(i, a)] = 1.0;
      objective += p_.cost(i, a);
      i = p_.next(i, a);
    }
    model_.incumbent = std::move(values);
    model_.incumbent_objective = objective;
    model_.incumbent_optimal = true;
  }

  // The column of the move by `action` out of state i (kept: it lies on a cheapest walk).
  int column_of(int i, Action action) const {
    const int to = grid_.move(p_.cell(i), action);
    for (const Kept& k : kept_) {
      if (k.tail == i && model_.arcs[k.column].to == to) return k.column;
    }
    CASEVAC_ASSERT(false);
    return -1;
  }

  struct Kept {  // a column's move: from state `tail` into `head` (or ending the walk)
    int tail;
    int head;
    int column;
  };
  const Problem& p_;
  const ModelOptions& options_;
  const Grid& grid_;
  std::vector<double> forward_;
  std::vector<double> backward_;
  std::vector<Kept> kept_;
  OnlineModel model_;
};

}  // namespace

OnlineModel build_model(const Problem& problem, const ModelOptions& options) {
  return ModelBuilder(problem, options).build();
}

}  // namespace casevac::ordered
