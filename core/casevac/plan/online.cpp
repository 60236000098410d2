// Online optimization: profiles, the planner and one replication (spec 5.3).
#include "casevac/plan/online.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>

namespace casevac {

OnlineConfig reference_online_config(const Scenario& scenario) {
  OnlineConfig config;  // the defaults are the authors' code
  const int n = scenario.size();
  const bool random_notebook = scenario.is_stochastic() && scenario.adversary_count() > 1;
  config.horizon = n * n + (random_notebook ? 10 : 0);  // O4
  return config;
}

OnlineConfig paper_online_config(const Scenario& scenario) {
  const int n = scenario.size();
  OnlineConfig config;
  config.formulation = OnlineFormulation::kWholeRoute;
  config.planning_reward = std::nullopt;
  config.time_offset = 0;
  config.horizon_rule = HorizonRule::kRelative;
  config.horizon = 2 * n;
  config.observed = ObservedAdversaries::kEach;
  config.refresh_estimate = true;
  config.early_exit = EarlyExit::kEndAsLoss;
  config.step_cap = 4 * n * n;
  return config;
}

OnlineConfig online_config(Profile profile, const Scenario& scenario) {
  return profile == Profile::kReference ? reference_online_config(scenario)
                                        : paper_online_config(scenario);
}

Result<Ok> check_online_config(const OnlineConfig& config) {
  if (!std::isfinite(config.phi) || config.phi < 0) {
    return invalid_input("online.phi: must be a finite number >= 0");
  }
  if (config.planning_reward && *config.planning_reward < 0) {
    return invalid_input("online.planning_reward: must be >= 0");
  }
  if (config.horizon < (config.horizon_rule == HorizonRule::kAbsolute ? 1 : 0)) {
    return invalid_input("online.horizon: must be >= 1 (absolute) or >= 0 (relative)");
  }
  if (config.observations < 0) return invalid_input("online.observations: must be >= 0");
  if (config.step_cap && *config.step_cap < 1) {
    return invalid_input("online.step_cap: must be >= 1");
  }
  if (!(config.solve.time_limit_seconds > 0)) {
    return invalid_input("online.solve.time_limit_seconds: must be > 0");
  }
  if (!(config.solve.relative_gap >= 0)) {
    return invalid_input("online.solve.relative_gap: must be >= 0");
  }
  return Ok{};
}

Rules online_rules(const Scenario& scenario, const OnlineConfig& config) {
  Rules rules = default_rules(scenario);
  rules.early_exit = config.early_exit;
  if (config.step_cap)
    rules.step_cap = std::min(rules.step_cap.value_or(*config.step_cap), *config.step_cap);
  return rules;
}

OnlinePlanner::OnlinePlanner(const Scenario& scenario, OnlineConfig config,
                             TransitionEstimate estimate)
    : scenario_(&scenario), config_(std::move(config)), estimate_(std::move(estimate)) {
  CASEVAC_ASSERT(check_online_config(config_).ok());
  CASEVAC_ASSERT(static_cast<int>(estimate_.counts.size()) == scenario.adversary_count());
}

namespace {

// Without any plan at the relaxation's bound, a first plan on walks at most this many moves
// longer than the shortest gives the bound.
constexpr int kFirstDetour = 4;

}  // namespace

SolveResult OnlinePlanner::solve_model(const State& state, const OnlineModel& model,
                                       const SolveOptions& options, PlanStats& stats) {
  if (model_observer_) model_observer_(state, model);
  SolveResult solved = solve_mip(model.mip, options);
  stats.status = solved.status;
  stats.rows = model.mip.row_count();
  stats.columns = model.mip.column_count();
  stats.nonzeros = model.mip.nonzero_count();
  stats.nodes += solved.nodes;
  stats.seconds += solved.seconds;
  stats.objective = solved.objective;
  stats.latest_arrival = model.latest_arrival;
  ++stats.solves;
  return solved;
}

namespace {

// The walk a solution takes: from (t0, `start`) along the arcs at 1, until no arc leaves.
std::vector<std::pair<int, int>> solved_walk(const OnlineModel& model, const SolveResult& solved,
                                             int start) {
  std::map<std::pair<int, int>, int> next;  // (t, from) -> to
  for (const OnlineModel::ArcColumn& arc : model.arcs) {
    if (solved.values[arc.column] > 0.5) next.emplace(std::pair{arc.t, arc.from}, arc.to);
  }
  std::vector<std::pair<int, int>> walk{{model.t0, start}};
  for (auto it = next.find({model.t0, start}); it != next.end();
       it = next.find({walk.back().first, walk.back().second})) {
    walk.emplace_back(walk.back().first + 1, it->second);
  }
  return walk;
}

}  // namespace

Plan OnlinePlanner::plan(const State& state) {
  Plan plan;
  ModelOptions options;
  options.with_names = model_observer_names_;
  const bool bounding = config_.prune && config_.prune_by_bound;
  options.bound_by_relaxation = bounding;  // plans at the relaxation's bound are optimal
  OnlineModel model = build_online_model(*scenario_, config_, estimate_, state, options);
  const double lower = model.relaxation_bound;
  const double at_lower = lower + 1e-7 * std::max(1.0, std::abs(lower));
  SolveOptions until_lower = config_.solve;
  if (bounding && lower < kInfinity) until_lower.objective_target = at_lower;
  SolveResult solved = solve_model(state, model, until_lower, plan.stats);
  const bool at_bound =
      solved.has_solution() && solved.objective <= at_lower &&
      (solved.status == SolveStatus::kOptimal || solved.status == SolveStatus::kFeasible);
  if (at_bound) plan.stats.status = SolveStatus::kOptimal;  // no plan can cost less
  if (bounding && !at_bound && lower < kInfinity) {
    options.bound_by_relaxation = false;
    bool proven = false;
    if (!solved.has_solution()) {  // no plan reaches the bound: find one on a short horizon
      options.max_detour = kFirstDetour;
      model = build_online_model(*scenario_, config_, estimate_, state, options);
      solved = solve_model(state, model, config_.solve, plan.stats);
      options.max_detour.reset();
      proven = model.latest_arrival == model.horizon_end;  // that was the whole horizon
    }
    if (!proven) {  // every plan that could beat the one found (or all, without one)
      if (solved.status == SolveStatus::kOptimal) options.bound = solved.objective;
      model = build_online_model(*scenario_, config_, estimate_, state, options);
      solved = solve_model(state, model, config_.solve, plan.stats);
    }
  }
  if (solved.has_solution()) {
    for (Action a : kActions) {
      const int column = model.first_move[static_cast<int>(a)];
      if (column >= 0 && solved.values[column] > 0.5) plan.action = a;  // values are rounded
    }
    if (!plan.action) plan.message = "the plan has no move out of the current cell";
    plan.path = solved_walk(model, solved, state.agent);
  } else if (solved.status == SolveStatus::kInfeasible) {
    plan.message =
        "no plan reaches the destination by the horizon's end (t0 = " + std::to_string(model.t0) +
        ", T = " + std::to_string(model.horizon_end) + ")";
  } else if (solved.status == SolveStatus::kTimeLimit) {
    plan.message = "the time limit stopped the solver before it found a plan";
  } else {
    plan.message = solved.message;
  }
  last_plan_ = plan;
  return plan;
}

Action OnlinePlanner::act(const State& state, Rng& /*rng*/) {
  const Plan chosen = plan(state);
  if (chosen.action) return *chosen.action;
  const uint8_t mask = legal_action_mask(*scenario_, state);
  for (Action a : kActions) {
    if ((mask >> static_cast<int>(a)) & 1) return a;
  }
  CASEVAC_ASSERT(false);
  return Action::kUp;
}

void OnlinePlanner::observe(const State& before, Action /*action*/, const StepResult& result) {
  if (!config_.refresh_estimate) return;
  for (int k = 0; k < scenario_->adversary_count(); ++k) {
    estimate_.observe(*scenario_, k, before.adversaries[k], result.next.adversaries[k]);
  }
}

std::string_view replication_outcome_name(ReplicationOutcome outcome) {
  static constexpr std::array<std::string_view, 6> kNames{
      "success", "captured", "failed", "truncated", "infeasible", "solver_error"};
  return kNames[static_cast<int>(outcome)];
}

ReplicationOutcome no_plan_outcome(const Plan& plan) {
  return plan.stats.status == SolveStatus::kInfeasible ? ReplicationOutcome::kInfeasible
                                                       : ReplicationOutcome::kSolverError;
}

namespace {

Result<Ok> check_estimate(const Scenario& scenario, const TransitionEstimate& estimate) {
  if (static_cast<int>(estimate.counts.size()) != scenario.adversary_count()) {
    return invalid_input("estimate: has " + std::to_string(estimate.counts.size()) +
                         " adversaries, the scenario " +
                         std::to_string(scenario.adversary_count()));
  }
  for (int k = 0; k < scenario.adversary_count(); ++k) {
    const TransitionMatrix& counts = estimate.counts[k];
    const int size = static_cast<int>(scenario.patrol(k).territory().size());
    if (counts.size != size || counts.weights.size() != static_cast<std::size_t>(size) * size) {
      return invalid_input("estimate: adversary " + std::to_string(k) +
                           "'s matrix does not match its territory of " + std::to_string(size) +
                           " cells");
    }
  }
  return Ok{};
}

ReplicationOutcome outcome_of(Status status) {
  switch (status) {
    case Status::kSuccess:
      return ReplicationOutcome::kSuccess;
    case Status::kCaptured:
      return ReplicationOutcome::kCaptured;
    case Status::kFailed:
      return ReplicationOutcome::kFailed;
    default:
      return ReplicationOutcome::kTruncated;
  }
}

}  // namespace

Result<Replication> run_online_replication(const Scenario& scenario, const OnlineConfig& config,
                                           const std::optional<TransitionEstimate>& estimate,
                                           uint64_t seed, const ModelObserver& observer) {
  CASEVAC_CHECK_OK(check_online_config(config));
  const Rules rules = online_rules(scenario, config);
  CASEVAC_CHECK_OK(check_rules(scenario, rules));
  TransitionEstimate initial;
  if (estimate) {
    CASEVAC_CHECK_OK(check_estimate(scenario, *estimate));
    initial = *estimate;
  } else {
    CASEVAC_TRY(initial,
                estimate_transitions(scenario, config.observations, config.observed, seed));
  }
  OnlinePlanner planner(scenario, config, std::move(initial));
  if (observer) planner.set_model_observer(observer);
  Rng adversary_rng = Rng::stream(seed, "adversary");
  Replication replication;
  State state = initial_state(scenario);
  while (state.status == Status::kOngoing) {
    const Plan plan = planner.plan(state);
    replication.solves.push_back(plan.stats);
    if (!plan.action) {
      replication.outcome = no_plan_outcome(plan);
      replication.message = plan.message;
      break;
    }
    const StepResult result = step(scenario, rules, state, *plan.action, adversary_rng);
    planner.observe(state, *plan.action, result);
    replication.moves.push_back(*plan.action);
    state = result.next;
  }
  planner.end_episode(state);
  if (state.status != Status::kOngoing) replication.outcome = outcome_of(state.status);
  replication.final_state = state;
  replication.steps = state.t;
  replication.total_reward = state.score;
  return replication;
}

}  // namespace casevac
