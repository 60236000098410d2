// The online planner as the front ends use it: it watches the adversaries for k steps, then
// plans every move with GLPK. A shown game estimates from the trial seed's "observation" stream
// (or the shared estimate's seed), as `casevac run --method online --seed S` does; the overlays
// show the planner's estimate, forecast and plan. When the planner finds no plan, the shown game
// ends as the unit would ("infeasible" or "solver_error"), never with a substitute move.
#include <algorithm>
#include <bit>
#include <map>

#include "casevac/methods/json_forms.h"
#include "casevac/methods/method_adaptor.h"
#include "casevac/plan/online.h"

namespace casevac {
namespace {

using nlohmann::json;

std::string_view formulation_name(OnlineFormulation f) {
  switch (f) {
    case OnlineFormulation::kLegByLeg:
      return "leg_by_leg";
    case OnlineFormulation::kWholeRoute:
      return "whole_route";
    case OnlineFormulation::kExpectedReturn:
      return "expected_return";
  }
  return "";
}

// Every switch; those of the improved profile alone only where it turns them on, so that the
// reference and paper profiles print what they printed before them.
json to_json(const OnlineConfig& c) {
  json config = {
      {"formulation", formulation_name(c.formulation)},
      {"phi", c.phi},
      {"planning_reward", optional_json(c.planning_reward)},
      {"time_offset", c.time_offset},
      {"horizon_rule", c.horizon_rule == HorizonRule::kAbsolute ? "absolute" : "relative"},
      {"horizon", c.horizon},
      {"observations", c.observations},
      {"observed", c.observed == ObservedAdversaries::kFirstForAll ? "first_for_all" : "each"},
      {"prior", c.prior},
      {"refresh_estimate", c.refresh_estimate},
      {"early_exit", early_exit_name(c.early_exit)},
      {"step_cap", optional_json(c.step_cap)},
      {"risk_steps", optional_json(c.risk_steps)},
      {"later_risk_weight", c.later_risk_weight},
      {"prune", c.prune},
      {"prune_by_bound", c.prune_by_bound}};
  if (c.weigh_movements) config["weigh_movements"] = true;
  return config;
}

json to_json(const PlanStats& s) {
  return {{"layer", plan_layer_name(s.layer)},
          {"status", solve_status_name(s.status)},
          {"rows", s.rows},
          {"columns", s.columns},
          {"nonzeros", s.nonzeros},
          {"nodes", s.nodes},
          {"seconds", s.seconds},
          {"decision_seconds", s.decision_seconds},
          {"objective", finite_or_null(s.objective)},
          {"search_nodes", s.search_nodes},
          {"dp_optimal", s.dp_optimal},
          {"fallback_walk", s.fallback_walk},
          {"second_search", s.second_search}};
}

// A game: outcome, reward, steps, moves (as letters u/r/d/l), counts of the solve statuses (and
// of the steps the node limit stopped, whose plans are unproven) and the solve statistics summed
// over the game.
json to_json(const Replication& r, const Scenario& scenario) {
  std::string moves;
  for (Action a : r.moves) moves += action_name(a).front();
  json statuses = json::object();
  double seconds = 0;
  double max_seconds = 0;
  double decisions = 0;
  double max_decision = 0;
  int64_t nodes = 0;
  int max_columns = 0;
  int capped = 0;
  for (const PlanStats& s : r.solves) {
    capped += s.status == SolveStatus::kNodeLimit;
    statuses[std::string(solve_status_name(s.status))] =
        statuses.value(std::string(solve_status_name(s.status)), 0) + 1;
    seconds += s.seconds;
    max_seconds = std::max(max_seconds, s.seconds);
    decisions += s.decision_seconds;
    max_decision = std::max(max_decision, s.decision_seconds);
    nodes += s.nodes;
    max_columns = std::max(max_columns, s.columns);
  }
  return {{"outcome", ending_name(r.outcome)},
          {"total_reward", r.total_reward},
          {"steps", r.steps},
          {"collected", std::popcount(r.final_state.collected)},
          {"early_exit",
           r.outcome == Ending::kSuccess && r.final_state.collected != scenario.all_rewards()},
          {"moves", moves},
          {"solve_statuses", statuses},
          {"solve_seconds", seconds},
          {"max_solve_seconds", max_seconds},
          {"decision_seconds", decisions},
          {"max_decision_seconds", max_decision},
          {"capped_steps", capped},
          {"nodes", nodes},
          {"max_columns", max_columns},
          {"message", r.message}};
}

std::vector<std::vector<double>> rows(const TransitionMatrix& matrix) {
  std::vector<std::vector<double>> out(matrix.size);
  for (int from = 0; from < matrix.size; ++from) {
    for (int to = 0; to < matrix.size; ++to) out[from].push_back(matrix.at(from, to));
  }
  return out;
}

class OnlineSessionMethod final : public MethodAdaptor {
 public:
  OnlineSessionMethod(const Scenario& scenario, const OnlineConfig& config,
                      std::optional<TransitionEstimate> shared, std::optional<uint64_t> shared_seed,
                      TransitionEstimate shown, const ExactOptimum& optimum)
      : MethodAdaptor(scenario),
        config_(config),
        rules_(online_rules(scenario, config)),
        shared_(std::move(shared)),
        shared_seed_(shared_seed),
        estimate_(std::move(shown)),
        exact_(optimum.for_rules(uncapped(rules_))) {}

  const Rules& rules() const override { return rules_; }
  std::string config_json() const override { return dump(to_json(config_)); }
  Result<std::optional<double>> unit_optimum() const override { return exact_->expected_return(); }

  // One game, with the shared estimate or one from its own seed.
  Result<UnitOutcome> run_unit(uint64_t seed, const UnitHooks& hooks) const override {
    PlannerHooks planner_hooks{{}, hooks.clock};
    if (hooks.model) {
      planner_hooks.observer = [&hooks, models = std::map<int, int>()](
                                   const State& state, const OnlineModel& model) mutable {
        hooks.model(state.t, ++models[state.t], model.mip);
      };
    }
    CASEVAC_TRY(const Replication game,
                run_online_replication(scenario(), config_, shared_, seed, planner_hooks));
    if (hooks.trace) {
      for (std::size_t i = 0; i < game.solves.size(); ++i) {
        json line = {{"t", i}, {"solve", to_json(game.solves[i])}};
        if (i < game.moves.size()) line["action"] = action_name(game.moves[i]);
        hooks.trace(dump(line));
      }
    }
    CASEVAC_TRY(const std::optional<double> optimum, exact_->expected_return());
    UnitOutcome unit;
    unit.seed = seed;
    unit.success = game.outcome == Ending::kSuccess;
    unit.reward = game.total_reward;
    unit.optimum = optimum;
    unit.steps = game.steps;
    unit.ending = game.outcome;
    const json record = to_json(game, scenario());
    if (!game.solves.empty()) {  // the whole decisions where a clock timed them, else GLPK's
      const std::string timed = hooks.clock ? "decision_seconds" : "solve_seconds";
      unit.decision_seconds_mean =
          record[timed].get<double>() / static_cast<double>(game.solves.size());
      unit.decision_seconds_max = record["max_" + timed].get<double>();
    }
    unit.record = dump(record);
    unit.report =
        dump({{"config", to_json(config_)}, {"estimate", estimate_source()}, {"game", record}});
    return unit;
  }

  Method* player() override { return planner_.get(); }
  void new_game() override {
    planner_ = std::make_unique<OnlinePlanner>(scenario(), config_, estimate_);
  }
  MethodMove next_move(const State& state, Rng& /*method_rng*/) override {
    const Plan plan = planner_->plan(state);
    if (plan.action) return {plan.action, "", ""};
    return {std::nullopt, std::string(ending_name(no_plan_outcome(plan))), plan.message};
  }

  std::vector<double> forecast(const State& state, int steps) const override {
    return forecast_risk(scenario(), current_estimate(), state.adversaries, steps);
  }

  std::vector<PlannedStep> planned_path() const override {
    std::vector<PlannedStep> path;
    if (!planner_) return path;
    for (const auto& [t, cell] : planner_->last_plan().path) {
      path.push_back({t, scenario().grid().cell(cell)});
    }
    return path;
  }

  std::vector<TransitionView> transitions() const override {
    const TransitionEstimate& estimate = current_estimate();
    std::vector<TransitionView> views;
    for (int k = 0; k < scenario().adversary_count(); ++k) {
      const Patrol& patrol = scenario().patrol(k);
      TransitionView view{{},
                          rows(estimate.matrix(scenario(), k)),
                          rows(exact_transitions(patrol)),
                          estimate.observed_moves(scenario(), k)};
      for (int cell : patrol.territory()) view.territory.push_back(scenario().grid().cell(cell));
      views.push_back(std::move(view));
    }
    return views;
  }

 private:
  // Where the estimate comes from; with k = 0 it holds no observation, which the output names.
  std::string estimate_source() const {
    if (config_.observations == 0) {
      return config_.refresh_estimate
                 ? "none before the game (0 observations): no adversary risk until the "
                   "adversaries' moves in the game are counted"
                 : "none (0 observations): the planner sees no adversary risk at all";
    }
    return shared_seed_ ? "seed " + std::to_string(*shared_seed_) : "from the game's seed";
  }

  const TransitionEstimate& current_estimate() const {
    return planner_ ? planner_->estimate() : estimate_;
  }

  OnlineConfig config_;
  Rules rules_;
  std::optional<TransitionEstimate> shared_;  ///< every unit's, when a seed was given
  std::optional<uint64_t> shared_seed_;
  TransitionEstimate estimate_;  ///< the shown games'
  std::unique_ptr<ExactOptimum> exact_;
  std::unique_ptr<OnlinePlanner> planner_;
};

}  // namespace

std::span<const RecordField> online_record_fields() {
  using F = RecordField;
  static constexpr RecordField kFields[] = {
      {"/outcome", F::kString},       {"/total_reward", F::kNumber},
      {"/early_exit", F::kBoolean},   {"/steps", F::kNumber},
      {"/solve_seconds", F::kNumber}, {"/max_solve_seconds", F::kNumber},
      {"/capped_steps", F::kNumber}};
  return kFields;
}

double online_default_phi(Profile profile, const Scenario& scenario) {
  return online_config(profile, scenario).phi;
}

Result<std::unique_ptr<MethodAdaptor>> make_online_method(const MethodContext& c) {
  OnlineConfig config = online_config(c.params.profile, c.scenario);
  if (c.params.observations) config.observations = *c.params.observations;
  if (c.params.phi) config.phi = *c.params.phi;
  CASEVAC_CHECK_OK(check_online_config(config));
  CASEVAC_CHECK_OK(check_online_scenario(c.scenario, config, c.optimum.options().max_bytes));
  std::optional<TransitionEstimate> shared;
  if (c.params.estimate_seed) {
    CASEVAC_TRY(shared, observe_adversaries(c.scenario, config, *c.params.estimate_seed));
  }
  TransitionEstimate shown;
  if (shared) {
    shown = *shared;
  } else {
    CASEVAC_TRY(shown, observe_adversaries(c.scenario, config, c.seed));
  }
  return std::unique_ptr<MethodAdaptor>(std::make_unique<OnlineSessionMethod>(
      c.scenario, config, std::move(shared), c.params.estimate_seed, std::move(shown), c.optimum));
}

}  // namespace casevac
