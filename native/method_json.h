// JSON forms of the core's configurations and results, shared by `casevac run`, `replicate` and
// the report. Doubles are round-trip; an infinite expected return (a policy that may run
// forever) is written as null beside "always_terminates": false.
#pragma once

#include <nlohmann/json.hpp>

#include "casevac/tabular.h"

namespace casevac::cli {

nlohmann::json to_json(const Rules& rules);
nlohmann::json to_json(const PolicyEvaluation& evaluation);
nlohmann::json to_json(const GreedyAssessment& assessment);
nlohmann::json to_json(const TabularConfig& config);
/// A tabular trial without its episode log.
nlohmann::json to_json(const TabularTrial& trial);
/// One line of a tabular trace: epoch, epsilon, steps, return, outcome.
nlohmann::json to_json(const TabularEpisode& episode);

/// A finite double, or null.
nlohmann::json finite_or_null(double x);

}  // namespace casevac::cli
