#include "method_json.h"

#include <cmath>

namespace casevac::cli {

using nlohmann::json;

json finite_or_null(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

namespace {

json optional_json(const std::optional<int>& value) { return value ? json(*value) : json(nullptr); }

std::string_view early_exit_name(EarlyExit rule) {
  switch (rule) {
    case EarlyExit::kContinue: return "continue";
    case EarlyExit::kEndAsLoss: return "end_as_loss";
    case EarlyExit::kEndAsSuccess: return "end_as_success";
  }
  return "continue";
}

}  // namespace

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

}  // namespace casevac::cli
