// JSON forms of the core's configurations and results, shared by `casevac run`, `replicate` and
// the report. Doubles are round-trip; an infinite expected return (a policy that may run
// forever) is written as null beside "always_terminates": false.
#pragma once

#include <nlohmann/json.hpp>

#include "casevac/learn/dqn.h"
#include "casevac/plan/online.h"
#include "casevac/learn/tabular.h"

namespace casevac::cli {

nlohmann::json to_json(const Rules& rules);
nlohmann::json to_json(const PolicyEvaluation& evaluation);
nlohmann::json to_json(const GreedyAssessment& assessment);
nlohmann::json to_json(const TabularConfig& config);
/// A tabular trial without its episode log.
nlohmann::json to_json(const TabularTrial& trial);
/// One line of a tabular trace: epoch, epsilon, steps, return, outcome.
nlohmann::json to_json(const TabularEpisode& episode);

nlohmann::json to_json(const DqnConfig& config);
/// A DQN replication without its network.
nlohmann::json to_json(const DqnReplication& replication);

nlohmann::json to_json(const OnlineConfig& config);
nlohmann::json to_json(const PlanStats& stats);
/// A game of the online planner: outcome, reward, steps, moves (as letters u/r/d/l), counts of
/// the solve statuses and the solve statistics summed over the game.
nlohmann::json to_json(const Replication& replication, const Scenario& scenario);

/// A finite double, or null.
nlohmann::json finite_or_null(double x);

}  // namespace casevac::cli
