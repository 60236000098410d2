#include "casevac/session/unit.h"

namespace casevac {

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
