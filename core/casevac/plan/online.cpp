// Online optimization: profiles, the planner and one replication (spec 5.3).
#include "casevac/plan/online.h"

#include "casevac/game/exact.h"

#include "casevac/plan/online_walks.h"
#include "casevac/plan/ordered_walks.h"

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

OnlineConfig improved_online_config(const Scenario& scenario) {
  const int n = scenario.size();
  const RewardScheme& scheme = scenario.scheme();
  OnlineConfig config;
  // Whole route to an exit through every remaining reward (against O2's legs), revisits allowed
  // (against (b2) / (1c): waiting by stepping back and forth is a move like any other), each
  // move priced as the game pays it (against 5.5.3's time term and O3's r = 100).
  config.formulation = OnlineFormulation::kExpectedReturn;
  config.planning_reward = std::nullopt;
  // A meeting costs what a capture costs in place of the step (against 5.4's 1e5): the objective
  // is minus the plan's expected return under the forecast. A capture that pays no less than a
  // step makes a meeting free for the plan (the risk weight cannot be negative).
  config.phi = std::max(0.0, static_cast<double>(scheme.step) - scheme.capture);
  config.horizon_rule = HorizonRule::kRelative;  // against O4's shrinking T
  config.horizon = 2 * n;                        // room to wait for a patrol to pass
  config.observed = ObservedAdversaries::kEach;  // against O5: every adversary watched, any layout
  config.prior = 1;                              // against O5's raw counts: Laplace's rule
  // Each adversary's movement weighed by Bayes' rule (against O5's counts alone): the game's
  // patrols move clockwise, counterclockwise or at random, and eight moves of a deterministic
  // patrol leave 0.4% on the random ones, where Laplace's counts give its other direction 1/3 in
  // every cell. With those counts the plan waited for patrols that never come: 463 of 475 on
  // paper-9x9 clockwise (50 games, k = 8), 292 of 294 on paper-5x5 clockwise.
  config.weigh_movements = true;
  config.refresh_estimate = true;            // against O6: every move seen during play counts
  config.early_exit = EarlyExit::kContinue;  // against O10: the game's own rule
  config.step_cap = 4 * n * n;               // a safety net; the forecast is from the current
                                             // cells, as in every profile (5.3.5)
  // The risk of the next two steps in full, of later ones at a tenth (against every step alike):
  // the planner replans every step, so a patrol met later is mostly avoided then, while the
  // open-loop forecast of far meetings spreads over the territory and makes the plan take a near
  // risk to skip a far one. A tenth, not nothing: without it a plan puts off a risk it cannot
  // avoid forever (waiting for it to fall beyond two steps). Measured on 200 games of paper-9x9
  // random k = 25 (README): every step 194 successes, mean return 430.5; two steps only 200,
  // 467.9; two steps and a tenth 200, 467.8, and it also finishes games whose exit lies behind
  // a territory.
  config.risk_steps = 2;
  config.later_risk_weight = 0.1;
  return config;
}

OnlineConfig online_config(Profile profile, const Scenario& scenario) {
  switch (profile) {
    case Profile::kReference:
      return reference_online_config(scenario);
    case Profile::kPaper:
      return paper_online_config(scenario);
    case Profile::kImproved:
      return improved_online_config(scenario);
  }
  return reference_online_config(scenario);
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
  if (config.risk_steps && *config.risk_steps < 1) {
    return invalid_input("online.risk_steps: must be >= 1");
  }
  if (!(config.later_risk_weight >= 0 && config.later_risk_weight <= 1)) {
    return invalid_input("online.later_risk_weight: must be in [0, 1]");
  }
  if (config.step_cap && *config.step_cap < 1) {
    return invalid_input("online.step_cap: must be >= 1");
  }
  if (!(config.solve.time_limit_seconds > 0)) {
    return invalid_input("online.solve.time_limit_seconds: must be > 0");
  }
  if (config.search.first < 1 || config.search.second < 0) {
    return invalid_input("online.search: the first budget must be >= 1, the second >= 0");
  }
  if (config.solve.node_limit && *config.solve.node_limit < 1) {
    return invalid_input("online.solve.node_limit: must be >= 1");
  }
  if (!(config.solve.relative_gap >= 0)) {
    return invalid_input("online.solve.relative_gap: must be >= 0");
  }
  if (!std::isfinite(config.prior) || config.prior < 0) {
    return invalid_input("online.prior: must be a finite number >= 0");
  }
  if (config.ordered.slack < 0 || config.ordered.states < 1) {
    return invalid_input("online.ordered: the slack must be >= 0 and the states >= 1");
  }
  return Ok{};
}

Result<Ok> check_online_scenario(const Scenario& scenario, const OnlineConfig& config,
                                 uint64_t max_bytes) {
  uint64_t matrices = 0;  // the estimate's dense matrices: the counts, and a forecast's copies
  for (int k = 0; k < scenario.adversary_count(); ++k) {
    const uint64_t size = scenario.patrol(k).territory().size();
    matrices = saturating_plus(matrices, saturating_times(size * size, kMatrixBytesPerEntry));
  }
  if (matrices > max_bytes) {
    return Error{ErrorCode::kLimitExceeded,
                 "online: the transition estimate of " + in_quotes(scenario.name()) + " takes " +
                     memory_text(matrices) +
                     " (a territory's size squared, per adversary), more "
                     "than the limit of " +
                     memory_text(max_bytes) + ": use smaller territories"};
  }
  if (config.formulation == OnlineFormulation::kExpectedReturn) return Ok{};
  const int64_t states = walks::walk_states(scenario, config, initial_state(scenario));
  const uint64_t bytes = saturating_times(static_cast<uint64_t>(states), kWalkBytesPerState);
  if (states <= kMaxWalkStates && bytes <= max_bytes) return Ok{};
  const bool slow = states > kMaxWalkStates;
  return Error{ErrorCode::kLimitExceeded,
               "online: the first step on " + in_quotes(scenario.name()) + " would plan over " +
                   std::to_string(states) +
                   " (time, cell, last move, rewards) states of its simple-walk DP (" +
                   std::to_string(config.horizon_rule == HorizonRule::kAbsolute
                                      ? config.horizon
                                      : walks::full_route_length(scenario, scenario.start(), 0) +
                                            config.horizon) +
                   " steps), " + memory_text(bytes) + ", more than the limit of " +
                   (slow ? std::to_string(kMaxWalkStates) + " states" : memory_text(max_bytes)) +
                   " (--profile improved plans any grid)"};
}

Result<TransitionEstimate> observe_adversaries(const Scenario& scenario, const OnlineConfig& config,
                                               uint64_t seed) {
  return estimate_transitions(scenario, config.observations, config.observed, seed, config.prior,
                              config.weigh_movements);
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

SolveResult OnlinePlanner::solve_model(const State& state, const OnlineModel& model,
                                       const SolveOptions& options,
                                       std::span<const double> incumbent, PlanStats& stats) {
  if (model_observer_) model_observer_(state, model);
  SolveResult solved = solve_mip(model.mip, options, incumbent);
  stats.status = solved.status;
  stats.rows = model.mip.row_count();
  stats.columns = model.mip.column_count();
  stats.nonzeros = model.mip.nonzero_count();
  stats.nodes = solved.nodes;
  stats.seconds = model.lp_seconds + solved.seconds;
  stats.objective = solved.objective;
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

std::string_view plan_layer_name(PlanLayer layer) {
  static constexpr std::array<std::string_view, 4> kNames{"model", "exact", "ordered", "receding"};
  return kNames[static_cast<int>(layer)];
}

OnlineModel OnlinePlanner::build_model(const State& state, const ModelOptions& options,
                                       PlanLayer& layer) {
  const bool improved = config_.formulation == OnlineFormulation::kExpectedReturn;
  if (!improved || (!config_.ordered.ordered_only &&
                    walks::route_states(*scenario_, config_, state) <= kMaxRouteStates)) {
    layer = improved ? PlanLayer::kExact : PlanLayer::kModel;
    return build_online_model(*scenario_, config_, estimate_, state, options);
  }
  const ordered::Problem problem(*scenario_, config_, estimate_, state, visit_order(state),
                                 config_.ordered.slack, config_.ordered.states);
  layer = problem.whole() ? PlanLayer::kOrdered : PlanLayer::kReceding;
  return ordered::build_model(problem, options);
}

Plan OnlinePlanner::plan(const State& state) {
  const double started = clock_ ? clock_() : 0.0;
  Plan plan = planned(state);
  if (clock_) plan.stats.decision_seconds = clock_() - started;
  last_plan_ = plan;
  return plan;
}

Plan OnlinePlanner::planned(const State& state) {
  Plan plan;
  ModelOptions options;
  options.with_names = model_observer_names_;
  const OnlineModel model = build_model(state, options, plan.stats.layer);
  const bool seeded = config_.prune && config_.prune_by_bound && !model.incumbent.empty();
  SolveOptions solve = config_.solve;
  // The simple-walk formulations' LP relaxation is fractional: GLPK would branch to prove what
  // the DP's search has proven already, so it stops at the DP's plan. kExpectedReturn's is
  // integral, and GLPK's root LP proves the plan itself.
  const bool stop_at_plan = seeded && model.incumbent_optimal &&
                            config_.formulation != OnlineFormulation::kExpectedReturn;
  if (stop_at_plan) {
    solve.objective_target =
        model.incumbent_objective + 1e-7 * std::max(1.0, std::abs(model.incumbent_objective));
  }
  plan.stats.search_nodes = model.search_nodes;
  plan.stats.fallback_walk = seeded && model.fallback_walk;
  plan.stats.second_search = model.second_search;
  plan.stats.dp_optimal = seeded && model.incumbent_optimal;
  const SolveResult solved = solve_model(
      state, model, solve,
      seeded ? std::span<const double>(model.incumbent) : std::span<const double>(), plan.stats);
  if (stop_at_plan && solved.status == SolveStatus::kFeasible) {
    plan.stats.status = SolveStatus::kOptimal;  // the DP proved that no plan costs less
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
  } else if (solved.status == SolveStatus::kNodeLimit) {
    plan.message = "the node limit stopped the solver before it found a plan";
  } else {
    plan.message = solved.message;
  }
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

Ending no_plan_outcome(const Plan& plan) {
  return plan.stats.status == SolveStatus::kInfeasible ? Ending::kInfeasible : Ending::kSolverError;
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

}  // namespace

Result<Replication> run_online_replication(const Scenario& scenario, const OnlineConfig& config,
                                           const std::optional<TransitionEstimate>& estimate,
                                           uint64_t seed, const PlannerHooks& hooks) {
  CASEVAC_CHECK_OK(check_online_config(config));
  CASEVAC_CHECK_OK(check_online_scenario(scenario, config));
  const Rules rules = online_rules(scenario, config);
  CASEVAC_CHECK_OK(check_rules(scenario, rules));
  TransitionEstimate initial;
  if (estimate) {
    CASEVAC_CHECK_OK(check_estimate(scenario, *estimate));
    initial = *estimate;
  } else {
    CASEVAC_TRY(initial, observe_adversaries(scenario, config, seed));
  }
  OnlinePlanner planner(scenario, config, std::move(initial));
  if (hooks.observer) planner.set_model_observer(hooks.observer);
  if (hooks.clock) planner.set_clock(hooks.clock);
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
  if (state.status != Status::kOngoing) replication.outcome = ending_of(state.status);
  replication.final_state = state;
  replication.steps = state.t;
  replication.total_reward = state.score;
  return replication;
}

}  // namespace casevac
