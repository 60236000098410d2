// The comparison's rows, computed once for every front end: `casevac compare` prints them (with
// intervals from the same samples) and the page's Compare panel shows them, so the two cannot
// disagree. A block is one game; a column is one method and profile on it, over its units,
// every unit counting (the comparison's rule, SummaryRule::kEveryUnit: a failed unit's return is
// part of its method's score). A unit's return is its final policy's exact expected return where
// that was scored, else its own reward; regret is against the exact optimum of the column's
// game, or, where no column of the block has one (the game is beyond the exact model), against
// the best column's mean return.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "casevac/methods/unit.h"

namespace casevac {

/// A comparison's unit: what the method reported, and the seconds it took.
struct TimedUnit {
  UnitOutcome unit;
  double seconds = 0;
};

/// One column of a block: its units (none for a column whose method refused the game) and the
/// exact optimum of its game, where that was computed.
struct ComparisonColumn {
  std::vector<TimedUnit> units;
  std::optional<double> optimum;
};

/// One row: its label as every front end prints it, and per column its value (none: "-") and
/// the per-unit values it summarises (counts: 1 or 0 per unit; means and maxima: the units that
/// have a value), from which the CLI draws its 95% intervals.
struct ComparisonRow {
  enum class Kind : uint8_t { kCount, kMean, kMax, kInput };
  std::string label;
  Kind kind = Kind::kMean;
  int decimals = 2;
  bool interval = false;  ///< a count's Wilson or a mean's bootstrap interval is shown
  std::vector<std::optional<double>> values;
  std::vector<std::vector<double>> samples;
};

/// A unit's return: its final policy's exact expected return where that was scored, else its
/// reward (none when neither is known: a policy that may run forever).
std::optional<double> unit_return(const UnitOutcome& unit);

/// The rows of a block, in print order: units, successful units, success probability, return,
/// regret, the exact optimum, training games, steps and seconds per unit, decision times (mean
/// and worst step), and the units that ended captured, truncated, or infeasible or with a solver
/// error.
std::vector<ComparisonRow> comparison_rows(std::span<const ComparisonColumn> columns);

/// A comparison's unit as its record (units.jsonl "outcome" of the comparison's units, and the
/// page's unit): outcome, success, reward, optimum, steps, training_games, policy
/// {success_probability, expected_return} or null, decision_seconds_mean and _max; and back.
std::string comparison_record_json(const UnitOutcome& unit);
/// The fields of that record, as RecordField (a reader refuses a record that lacks one).
std::span<const RecordField> comparison_record_fields();
Result<UnitOutcome> parse_comparison_record(std::string_view json);

/// The rows as JSON for the page: [{label, kind, decimals, values: [number or null]}].
std::string comparison_rows_json(std::span<const ComparisonRow> rows);

/// The columns of a block from JSON: [{units: [{unit: record, seconds}], optimum: number or null}].
Result<std::vector<ComparisonColumn>> parse_comparison_columns(std::string_view json);

}  // namespace casevac
