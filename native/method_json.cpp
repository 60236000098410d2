#include "method_json.h"

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <string>

namespace casevac::cli {

using nlohmann::json;

json finite_or_null(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

namespace {

json optional_json(const std::optional<int>& value) { return value ? json(*value) : json(nullptr); }

// A float32 setting as the shortest decimal that reads back as the same float (0.24, not the
// widened double 0.23999999463558197).
json float_json(float value) {
  std::array<char, 32> text{};
  const auto end = std::to_chars(text.data(), text.data() + text.size(), value).ptr;
  return std::strtod(std::string(text.data(), end).c_str(), nullptr);
}

std::string_view early_exit_name(EarlyExit rule) {
  switch (rule) {
    case EarlyExit::kContinue: return "continue";
    case EarlyExit::kEndAsLoss: return "end_as_loss";
    case EarlyExit::kEndAsSuccess: return "end_as_success";
  }
  return "continue";
}

std::string_view formulation_name(OnlineFormulation f) {
  return f == OnlineFormulation::kLegByLeg ? "leg_by_leg" : "whole_route";
}

}  // namespace

json to_json(const OnlineConfig& c) {
  return {{"formulation", formulation_name(c.formulation)},
          {"phi", c.phi},
          {"planning_reward", optional_json(c.planning_reward)},
          {"time_offset", c.time_offset},
          {"horizon_rule", c.horizon_rule == HorizonRule::kAbsolute ? "absolute" : "relative"},
          {"horizon", c.horizon},
          {"observations", c.observations},
          {"observed", c.observed == ObservedAdversaries::kFirstForAll ? "first_for_all" : "each"},
          {"refresh_estimate", c.refresh_estimate},
          {"early_exit", early_exit_name(c.early_exit)},
          {"step_cap", optional_json(c.step_cap)},
          {"prune", c.prune},
          {"prune_by_bound", c.prune_by_bound}};
}

json to_json(const PlanStats& s) {
  return {{"status", solve_status_name(s.status)}, {"rows", s.rows},
          {"columns", s.columns},                  {"nonzeros", s.nonzeros},
          {"nodes", s.nodes},                      {"seconds", s.seconds},
          {"objective", finite_or_null(s.objective)}, {"solves", s.solves}};
}

json to_json(const Replication& r, const Scenario& scenario) {
  std::string moves;
  for (Action a : r.moves) moves += action_name(a).front();
  json statuses = json::object();
  double seconds = 0;
  double max_seconds = 0;
  int64_t nodes = 0;
  int max_columns = 0;
  for (const PlanStats& s : r.solves) {
    statuses[std::string(solve_status_name(s.status))] =
        statuses.value(std::string(solve_status_name(s.status)), 0) + 1;
    seconds += s.seconds;
    max_seconds = std::max(max_seconds, s.seconds);
    nodes += s.nodes;
    max_columns = std::max(max_columns, s.columns);
  }
  const int collected = std::popcount(r.final_state.collected);
  return {{"outcome", replication_outcome_name(r.outcome)},
          {"total_reward", r.total_reward},
          {"steps", r.steps},
          {"collected", collected},
          {"early_exit", r.outcome == ReplicationOutcome::kSuccess &&
                             r.final_state.collected != scenario.all_rewards()},
          {"moves", moves},
          {"solve_statuses", statuses},
          {"solve_seconds", seconds},
          {"max_solve_seconds", max_seconds},
          {"nodes", nodes},
          {"max_columns", max_columns},
          {"message", r.message}};
}

json to_json(const Rules& rules) {
  return {{"early_exit", early_exit_name(rules.early_exit)},
          {"early_exit_pays_exit", rules.early_exit_pays_exit},
          {"step_cap", optional_json(rules.step_cap)},
          {"lose_below_score", optional_json(rules.lose_below_score)},
          {"shared_random_coin", rules.shared_random_coin}};
}

json to_json(const PolicyEvaluation& e) {
  return {{"expected_return", finite_or_null(e.expected_return)},
          {"success_probability", e.success_probability},
          {"reward_probability", e.reward_probability},
          {"termination_probability", e.termination_probability},
          {"always_terminates", e.always_terminates}};
}

json to_json(const GreedyAssessment& a) {
  return {{"evaluation", to_json(a.evaluation)},
          {"successful", a.successful},
          {"optimal", a.optimal},
          {"single_award", a.single_award},
          {"one_away_from_successful", a.one_away_from_successful},
          {"one_away_from_optimal", a.one_away_from_optimal},
          {"one_away_from_single_award", a.one_away_from_single_award}};
}

json to_json(const TabularConfig& c) {
  return {{"epochs", c.epochs},
          {"alpha", c.alpha},
          {"gamma", c.gamma},
          {"epsilon_start", c.epsilon_start},
          {"epsilon_beta", c.epsilon_beta},
          {"bootstrap_with_pre_step_level", c.bootstrap_with_pre_step_level},
          {"bootstrap_over_illegal_actions", c.bootstrap_over_illegal_actions},
          {"bootstrap_terminal_steps", c.bootstrap_terminal_steps},
          {"shared_random_coin", c.shared_random_coin},
          {"step_cap", optional_json(c.step_cap)}};
}

json to_json(const TabularTrial& t) {
  return {{"wins", t.wins},
          {"optimal_wins", t.optimal_wins},
          {"captures", t.captures},
          {"truncations", t.truncations},
          {"steps", t.steps},
          {"greedy", to_json(t.greedy)}};
}

json to_json(const TabularEpisode& e) {
  return {{"epoch", e.epoch},
          {"epsilon", e.epsilon},
          {"steps", e.steps},
          {"return", e.score},
          {"outcome", status_name(e.status)}};
}

json to_json(const DqnConfig& c) {
  return {{"hidden_layers", c.hidden_layers},
          {"hidden_width", c.hidden_width},
          {"leaky_alpha", float_json(c.leaky_alpha)},
          {"learning_rate", c.adam.learning_rate},
          {"memory_capacity", c.memory_capacity},
          {"data_size", c.data_size},
          {"discount", c.discount},
          {"bootstrap_over_all_actions", c.bootstrap_over_all_actions},
          {"fit_epochs", c.fit_epochs},
          {"batch_size", c.batch_size},
          {"draw_collected_rewards", c.draw_collected_rewards},
          {"action_set", c.action_set == ActionSet::kFrozenAtStart ? "frozen_at_start" : "legal"},
          {"exploration", c.exploration == Exploration::kWinDecay ? "win_decay" : "constant"},
          {"epsilon", c.epsilon},
          {"epochs", c.epochs},
          {"stop_at_first_win", c.stop_at_first_win},
          {"carry_over_adversaries", c.carry_over_adversaries},
          {"capture_fails_replication", c.capture_fails_replication},
          {"rules", to_json(c.rules)}};
}

json to_json(const DqnReplication& r) {
  return {{"outcome", r.success ? "success" : "failure"},
          {"best_total_reward", r.best_total_reward},
          {"epochs", r.epochs},
          {"wins", r.wins},
          {"captures", r.captures},
          {"steps", r.steps},
          {"training_steps", r.training_steps}};
}

}  // namespace casevac::cli
