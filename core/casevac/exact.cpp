#include "casevac/exact.h"

#include <algorithm>
#include <cmath>

namespace casevac {
namespace {

constexpr double kMinusInfinity = -std::numeric_limits<double>::infinity();

// A value within this relative distance of the best counts as a tie (lowest action id wins).
constexpr double kTieTolerance = 1e-9;

// Expected one-step value of `action`: reward plus `values` of the next state.
double action_value(const ExactModel& model, int state, Action action,
                    const std::vector<double>& values) {
  double q = 0;
  for (const auto& t : model.transitions(state, action)) {
    q += t.probability * (t.reward + (t.next >= 0 ? values[t.next] : 0.0));
  }
  return q;
}

// The best legal action (lowest id among near-ties) and its value.
std::pair<Action, double> best_action(const ExactModel& model, int state,
                                      const std::vector<double>& values) {
  std::array<double, kActionCount> q{};
  double best = kMinusInfinity;
  for (Action a : kActions) {
    if (!model.legal(state, a)) continue;
    q[static_cast<int>(a)] = action_value(model, state, a, values);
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

// Gauss-Seidel sweeps of `update` (returning a state's new value) until no value moves more
// than the tolerance; returns the number of sweeps or an error.
template <class Update>
Result<int> sweep_to_convergence(int state_count, std::vector<double>& values,
                                 const ExactOptions& options, const char* what, Update&& update) {
  for (int sweep = 1; sweep <= options.max_sweeps; ++sweep) {
    double delta = 0;
    double scale = 1;
    for (int s = 0; s < state_count; ++s) {
      const double v = update(s);
      if (v == kMinusInfinity) continue;
      delta = std::max(delta, std::abs(v - values[s]));
      scale = std::max(scale, std::abs(v));
      values[s] = v;
    }
    if (delta <= options.tolerance * scale) return sweep;
  }
  return Error{ErrorCode::kNotConverged, std::string(what) + " did not converge within " +
                                             std::to_string(options.max_sweeps) + " sweeps"};
}

// States from which the policy may play forever: those that can reach a state from which no
// game end is reachable.
std::vector<bool> may_run_forever(const ExactModel& model, const ExactPolicy& policy) {
  const int n = model.state_count();
  std::vector<std::vector<int>> predecessors(n);
  std::vector<bool> reaches_end(n, false);
  for (int s = 0; s < n; ++s) {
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
    for (int s = 0; s < n; ++s) {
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
  std::vector<bool> forever(n);
  for (int s = 0; s < n; ++s) forever[s] = !reaches_end[s];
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

// 1 for a transition that ends the game (in success, when `success_only`), else 0.
double end_term(const ExactModel::Transition& t, bool success_only) {
  if (t.next >= 0) return 0.0;
  return !success_only || t.status == Status::kSuccess ? 1.0 : 0.0;
}

Result<PolicyEvaluation> evaluate(const ExactModel& model, const ExactPolicy& policy,
                                  const ExactOptions& options) {
  const int n = model.state_count();
  const int start = model.start();
  PolicyEvaluation result;
  if (model.horizon()) {
    const int horizon = *model.horizon();
    auto expectation = [&](auto&& per_transition) {
      return backward_induction(n, horizon, [&](int t, int s, const std::vector<double>& next) {
        double sum = 0;
        for (const auto& tr : model.transitions(s, policy.at(s, t, n))) {
          sum += tr.probability * (per_transition(tr) + (tr.next >= 0 ? next[tr.next] : 0.0));
        }
        return sum;
      });
    };
    result.expected_return = expectation([](const auto& tr) { return double(tr.reward); })[start];
    result.success_probability =
        expectation([](const auto& tr) { return end_term(tr, true); })[start];
    result.termination_probability = 1.0;  // the cap ends every game
    result.always_terminates = true;
    return result;
  }
  const std::vector<bool> forever = may_run_forever(model, policy);
  auto fixed_point = [&](auto&& per_transition, const char* what,
                         bool skip_forever) -> Result<std::vector<double>> {
    std::vector<double> values(n, 0.0);
    CASEVAC_CHECK_OK(sweep_to_convergence(n, values, options, what, [&](int s) {
      if (skip_forever && forever[s]) return kMinusInfinity;
      double sum = 0;
      for (const auto& tr : model.transitions(s, policy.at(s, 0, n))) {
        sum += tr.probability * (per_transition(tr) + (tr.next >= 0 ? values[tr.next] : 0.0));
      }
      return sum;
    }));
    return values;
  };
  CASEVAC_TRY(const auto success,
              fixed_point([](const auto& tr) { return end_term(tr, true); },
                          "success-probability evaluation", false));
  CASEVAC_TRY(const auto end, fixed_point([](const auto& tr) { return end_term(tr, false); },
                                          "termination-probability evaluation", false));
  result.success_probability = success[start];
  result.termination_probability = end[start];
  result.always_terminates = !forever[start];
  if (!result.always_terminates) {
    result.expected_return = kMinusInfinity;
    return result;
  }
  CASEVAC_TRY(const auto values,
              fixed_point([](const auto& tr) { return double(tr.reward); }, "policy evaluation",
                          true));
  result.expected_return = values[start];
  return result;
}

}  // namespace

Result<ExactModel> ExactModel::build(const Scenario& scenario, const Rules& rules,
                                     const ExactOptions& options) {
  CASEVAC_CHECK_OK(check_rules(scenario, rules));
  if (rules.lose_below_score) {
    return invalid_input(
        "rules.lose_below_score: the exact model cannot represent a score cutoff (the score "
        "would have to be part of the state)");
  }
  ExactModel model;
  model.scenario_ = scenario;
  model.rules_ = rules;
  model.cells_ = scenario.grid().cell_count();
  int64_t joint = 1;
  for (int k = 0; k < scenario.adversary_count(); ++k) {
    joint *= static_cast<int64_t>(scenario.patrol(k).territory().size());
  }
  const int64_t states = (int64_t{1} << scenario.reward_count()) * joint * model.cells_;
  if (states > options.max_states) {
    return Error{ErrorCode::kLimitExceeded,
                 "the exact model of '" + scenario.name() + "' has " + std::to_string(states) +
                     " states, more than the limit of " + std::to_string(options.max_states)};
  }
  model.joint_positions_ = static_cast<int>(joint);
  model.state_count_ = static_cast<int>(states);
  model.legal_mask_.resize(model.cells_);
  for (int cell = 0; cell < model.cells_; ++cell) {
    model.legal_mask_[cell] = scenario.grid().legal_action_mask(cell);
  }
  Rules uncapped = rules;  // truncation is handled by backward induction over t
  uncapped.step_cap.reset();
  model.offsets_.reserve(static_cast<std::size_t>(states) * kActionCount + 1);
  model.offsets_.push_back(0);
  for (int s = 0; s < model.state_count_; ++s) {
    const State state = model.state_at(s);
    for (Action a : kActions) {
      if (model.legal(s, a)) {
        for (const Outcome& o : next_state_distribution(scenario, uncapped, state, a)) {
          const bool ends = o.result.terminated;
          model.transitions_.push_back({ends ? -1 : model.index_of(o.result.next), o.result.reward,
                                        o.probability, o.result.next.status});
        }
        if (static_cast<int64_t>(model.transitions_.size()) > options.max_transitions) {
          return Error{ErrorCode::kLimitExceeded,
                       "the exact model of '" + scenario.name() + "' needs more than " +
                           std::to_string(options.max_transitions) + " transitions"};
        }
      }
      model.offsets_.push_back(model.transitions_.size());
    }
  }
  model.start_ = model.index_of(initial_state(scenario));
  return model;
}

int ExactModel::index_of(const State& state) const {
  int joint = 0;
  int radix = 1;
  for (int k = 0; k < scenario_.adversary_count(); ++k) {
    const Patrol& patrol = scenario_.patrol(k);
    joint += patrol.position(state.adversaries[k]) * radix;
    radix *= static_cast<int>(patrol.territory().size());
  }
  return (static_cast<int>(state.collected) * joint_positions_ + joint) * cells_ + state.agent;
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
    CASEVAC_TRY(solution.sweeps,
                sweep_to_convergence(n, solution.values, options, "value iteration", [&](int s) {
                  return best_action(model, s, solution.values).second;
                }));
    solution.policy.actions.resize(n);
    for (int s = 0; s < n; ++s) solution.policy.actions[s] = best_action(model, s, solution.values).first;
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
      return invalid_input("policy: illegal action '" + std::string(action_name(policy[s])) +
                           "' at " + to_string(model.scenario().grid().cell(s % model.scenario().grid().cell_count())));
    }
  }
  ExactPolicy stationary{{policy.begin(), policy.end()}, false};
  return evaluate(model, stationary, options);
}

}  // namespace casevac
