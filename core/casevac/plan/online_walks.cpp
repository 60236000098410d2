// The walks of one planning step: the problem, its DP and the simple-walk search (online_walks.h).
#include "casevac/plan/online_walks.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>

namespace casevac::walks {
namespace {

Network make_network(const Grid& grid) {
  Network net;
  net.in.resize(grid.cell_count());
  net.out.resize(grid.cell_count());
  for (int i = 0; i < grid.cell_count(); ++i) {
    for (Action a : kActions) {
      const int j = grid.move(i, a);
      if (j < 0) continue;
      const int arc = net.arc_count();
      net.tail.push_back(i);
      net.head.push_back(j);
      net.action.push_back(static_cast<int>(a));
      net.out[i].push_back(arc);
      net.in[j].push_back(arc);
    }
  }
  return net;
}

// Bonus rewards the simple-walk relaxation tracks exactly (2^k states per node and time).
constexpr int kMaskedRewards = 4;
constexpr uint32_t kNoState = 0xffffffffu;
constexpr int kFar = 1 << 30;

std::vector<int> destinations_of(const Scenario& scenario, const OnlineConfig& config,
                                 const State& state) {
  if (config.formulation == OnlineFormulation::kLegByLeg) {
    for (int r = 0; r < scenario.reward_count(); ++r) {
      if (!(state.collected & (1u << r))) return {scenario.reward_cell(r)};
    }
  }
  return scenario.exits();
}

int horizon_end(const Scenario& scenario, const OnlineConfig& config, int t0, int from,
                uint32_t collected) {
  return config.horizon_rule == HorizonRule::kAbsolute
             ? config.horizon
             : t0 + full_route_length(scenario, from, collected) + config.horizon;
}

// Two walk objectives that differ by rounding only count as equal.
double tolerance(double objective) {
  return 1e-9 * std::max(1.0, std::abs(objective));
}

}  // namespace

int full_route_length(const Scenario& scenario, int from, uint32_t collected) {
  std::vector<int> cells;
  for (int r = 0; r < scenario.reward_count(); ++r) {
    if (!(collected & (1u << r))) cells.push_back(scenario.reward_cell(r));
  }
  return best_route(scenario.grid(), from, cells, scenario.exits()).length;
}

int64_t walk_states(const Scenario& scenario, const OnlineConfig& config, const State& state) {
  const int steps =
      std::max(horizon_end(scenario, config, state.t, state.agent, state.collected) - state.t, 0);
  int bonus = scenario.reward_count() - std::popcount(state.collected);
  if (config.formulation == OnlineFormulation::kLegByLeg && bonus > 0) --bonus;  // the destination
  return int64_t{steps + 1} * scenario.grid().cell_count() * (kActionCount + 1)
         << std::min(bonus, kMaskedRewards);
}

int64_t route_states(const Scenario& scenario, const OnlineConfig& config, const State& state) {
  const int left = scenario.reward_count() - std::popcount(state.collected);
  const int64_t cells = scenario.grid().cell_count();
  if ((cells << left) > kMaxRouteStates) return cells << left;  // without the route's length
  const int span =
      horizon_end(scenario, config, state.t, state.agent, state.collected) - state.t + 1;
  return cells * std::max(span, 1) << left;
}

// ---------------------------------------------------------------------------------------------
// The problem

Problem::Problem(const Scenario& scenario, const OnlineConfig& config,
                 const TransitionEstimate& estimate, const State& state)
    : grid_(&scenario.grid()),
      net_(make_network(scenario.grid())),
      formulation_(config.formulation),
      phi_(config.phi),
      time_offset_(config.time_offset),
      cur_(state.agent),
      t0_(state.t),
      end_(horizon_end(scenario, config, t0_, cur_, state.collected)),
      steps_(std::max(end_ - t0_, 0)),
      risk_(scenario, estimate, state.adversaries, steps_),
      risk_steps_(config.risk_steps.value_or(steps_)),
      later_risk_weight_(config.later_risk_weight) {
  const int cells = grid_->cell_count();
  destinations_ = destinations_of(scenario, config, state);
  step_reward_ = scenario.scheme().step;
  exit_reward_ = scenario.scheme().exit;
  exit_blocks_ = config.early_exit != EarlyExit::kContinue;
  is_destination_.assign(cells, 0);
  to_destination_.assign(cells, kFar);
  for (int d : destinations_) {
    is_destination_[d] = 1;
    for (int i = 0; i < cells; ++i) {
      to_destination_[i] = std::min(to_destination_[i], grid_->distance(i, d));
    }
  }
  reward_.assign(cells, 0.0);
  for (int r = 0; r < scenario.reward_count(); ++r) {
    if (state.collected & (1u << r)) continue;
    reward_[scenario.reward_cell(r)] =
        revisits() ? scenario.reward_value(r)
                   : config.planning_reward.value_or(scenario.reward_value(r));
  }
  assign_masks(scenario, state);
  walkable_.assign(static_cast<std::size_t>(steps_ + 1) * cells, 0);
  for (int t = t0_; t <= end_; ++t) {
    for (int i = 0; i < cells; ++i) walkable_[slot(i, t)] = reachable(i, t);
  }
  walk_arcs_.assign(static_cast<std::size_t>(steps_), {});
  for (int t = t0_; t < end_; ++t) {
    for (int a = 0; a < net_.arc_count(); ++a) {
      const int i = net_.tail[a];
      if (on_walk(i, t) && may_leave(i, t) && on_walk(net_.head[a], t + 1)) {
        walk_arcs_[t - t0_].push_back(a);
      }
    }
  }
}

void Problem::assign_masks(const Scenario& scenario, const State& state) {
  const int cells = grid_->cell_count();
  reward_bit_.assign(cells, -1);
  loose_reward_.assign(cells, 0);
  credit_.assign(cells, 0.0);
  int bits = 0;
  for (int r = 0; r < scenario.reward_count(); ++r) {
    const int cell = scenario.reward_cell(r);
    if ((state.collected & (1u << r)) || reward_[cell] <= 0.0) continue;
    if (revisits()) {
      bit_cell_.push_back(cell);
      reward_bit_[cell] = bits++;  // kExpectedReturn: every uncollected reward
    } else if (is_destination_[cell]) {
      continue;  // a destination's reward is paid by every walk
    } else if (bits < kMaskedRewards) {
      reward_bit_[cell] = bits++;
    } else {
      loose_reward_[cell] = 1;
      credit_[cell] = reward_[cell];
      credit_total_ += reward_[cell];
    }
  }
  masks_ = 1 << bits;
}

void Problem::set_visit_penalties(const std::vector<double>& penalties) {
  CASEVAC_ASSERT(!revisits() && static_cast<int>(penalties.size()) == grid_->cell_count());
  credit_total_ = 0.0;
  for (int i = 0; i < grid_->cell_count(); ++i) {
    CASEVAC_ASSERT(penalties[i] >= 0.0);
    credit_[i] = (loose_reward_[i] ? reward_[i] : 0.0) + (i == cur_ ? 0.0 : penalties[i]);
    credit_total_ += credit_[i];
  }
}

bool Problem::reachable(int cell, int t) const {
  const int from_start = grid_->distance(cur_, cell);
  if (from_start > t - t0_ || (t - t0_ - from_start) % 2 != 0) return false;
  if (to_destination_[cell] > end_ - t) return false;
  if (t == t0_) return cell == cur_;
  return cell != cur_ || revisits() || (!leg_by_leg() && is_destination_[cur_]);
}

bool Problem::may_leave(int cell, int t) const {
  if (revisits()) return true;
  if (leg_by_leg()) return !is_destination_[cell];
  return !is_destination_[cell] || (cell == cur_ && t == t0_);
}

double Problem::cost(int cell, int t) const {
  if (t == t0_) return 0.0;
  const int s = t - t0_;
  const double p = s > risk_steps_ ? risk_.at(cell, s) * later_risk_weight_ : risk_.at(cell, s);
  if (revisits()) return -step_reward_ + phi_ * p;
  return (t - time_offset_) - reward_[cell] + phi_ * p;
}

double Problem::unlinked_floor() const {
  double total = 0.0;
  if (leg_by_leg() && end_ > t0_) {
    for (int i = 0; i < grid_->cell_count(); ++i) total += std::min(0.0, cost(i, end_));
  }
  return total;
}

int Problem::route_to_go(int cell, int mask) const {
  std::vector<int> left;
  for (int bit = 0; bit < static_cast<int>(bit_cell_.size()); ++bit) {
    if (!(mask & (1 << bit))) left.push_back(bit_cell_[bit]);
  }
  return best_route(*grid_, cell, left, destinations_).length;
}

bool Problem::terminal(int cell, int mask) const {
  return is_destination_[cell] && (!revisits() || mask == full_mask());
}

std::pair<int, double> Problem::enter(int cell, int t, int mask) const {
  const int bit = reward_bit_[cell];
  const bool collects = bit >= 0 && !(mask & (1 << bit));
  const int next = collects ? mask | (1 << bit) : mask;
  if (revisits()) {  // the game's own reward in place of the step's
    const double risk = cost(cell, t) + step_reward_;
    if (collects) return {next, risk - reward_[cell]};
    return {next, risk - (terminal(cell, next) ? exit_reward_ : step_reward_)};
  }
  const double c = walk_cost(cell, t) + credit_[cell];
  if (bit >= 0 && !collects) return {next, c + reward_[cell]};  // paid already
  return {next, c};
}

// ---------------------------------------------------------------------------------------------
// The DP

namespace {

// The DP's tables live in per-thread buffers lent to one Dp at a time: a model is built several
// times a game, and reusing their memory saves the allocator's page faults.
struct Scratch {
  std::vector<double> forward;
  std::vector<double> backward;
  std::vector<uint32_t> from;
};
Scratch& scratch() {
  thread_local Scratch buffers;
  return buffers;
}

}  // namespace

Dp::Dp(const Problem& problem)
    : problem_(&problem),
      cells_(problem.grid().cell_count()),
      came_count_(problem.revisits() ? 1 : kActionCount + 1) {
  Scratch& lent = scratch();
  forward_.swap(lent.forward);
  backward_.swap(lent.backward);
  std::vector<uint32_t> from;
  from.swap(lent.from);
  const std::size_t states =
      static_cast<std::size_t>(problem.steps() + 1) * cells_ * came_count_ * problem.masks();
  CASEVAC_ASSERT(states < kNoState);
  forward_.assign(states, kInfinity);
  backward_.assign(states, kInfinity);
  from.assign(states, kNoState);
  if (problem.end() >= problem.t0()) {
    run_forward(from);
    run_backward();
    if (problem.revisits()) {
      read_route();
    } else {
      read_walk(from);
    }
  }
  lent.from.swap(from);
}

Dp::~Dp() {
  Scratch& lent = scratch();
  lent.forward.swap(forward_);
  lent.backward.swap(backward_);
}

bool Dp::follows(int arc, int came) const {
  return came_count_ == 1 || came == kStart ||
         problem_->network().action[arc] != (came + 2) % kActionCount;
}

void Dp::run_forward(std::vector<uint32_t>& from) {
  const Problem& p = *problem_;
  const Network& net = p.network();
  const int start_came = came_count_ == 1 ? 0 : kStart;
  forward_[state(p.cur(), p.t0(), start_came, 0)] = 0.0;
  for (int t = p.t0(); t < p.end(); ++t) {
    for (int a : p.walk_arcs(t)) {
      for (int came = 0; came < came_count_; ++came) {
        if (!follows(a, came)) continue;
        for (int mask = 0; mask < p.masks(); ++mask) {
          const std::size_t here = state(net.tail[a], t, came, mask);
          if (forward_[here] == kInfinity || (t > p.t0() && p.terminal(net.tail[a], mask)))
            continue;
          const auto [next_mask, c] = p.enter(net.head[a], t + 1, mask);
          if (!p.may_enter(net.head[a], next_mask)) continue;
          const std::size_t next = state(net.head[a], t + 1, came_by(a), next_mask);
          if (forward_[here] + c < forward_[next]) {
            forward_[next] = forward_[here] + c;
            from[next] = static_cast<uint32_t>(here);
          }
        }
      }
    }
  }
}

void Dp::run_backward() {
  const Problem& p = *problem_;
  const Network& net = p.network();
  for (int t = p.end(); t >= p.t0(); --t) {
    for (int d : p.destinations()) {  // a walk ends on a destination it may not leave
      if (!p.on_walk(d, t) || t == p.t0()) continue;
      for (int mask = 0; mask < p.masks(); ++mask) {
        if (!p.terminal(d, mask)) continue;
        for (int came = 0; came < came_count_; ++came) backward_[state(d, t, came, mask)] = 0.0;
      }
    }
    if (t == p.end()) continue;
    for (int a : p.walk_arcs(t)) {
      for (int came = 0; came < came_count_; ++came) {
        if (!follows(a, came)) continue;
        for (int mask = 0; mask < p.masks(); ++mask) {
          if (t > p.t0() && p.terminal(net.tail[a], mask)) continue;
          const auto [next_mask, c] = p.enter(net.head[a], t + 1, mask);
          if (!p.may_enter(net.head[a], next_mask)) continue;
          const double after = backward_[state(net.head[a], t + 1, came_by(a), next_mask)];
          double& here = backward_[state(net.tail[a], t, came, mask)];
          here = std::min(here, c + after);
        }
      }
    }
  }
}

// The cheapest walk ends at its first destination; for the simple-walk formulations it is a plan
// if it is simple (and nothing is credited: no loose reward, no penalty).
void Dp::read_walk(const std::vector<uint32_t>& from) {
  const Problem& p = *problem_;
  const std::size_t none = forward_.size();
  std::size_t best = none;
  for (int t = p.t0() + 1; t <= p.end(); ++t) {
    for (int d : p.destinations()) {
      for (int came = 0; came < came_count_; ++came) {
        for (int mask = 0; mask < p.masks(); ++mask) {
          if (!p.terminal(d, mask)) continue;
          const std::size_t k = state(d, t, came, mask);
          if (forward_[k] < (best == none ? kInfinity : forward_[best])) best = k;
        }
      }
    }
  }
  if (best == none) return;  // no walk: infeasible
  bound_ = forward_[best] + constant();
  const std::size_t per_time = static_cast<std::size_t>(cells_) * came_count_ * p.masks();
  for (std::size_t k = best; k != kNoState; k = from[k]) {
    walk_.cells.push_back(static_cast<int>(k % per_time / p.masks() / came_count_));
  }
  std::reverse(walk_.cells.begin(), walk_.cells.end());
  std::vector<bool> seen(cells_, false);
  bool simple = true;
  for (int cell : walk_.cells) {
    simple = simple && !seen[cell];
    seen[cell] = true;
  }
  walk_is_plan_ = simple && p.credit_total() == 0.0;
  walk_.objective = bound_;
}

// kExpectedReturn: from the start along moves that keep the least cost, ties to the move that
// leaves the shortest route to go, then to the lowest action id.
void Dp::read_route() {
  const Problem& p = *problem_;
  const Network& net = p.network();
  int cell = p.cur();
  int mask = 0;
  const double least = backward(cell, p.t0(), 0, 0);
  if (least == kInfinity) return;
  bound_ = least + constant();
  walk_.cells.push_back(cell);
  for (int t = p.t0(); t < p.end() && !(t > p.t0() && p.terminal(cell, mask)); ++t) {
    const double here = backward(cell, t, 0, mask);
    int chosen = -1;
    int chosen_mask = 0;
    int chosen_to_go = 0;
    for (int a : net.out[cell]) {
      const int head = net.head[a];
      if (!p.on_walk(head, t + 1)) continue;
      const auto [next_mask, c] = p.enter(head, t + 1, mask);
      if (!p.may_enter(head, next_mask)) continue;
      const double value = c + backward(head, t + 1, 0, next_mask);
      if (!(value <= here + tolerance(here))) continue;
      const int to_go = p.route_to_go(head, next_mask);
      if (chosen < 0 || to_go < chosen_to_go) {
        chosen = a;
        chosen_mask = next_mask;
        chosen_to_go = to_go;
      }
    }
    CASEVAC_ASSERT(chosen >= 0);
    cell = net.head[chosen];
    mask = chosen_mask;
    walk_.cells.push_back(cell);
  }
  walk_is_plan_ = true;
  walk_.objective = bound_;
}

double Dp::through(int cell, int t) const {
  double best = kInfinity;
  for (int came = 0; came < came_count_; ++came) {
    for (int mask = 0; mask < problem_->masks(); ++mask) {
      const std::size_t k = state(cell, t, came, mask);
      best = std::min(best, forward_[k] + backward_[k]);
    }
  }
  return best + constant();
}

double Dp::through_arc(int arc, int t, int mask) const {
  const Problem& p = *problem_;
  const Network& net = p.network();
  double best = kInfinity;
  const int first = mask < 0 ? 0 : mask;
  const int last = mask < 0 ? p.masks() - 1 : mask;
  for (int came = 0; came < came_count_; ++came) {
    if (!follows(arc, came)) continue;
    for (int m = first; m <= last; ++m) {
      const double before = forward(net.tail[arc], t, came, m);
      if (before == kInfinity || (t > p.t0() && p.terminal(net.tail[arc], m))) continue;
      const auto [next_mask, c] = p.enter(net.head[arc], t + 1, m);
      if (!p.may_enter(net.head[arc], next_mask)) continue;
      best = std::min(best, before + c + backward(net.head[arc], t + 1, came_by(arc), next_mask));
    }
  }
  return best + constant();
}

// ---------------------------------------------------------------------------------------------
// The simple-walk search

namespace {

class Search {
 public:
  Search(const Dp& dp, int64_t budget, const Walk* known, double lower_bound, bool warnsdorff,
         const std::vector<double>* move_values)
      : dp_(dp),
        p_(dp.problem()),
        budget_(budget),
        warnsdorff_(warnsdorff),
        move_values_(move_values),
        visited_(p_.grid().cell_count(), 0) {
    const double least = std::max(dp.bound(), lower_bound);
    target_ = least + tolerance(least);
    credit_left_ = p_.credit_total();
    if (known != nullptr) best_ = *known;
  }

  // Iterative deepening on the bound: first the walks the DP's bound leaves exactly (the
  // relaxation is usually tight, and its ties many), then ever looser thresholds, until a walk
  // is found within one (then optimal: every walk that could cost less was tried), no walk
  // cheaper than the known one is left beyond the threshold, or the budget runs out.
  SimpleWalkSearch run() {
    visited_[p_.cur()] = 1;
    path_.push_back(p_.cur());
    double slack = 0.0;
    stopped_ = !best_.cells.empty() && best_.objective <= target_;  // known, and meets the bound
    while (!stopped_) {
      threshold_ = target_ + slack;
      exceeded_ = false;
      open_arcs();
      extend(p_.cur(), p_.t0(), Dp::kStart, 0, 0.0);
      if (found_ || !exceeded_) break;
      slack = std::max(1.0, 2 * slack);
    }
    SimpleWalkSearch result;
    result.exhaustive = nodes_ <= budget_;
    if (!result.exhaustive && best_.cells.empty()) {
      find_any();
      result.fallback = !best_.cells.empty();
    }
    result.nodes = nodes_;
    if (!best_.cells.empty()) result.walk = best_;
    return result;
  }

 private:
  // When the rounds ran out of budget before any walk: one more pass with no threshold, the
  // cheapest bound first, for kFallbackBudget more extensions. Its first dive usually ends in a
  // walk (can_finish leaves out the moves that box it in) and the rest of the pass improves it;
  // the best is a plan, not a proven one.
  void find_any() {
    stopped_ = false;
    budget_ = nodes_ + kFallbackBudget;
    threshold_ = kInfinity;
    open_arcs();
    extend(p_.cur(), p_.t0(), Dp::kStart, 0, 0.0);
  }

  struct Child {
    double bound;  // the least objective of a walk that goes on from here
    int onward;    // Warnsdorff's rule: the open moves from the head into unentered cells
    double value;  // the move's value in move_values_
    double cost;   // what entering the head costs the walk
    int arc;
    int mask;
    bool ends;
  };

  double cutoff() const {
    return best_.cells.empty() ? kInfinity : best_.objective - tolerance(best_.objective);
  }

  std::size_t arc_slot(int arc, int t) const {
    return static_cast<std::size_t>(t - p_.t0()) * p_.network().arc_count() + arc;
  }
  std::size_t slot(int cell, int t) const {
    return static_cast<std::size_t>(t - p_.t0()) * p_.grid().cell_count() + cell;
  }

  // The moves through which some walk stays within this round's threshold.
  void open_arcs() {
    open_.assign(static_cast<std::size_t>(p_.steps()) * p_.network().arc_count(), 0);
    for (int t = p_.t0(); t < p_.end(); ++t) {
      for (int a : p_.walk_arcs(t)) open_[arc_slot(a, t)] = dp_.through_arc(a, t) <= threshold_;
    }
    seen_.assign(static_cast<std::size_t>(p_.steps() + 1) * p_.grid().cell_count(), 0);
  }

  // Whether a destination can still be reached from (cell, t) along open moves into cells the
  // walk has not visited (a necessary condition for a simple completion: it may cross itself).
  bool can_finish(int cell, int t) {
    const Network& net = p_.network();
    ++stamp_;
    stack_.assign(1, {cell, t});
    seen_[slot(cell, t)] = stamp_;
    while (!stack_.empty()) {
      const auto [here, when] = stack_.back();
      stack_.pop_back();
      if (when >= p_.end()) continue;
      for (int a : net.out[here]) {
        const int head = net.head[a];
        if (!open_[arc_slot(a, when)] || visited_[head]) continue;
        if (p_.is_destination(head)) return true;
        uint32_t& mark = seen_[slot(head, when + 1)];
        if (mark == stamp_) continue;
        mark = stamp_;
        stack_.push_back({head, when + 1});
      }
    }
    return false;
  }

  // The open moves out of `head` at time t into cells the walk has not entered (nor `from`,
  // which it is about to leave for head).
  int onward_moves(int from, int head, int t) const {
    if (t >= p_.end()) return 0;
    int count = 0;
    for (int b : p_.network().out[head]) {
      const int next = p_.network().head[b];
      count += open_[arc_slot(b, t)] && !visited_[next] && next != from;
    }
    return count;
  }

  // Cheapest bound first. With Warnsdorff's rule, the moves that meet the target (as cheap as
  // any walk can be) go first to the head with the fewest onward moves, then to the highest
  // value: on the plateaus of equally cheap walks a long simple walk is found by keeping to the
  // edge of what it has left open.
  void order(Child* children, int count) const {
    if (!warnsdorff_) {
      std::stable_sort(children, children + count,
                       [](const Child& x, const Child& y) { return x.bound < y.bound; });
      return;
    }
    const auto key = [this](const Child& c) { return std::max(c.bound, target_); };
    std::stable_sort(children, children + count, [&](const Child& x, const Child& y) {
      if (key(x) != key(y)) return key(x) < key(y);
      return x.onward != y.onward ? x.onward < y.onward : x.value > y.value;
    });
  }

  // Extends the simple walk in path_ (on `cell` at time t, entered by `came`, with `mask` and
  // cost g so far) by every move that could still beat the best walk, cheapest bound first.
  void extend(int cell, int t, int came, int mask, double g) {
    if (stopped_) return;
    if (++nodes_ > budget_) {
      stopped_ = true;
      return;
    }
    if (t > p_.t0() && !can_finish(cell, t)) return;  // boxed in by its own walk
    const Network& net = p_.network();
    std::array<Child, kActionCount> children{};
    int count = 0;
    if (t < p_.end() && p_.may_leave(cell, t)) {
      for (int a : net.out[cell]) {
        const int head = net.head[a];
        if (!p_.on_walk(head, t + 1) || !dp_.follows(a, came)) continue;
        const bool ends = p_.terminal(head, mask);
        if (visited_[head] && !ends) continue;
        const int next_mask = p_.enter(head, t + 1, mask).first;
        const double c = p_.walk_cost(head, t + 1);
        const double after = ends ? 0.0
                                  : dp_.backward(head, t + 1, dp_.came_by(a), next_mask) -
                                        (credit_left_ - p_.credit(head));
        const double bound = g + c + after + p_.unlinked_floor();
        if (!(bound < cutoff())) continue;
        if (bound > threshold_) {
          exceeded_ = true;  // a walk beyond this round's threshold
          continue;
        }
        const int onward = warnsdorff_ && !ends ? onward_moves(cell, head, t + 1) : 0;
        const double value = move_values_ ? (*move_values_)[arc_slot(a, t)] : 0.0;
        children[count++] = {bound, onward, value, c, a, next_mask, ends};
      }
    }
    order(children.data(), count);
    for (int k = 0; k < count && !stopped_; ++k) {
      const Child& child = children[k];
      if (!(child.bound < cutoff())) break;
      const int head = net.head[child.arc];
      path_.push_back(head);
      if (child.ends) {
        best_.cells = path_;
        best_.objective = child.bound;
        found_ = true;
        stopped_ = best_.objective <= target_;  // meets the bound: optimal
      } else {
        visited_[head] = 1;
        credit_left_ -= p_.credit(head);
        extend(head, t + 1, net.action[child.arc], child.mask, g + child.cost);
        credit_left_ += p_.credit(head);
        visited_[head] = 0;
      }
      path_.pop_back();
    }
  }

  const Dp& dp_;
  const Problem& p_;
  int64_t budget_;
  bool warnsdorff_;
  const std::vector<double>* move_values_;  // by arc slot, or nullptr
  int64_t nodes_ = 0;
  bool stopped_ = false;
  bool exceeded_ = false;
  bool found_ = false;  // a walk of this search's own (not the known one)
  double target_ = 0;
  double threshold_ = 0;
  double credit_left_ = 0;  // the credits of the cells the walk has not entered
  std::vector<uint8_t> visited_;
  std::vector<int> path_;
  Walk best_;
  std::vector<uint8_t> open_;   // by arc slot
  std::vector<uint32_t> seen_;  // by (cell, time) slot: the stamp of the last check that saw it
  uint32_t stamp_ = 0;
  std::vector<std::pair<int, int>> stack_;
};

}  // namespace

SimpleWalkSearch best_simple_walk(const Dp& dp, int64_t node_budget) {
  CASEVAC_ASSERT(!dp.problem().revisits());
  SimpleWalkSearch result;
  if (dp.bound() == kInfinity) {
    result.exhaustive = true;  // no walk at all
    return result;
  }
  if (dp.walk_is_plan()) {
    result.walk = dp.walk();
    result.exhaustive = true;
    return result;
  }
  return Search(dp, node_budget, nullptr, -kInfinity, false, nullptr).run();
}

SimpleWalkSearch better_simple_walk(const Dp& dp, int64_t node_budget, const Walk& known,
                                    double lower_bound, const std::vector<double>* move_values) {
  CASEVAC_ASSERT(!dp.problem().revisits() && dp.bound() < kInfinity);
  return Search(dp, node_budget, &known, lower_bound, true, move_values).run();
}

}  // namespace casevac::walks
