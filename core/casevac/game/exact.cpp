#include "casevac/game/exact.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace casevac {
namespace {

constexpr double kMinusInfinity = -std::numeric_limits<double>::infinity();

// A value within this relative distance of the best counts as a tie (lowest action id wins).
constexpr double kTieTolerance = 1e-9;

// What a policy evaluation accumulates along a transition: an immediate term, and whether the
// value of the next state is added (a quantity that stops counting at some event does not).
struct Term {
  double now;
  bool continues;
};

Term success_term(const ExactModel::Transition& t) {
  return {t.next < 0 && t.status == Status::kSuccess ? 1.0 : 0.0, true};
}
Term end_term(const ExactModel::Transition& t) {
  return {t.next < 0 ? 1.0 : 0.0, true};
}
Term reward_term(const ExactModel::Transition& t) {
  const bool collected = (t.events & kEventCollected) != 0;
  return {collected ? 1.0 : 0.0, !collected};
}
Term return_term(const ExactModel::Transition& t) {
  return {double(t.reward), true};
}

// sum over the policy's transitions from s of p * (term.now + [continues] values[next]).
template <class TermOf>
double expectation(const ExactModel& model, Action action, int s, const std::vector<double>& values,
                   TermOf&& term_of) {
  double sum = 0;
  for (const auto& tr : model.transitions(s, action)) {
    const Term term = term_of(tr);
    sum += tr.probability * (term.now + (term.continues && tr.next >= 0 ? values[tr.next] : 0.0));
  }
  return sum;
}

// The best legal action (lowest id among near-ties) and its value.
std::pair<Action, double> best_action(const ExactModel& model, int state,
                                      const std::vector<double>& values) {
  std::array<double, kActionCount> q{};
  double best = kMinusInfinity;
  for (Action a : kActions) {
    if (!model.legal(state, a)) continue;
    q[static_cast<int>(a)] = expectation(model, a, state, values, return_term);
    best = std::max(best, q[static_cast<int>(a)]);
  }
  for (Action a : kActions) {
    if (model.legal(state, a) &&
        q[static_cast<int>(a)] >= best - kTieTolerance * (1.0 + std::abs(best))) {
      return {a, best};
    }
  }
  CASEVAC_ASSERT(false);
  return {Action::kUp, best};
}

// Gauss-Seidel sweeps of `update` (a state's new value) over `states` until no value moves more
// than the tolerance; returns the number of sweeps or an error.
template <class Update>
Result<int> sweep_to_convergence(std::span<const int> states, std::vector<double>& values,
                                 const ExactOptions& options, const char* what, Update&& update) {
  for (int sweep = 1; sweep <= options.max_sweeps; ++sweep) {
    double delta = 0;
    double scale = 1;
    for (int s : states) {
      const double v = update(s);
      delta = std::max(delta, std::abs(v - values[s]));
      scale = std::max(scale, std::abs(v));
      values[s] = v;
    }
    if (delta <= options.tolerance * scale) return sweep;
  }
  return Error{ErrorCode::kNotConverged, std::string(what) + " did not converge within " +
                                             std::to_string(options.max_sweeps) + " sweeps"};
}

std::vector<int> all_states(int count) {
  std::vector<int> states(count);
  for (int s = 0; s < count; ++s) states[s] = s;
  return states;
}

// The states a stationary policy reaches from the start with positive probability, ascending.
std::vector<int> reachable_states(const ExactModel& model, const ExactPolicy& policy) {
  std::vector<bool> seen(model.state_count(), false);
  std::vector<int> frontier{model.start()};
  seen[model.start()] = true;
  std::vector<int> reached;
  while (!frontier.empty()) {
    const int s = frontier.back();
    frontier.pop_back();
    reached.push_back(s);
    for (const auto& t : model.transitions(s, policy.at(s, 0, model.state_count()))) {
      if (t.next >= 0 && t.probability > 0 && !seen[t.next]) {
        seen[t.next] = true;
        frontier.push_back(t.next);
      }
    }
  }
  std::sort(reached.begin(), reached.end());
  return reached;
}

// Among `states` (closed under the policy), those from which the game may go on forever: those
// that can reach a state from which no end of the game is reachable.
std::vector<bool> may_run_forever(const ExactModel& model, const ExactPolicy& policy,
                                  std::span<const int> states) {
  const int n = model.state_count();
  std::vector<std::vector<int>> predecessors(n);
  std::vector<bool> reaches_end(n, false);
  for (int s : states) {
    for (const auto& t : model.transitions(s, policy.at(s, 0, n))) {
      if (t.probability <= 0) continue;
      if (t.next < 0) {
        reaches_end[s] = true;
      } else {
        predecessors[t.next].push_back(s);
      }
    }
  }
  auto spread = [&](std::vector<bool>& marked) {
    std::vector<int> frontier;
    for (int s : states) {
      if (marked[s]) frontier.push_back(s);
    }
    while (!frontier.empty()) {
      const int s = frontier.back();
      frontier.pop_back();
      for (int p : predecessors[s]) {
        if (!marked[p]) {
          marked[p] = true;
          frontier.push_back(p);
        }
      }
    }
  };
  spread(reaches_end);
  std::vector<bool> forever(n, false);
  for (int s : states) forever[s] = !reaches_end[s];
  spread(forever);
  return forever;
}

// Backward induction over t = horizon-1 .. 0 of `value(t, s, next_values)`; returns values at t=0.
template <class Value>
std::vector<double> backward_induction(int state_count, int horizon, Value&& value) {
  std::vector<double> next(state_count, 0.0);
  std::vector<double> current(state_count, 0.0);
  for (int t = horizon - 1; t >= 0; --t) {
    for (int s = 0; s < state_count; ++s) current[s] = value(t, s, next);
    std::swap(next, current);
  }
  return next;
}

PolicyEvaluation evaluate_with_horizon(const ExactModel& model, const ExactPolicy& policy) {
  const int n = model.state_count();
  const int horizon = *model.horizon();
  auto value_of = [&](auto&& term_of) {
    return backward_induction(n, horizon, [&](int t, int s, const std::vector<double>& next) {
      return expectation(model, policy.at(s, t, n), s, next, term_of);
    })[model.start()];
  };
  PolicyEvaluation result;
  result.expected_return = value_of(return_term);
  result.success_probability = value_of(success_term);
  result.reward_probability = model.scenario().reward_count() > 0 ? value_of(reward_term) : 0.0;
  result.termination_probability = 1.0;  // the cap ends every game
  result.always_terminates = true;
  return result;
}

// The probability that the game ends, from the start. From a state that cannot reach a
// never-ending part of the chain the game ends with probability 1 (a finite chain); sweeps run
// only over the states that can (so a loop that leaks out slowly does not hold them up).
Result<double> termination_probability(const ExactModel& model, const ExactPolicy& policy,
                                       std::span<const int> states,
                                       const std::vector<bool>& forever,
                                       const ExactOptions& options) {
  const int n = model.state_count();
  if (!forever[model.start()]) return 1.0;
  std::vector<double> values(n, 1.0);
  std::vector<int> open;
  for (int s : states) {
    if (forever[s]) {
      open.push_back(s);
      values[s] = 0.0;
    }
  }
  CASEVAC_CHECK_OK(sweep_to_convergence(
      open, values, options, "termination-probability evaluation",
      [&](int s) { return expectation(model, policy.at(s, 0, n), s, values, end_term); }));
  return values[model.start()];
}

Result<PolicyEvaluation> evaluate(const ExactModel& model, const ExactPolicy& policy,
                                  const ExactOptions& options) {
  if (model.horizon()) return evaluate_with_horizon(model, policy);
  const int n = model.state_count();
  const std::vector<int> states = reachable_states(model, policy);
  const std::vector<bool> forever = may_run_forever(model, policy, states);
  auto fixed_point = [&](auto&& term_of, std::span<const int> over,
                         const char* what) -> Result<double> {
    std::vector<double> values(n, 0.0);
    CASEVAC_CHECK_OK(sweep_to_convergence(over, values, options, what, [&](int s) {
      return expectation(model, policy.at(s, 0, n), s, values, term_of);
    }));
    return values[model.start()];
  };
  PolicyEvaluation result;
  CASEVAC_TRY(result.success_probability,
              fixed_point(success_term, states, "success-probability evaluation"));
  CASEVAC_TRY(result.termination_probability,
              termination_probability(model, policy, states, forever, options));
  if (model.scenario().reward_count() > 0) {
    CASEVAC_TRY(result.reward_probability,
                fixed_point(reward_term, states, "reward-probability evaluation"));
  }
  result.always_terminates = !forever[model.start()];
  if (!result.always_terminates) {
    result.expected_return = kMinusInfinity;
    return result;
  }
  CASEVAC_TRY(result.expected_return, fixed_point(return_term, states, "policy evaluation"));
  return result;
}

}  // namespace

uint64_t saturating_times(uint64_t a, uint64_t b) {
  uint64_t product = 0;
  return __builtin_mul_overflow(a, b, &product) ? kSaturated : product;
}

uint64_t saturating_plus(uint64_t a, uint64_t b) {
  return a > kSaturated - b ? kSaturated : a + b;
}

std::string count_text(uint64_t count) {
  return count == kSaturated ? "more than " + std::to_string(kSaturated) : std::to_string(count);
}

namespace {

// The adversaries' joint positions, and their joint outcomes summed over every joint position
// (the transitions of one UAV cell, move and collected mask).
struct Joint {
  uint64_t positions = 1;
  uint64_t outcomes = 1;
};

Joint joint_of(const Scenario& scenario, const Rules& rules) {
  Joint joint;
  for (int k = 0; k < scenario.adversary_count(); ++k) {
    const Patrol& patrol = scenario.patrol(k);
    uint64_t moves = 0;
    for (int cell : patrol.territory())
      moves += static_cast<uint64_t>(adversary_moves(patrol, cell).count);
    joint.positions = saturating_times(joint.positions, patrol.territory().size());
    joint.outcomes = saturating_times(joint.outcomes, moves);
  }
  if (shares_random_coin(scenario, rules)) joint.outcomes = saturating_times(joint.positions, 2);
  return joint;
}

}  // namespace

std::string memory_text(uint64_t bytes) {
  if (bytes == kSaturated) return "more than 16 EiB";
  if (bytes < (uint64_t{1} << 20)) return std::to_string(bytes) + " bytes";
  const bool gib = bytes >= (uint64_t{1} << 30);
  char text[32];
  std::snprintf(text, sizeof text, "%.1f %s",
                static_cast<double>(bytes) / static_cast<double>(uint64_t{1} << (gib ? 30 : 20)),
                gib ? "GiB" : "MiB");
  return text;
}

ExactSize exact_size(const Scenario& scenario, const Rules& rules) {
  const uint64_t masks = uint64_t{1} << scenario.reward_count();
  const Joint joint = joint_of(scenario, rules);
  uint64_t moves = 0;  // legal UAV moves summed over the cells
  for (int cell = 0; cell < scenario.grid().cell_count(); ++cell) {
    moves += static_cast<uint64_t>(action_count(scenario.legal_actions(cell)));
  }
  ExactSize size;
  size.states = game_state_count(scenario);
  size.transitions = saturating_times(saturating_times(masks, moves), joint.outcomes);
  size.horizon = rules.step_cap ? static_cast<uint64_t>(*rules.step_cap) : 0;
  size.bytes = saturating_plus(
      saturating_plus(saturating_times(size.states, kExactBytesPerState),
                      saturating_times(size.transitions, kExactBytesPerTransition)),
      saturating_times(saturating_times(size.states, size.horizon), kExactBytesPerTimedState));
  return size;
}

uint64_t game_state_count(const Scenario& scenario) {
  uint64_t states = saturating_times(uint64_t{1} << scenario.reward_count(),
                                     static_cast<uint64_t>(scenario.grid().cell_count()));
  for (int k = 0; k < scenario.adversary_count(); ++k) {
    states = saturating_times(states, scenario.patrol(k).territory().size());
  }
  return states;
}

int game_state_index(const Scenario& scenario, uint32_t collected, int agent,
                     const AdversaryCells& adversaries) {
  int joint = 0;
  int radix = 1;
  for (int k = 0; k < scenario.adversary_count(); ++k) {
    const Patrol& patrol = scenario.patrol(k);
    joint += patrol.position(adversaries[k]) * radix;
    radix *= static_cast<int>(patrol.territory().size());
  }
  return (static_cast<int>(collected) * radix + joint) * scenario.grid().cell_count() + agent;
}

Result<ExactModel> ExactModel::build(const Scenario& scenario, const Rules& rules,
                                     const ExactOptions& options) {
  CASEVAC_CHECK_OK(check_rules(scenario, rules));
  if (rules.lose_below_score) {
    return invalid_input(
        "rules.lose_below_score: the exact model cannot represent a score cutoff (the score "
        "would have to be part of the state)");
  }
  const ExactSize size = exact_size(scenario, rules);
  const bool indexable = size.states <= static_cast<uint64_t>(std::numeric_limits<int32_t>::max());
  if (size.bytes > options.max_bytes || !indexable) {
    return Error{
        ErrorCode::kLimitExceeded,
        "the exact model of " + in_quotes(scenario.name()) + " has " + count_text(size.states) +
            " states and " + count_text(size.transitions) + " transitions" +
            (size.horizon > 0 ? " over " + std::to_string(size.horizon) + " steps" : "") + ", " +
            memory_text(size.bytes) + ", more than the limit of " +
            (size.bytes > options.max_bytes ? memory_text(options.max_bytes) : "2^31-1 states") +
            " (states = cells x territory sizes x 2^rewards); to fit, use a smaller "
            "grid, fewer rewards, fewer or smaller territories or a lower step_cap"};
  }
  ExactModel model;
  model.scenario_ = scenario;
  model.rules_ = rules;
  model.cells_ = scenario.grid().cell_count();
  model.joint_positions_ = static_cast<int>(joint_of(scenario, rules).positions);
  model.state_count_ = static_cast<int>(size.states);
  Rules uncapped = rules;  // truncation is handled by backward induction over t
  uncapped.step_cap.reset();
  model.offsets_.reserve(static_cast<std::size_t>(size.states) * kActionCount + 1);
  model.transitions_.reserve(static_cast<std::size_t>(size.transitions));
  model.offsets_.push_back(0);
  for (int s = 0; s < model.state_count_; ++s) {
    const State state = model.state_at(s);
    for (Action a : kActions) {
      if (model.legal(s, a)) {
        for (const Outcome& o : next_state_distribution(scenario, uncapped, state, a)) {
          const bool ends = o.result.terminated;
          model.transitions_.push_back({ends ? -1 : model.index_of(o.result.next), o.result.reward,
                                        o.probability, o.result.next.status, o.result.events});
        }
      }
      model.offsets_.push_back(model.transitions_.size());
    }
  }
  model.start_ = model.index_of(initial_state(scenario));
  return model;
}

int ExactModel::index_of(const State& state) const {
  return game_state_index(scenario_, state.collected, state.agent, state.adversaries);
}

State ExactModel::state_at(int index) const {
  State state;
  state.agent = static_cast<int16_t>(index % cells_);
  int rest = index / cells_;
  int joint = rest % joint_positions_;
  state.collected = static_cast<uint32_t>(rest / joint_positions_);
  for (int k = 0; k < scenario_.adversary_count(); ++k) {
    const auto& territory = scenario_.patrol(k).territory();
    const int size = static_cast<int>(territory.size());
    state.adversaries[k] = static_cast<int16_t>(territory[joint % size]);
    joint /= size;
  }
  return state;
}

Result<ExactSolution> solve_optimum(const ExactModel& model, const ExactOptions& options) {
  const int n = model.state_count();
  ExactSolution solution;
  if (model.horizon()) {
    const int horizon = *model.horizon();
    solution.policy.time_dependent = true;
    solution.policy.actions.resize(static_cast<std::size_t>(horizon) * n);
    solution.values = backward_induction(n, horizon, [&](int t, int s, const auto& next) {
      const auto [action, value] = best_action(model, s, next);
      solution.policy.actions[static_cast<std::size_t>(t) * n + s] = action;
      return value;
    });
    solution.sweeps = horizon;
  } else {
    solution.values.assign(n, 0.0);
    CASEVAC_TRY(
        solution.sweeps,
        sweep_to_convergence(all_states(n), solution.values, options, "value iteration",
                             [&](int s) { return best_action(model, s, solution.values).second; }));
    solution.policy.actions.resize(n);
    for (int s = 0; s < n; ++s)
      solution.policy.actions[s] = best_action(model, s, solution.values).first;
  }
  solution.expected_return = solution.values[model.start()];
  CASEVAC_TRY(const PolicyEvaluation evaluation, evaluate(model, solution.policy, options));
  solution.success_probability = evaluation.success_probability;
  return solution;
}

Result<PolicyEvaluation> evaluate_policy(const ExactModel& model, std::span<const Action> policy,
                                         const ExactOptions& options) {
  if (policy.size() != static_cast<std::size_t>(model.state_count())) {
    return invalid_input("policy: has " + std::to_string(policy.size()) + " actions, the model " +
                         std::to_string(model.state_count()) + " states");
  }
  for (int s = 0; s < model.state_count(); ++s) {
    if (!model.legal(s, policy[s])) {
      return invalid_input(
          "policy: illegal action '" + std::string(action_name(policy[s])) + "' at " +
          to_string(model.scenario().grid().cell(s % model.scenario().grid().cell_count())));
    }
  }
  ExactPolicy stationary{{policy.begin(), policy.end()}, false};
  return evaluate(model, stationary, options);
}

}  // namespace casevac
