// units.jsonl, a run's finished units, one JSON line each: the record of a unit as its line
// (with the check of its content), the reading of a file back against a plan (every line
// checked; what is corrupt is named by line and left for the unit to rerun), and the writes that
// keep it whole (one unit a line, appended in one write; repairs rewritten atomically).
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "replicate/engine/plan.h"

namespace casevac::cli {

/// What a units.jsonl text holds for a plan.
struct UnitsText {
  std::vector<UnitRecord> records;   ///< the valid records, each unit once, in file order
  std::vector<std::string> corrupt;  ///< "line N: why", for every other line
  bool unterminated = false;         ///< the last line lacks its newline (a cut-short write)
  bool sealed = false;               ///< its run's manifest is sealed (every line has a check)
};

/// The largest units.jsonl casevac reads: 1 GiB.
inline constexpr std::size_t kUnitsLimit = std::size_t{1} << 30;

/// The unit records of a units.jsonl text. A line is corrupt unless it is a JSON object within
/// the input limits with exactly a record's fields and types, each key once, names a unit of
/// `plan` with the table, column, index and seed the plan gives it, has an outcome with every
/// field its table summarises, and carries the check of its content (required when
/// `checks_required`: in the runs of a sealed manifest). An empty line is corrupt; a unit's
/// second line is corrupt, and when its outcome differs both lines are dropped.
UnitsText parse_units(std::string_view text, const ReplicationPlan& plan, bool checks_required);

/// Reads a units.jsonl file (casevac's own: a regular file, at most kUnitsLimit bytes) against
/// `plan`. Each corrupt line is a warning on stderr naming its number, its unit to be rerun;
/// with `strict` the first is an error instead.
Result<UnitsText> read_units(const std::string& path, const ReplicationPlan& plan, bool strict,
                             bool checks_required);

/// A record as its units.jsonl line, with the check of its content ("check": a hash of every
/// field but the timings, whose names hold "seconds"), so that an edit to a line is found.
nlohmann::json to_json(const UnitRecord& record);

/// A JSON integer that fits an int, else nullopt (a float, a string, a number out of range).
std::optional<int> small_integer(const nlohmann::json& value);

/// Appends a unit's line and its newline to `fd` in one write, so a kill leaves at most one torn
/// line (`path` names the file in the error).
Result<Ok> append_line(int fd, const std::string& line, const std::string& path);

/// Rewrites the units.jsonl at `path` with exactly `records`, atomically.
Result<Ok> rewrite_units(const std::string& path, const std::vector<UnitRecord>& records);

}  // namespace casevac::cli
