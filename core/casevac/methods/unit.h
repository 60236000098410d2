// One unit of a method, and the summary of many: the vocabulary every front end reports in.
//
// A unit is what `casevac run` plays once, what a table column replicates and what the page's
// Replications panel counts: a tabular trial (trained, then its greedy policy scored exactly), a
// DQN replication (as Tables 2 and 6 count it) or a planner's game. Whatever the method, a unit
// says whether it succeeded, how it ended, its return, the exact optimum of its game and its
// environment steps; the method's own record of it travels beside as JSON.
//
// The one summary rule (spec 5.6, D7): reward and regret are averaged over the successful units
// only, and over none they have no value (nullopt, which every front end prints as "-" or null).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "casevac/game/exact.h"
#include "casevac/game/game.h"

namespace casevac {

struct UnitOutcome {
  uint64_t seed = 0;  ///< `casevac run --seed` of this unit
  bool success = false;
  /// How the unit's game ended: a planner's or an optimal game, or the one greedy game that
  /// scores a learner's unit beyond the exact model's limit; none for a unit scored by its
  /// policy (a tabular trial, a DQN replication), which succeeds or fails.
  std::optional<Ending> ending;
  /// The game's score (planners), the greedy policy's expected return (tabular and improved DQN;
  /// none when the policy may run forever; a tabular trial without an exact model has none, an
  /// improved DQN unit then has its greedy game's score) or the best game's return (reference and
  /// paper DQN).
  std::optional<double> reward;
  /// The exact optimum of the unit's game (none when its exact model is too large to build).
  std::optional<double> optimum;
  int64_t steps = 0;  ///< environment steps (a trial or replication: over all its games)
  /// The exact score of the unit's final policy on the game, where that policy is stationary and
  /// was scored (tabular trials, improved DQN replications, the optimum); none for a planner's
  /// game, whose plans depend on what it has seen.
  struct PolicyScore {
    double success_probability = 0;
    std::optional<double> expected_return;  ///< none when the policy may run forever
  };
  std::optional<PolicyScore> policy;
  int64_t training_games = 0;  ///< games played to learn (learners; 0 for the others)
  /// Seconds per decision of the game, where the method measures them (the planner's solves):
  /// the mean over its steps and the worst step.
  std::optional<double> decision_seconds_mean;
  std::optional<double> decision_seconds_max;
  std::string record;  ///< the method's record of the unit, a JSON object (units.jsonl "outcome")
  std::string report;  ///< the fields `casevac run --json` prints for it, a JSON object
};

/// A field of a unit's record (UnitOutcome::record, the JSON units.jsonl keeps as "outcome")
/// that front ends read, as the method's adaptor declares it (MethodEntry::record_fields): a
/// reader refuses a record that lacks one, and the unit reruns.
struct RecordField {
  enum Kind : uint8_t { kBoolean, kNumber, kString, kObject };
  enum Presence : uint8_t {
    kRequired,    ///< in every record
    kOptional,    ///< a part of some profiles' records only
    kWithParent,  ///< required where its parent is there and not null
  };
  const char* pointer;  ///< a JSON pointer into the record, e.g. "/greedy/successful"
  Kind kind;
  Presence presence = kRequired;
  bool nullable = false;  ///< null is a valid value
};

/// How the unit ended as one word: its ending's name, else "success" or "failure".
std::string_view outcome_name(const UnitOutcome& unit);

/// Scores a learner's unit by its final greedy policy, evaluated exactly: success = success
/// probability >= kSuccessfulPolicy, reward = the expected return (none when the policy may
/// run forever), and that score as the unit's policy.
void score_by_policy(const PolicyEvaluation& evaluation, UnitOutcome& unit);

/// Scores a unit by the game it played to its end `end` (a planner's or an optimal game, or a
/// learner's greedy game beyond the exact model's limit): success = the game was won, reward =
/// its score, ending = how it ended.
void score_by_game(const State& end, UnitOutcome& unit);

struct UnitSummary {
  int units = 0;
  int successes = 0;
  std::optional<double> mean_reward;  ///< over the successful units with a reward
  std::optional<double> mean_regret;  ///< optimum - reward over those with an optimum too
};

/// Successes, mean reward and mean regret of `units`, by the rule above.
UnitSummary summarize_units(std::span<const UnitOutcome> units);

}  // namespace casevac
