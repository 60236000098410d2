#include "casevac/methods/unit.h"

#include <cmath>

namespace casevac {

std::string_view outcome_name(const UnitOutcome& unit) {
  if (unit.ending) return ending_name(*unit.ending);
  return unit.success ? "success" : "failure";
}

void score_by_policy(const PolicyEvaluation& evaluation, UnitOutcome& unit) {
  unit.success = evaluation.success_probability >= kSuccessfulPolicy;
  unit.reward = std::isfinite(evaluation.expected_return)
                    ? std::optional<double>(evaluation.expected_return)
                    : std::nullopt;
  unit.policy = {evaluation.success_probability, unit.reward};
  unit.ending.reset();
}

void score_by_game(const State& end, UnitOutcome& unit) {
  unit.success = end.status == Status::kSuccess;
  unit.reward = end.score;
  unit.ending = ending_of(end.status);
}

UnitSummary summarize_units(std::span<const UnitOutcome> units) {
  UnitSummary summary;
  summary.units = static_cast<int>(units.size());
  double reward = 0;
  int rewarded = 0;
  double regret = 0;
  int regretted = 0;
  for (const UnitOutcome& unit : units) {
    if (!unit.success) continue;
    ++summary.successes;
    if (!unit.reward) continue;
    reward += *unit.reward;
    ++rewarded;
    if (!unit.optimum) continue;
    regret += *unit.optimum - *unit.reward;
    ++regretted;
  }
  if (rewarded > 0) summary.mean_reward = reward / rewarded;
  if (regretted > 0) summary.mean_regret = regret / regretted;
  return summary;
}

}  // namespace casevac
