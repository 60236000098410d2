// Running a replication: every (table, profile, column, unit) on N threads, with progress, an
// append-only units.jsonl that makes reruns resume, shards for clusters, and clean Ctrl-C.
#pragma once

#include <atomic>
#include <optional>
#include <string>
#include <vector>

#include "experiment.h"

namespace casevac::cli {

/// The columns of one table under one profile.
struct PlannedTable {
  const TableDefinition* definition = nullptr;
  ReplicateSettings settings;  ///< with the profile of this plan
  std::vector<Column> columns;
};

/// One unit of the plan; `global_index` orders all units of a run (shards take index mod N).
struct PlannedUnit {
  int table = 0;   ///< index into the plan's tables
  int column = 0;  ///< index into that table's columns
  int index = 0;
  std::string name;
  uint64_t seed = 0;
  std::size_t global_index = 0;
};

struct ReplicationPlan {
  std::vector<PlannedTable> tables;
  std::vector<PlannedUnit> units;
};

/// Builds the columns of `tables` for every profile in `profiles` and lists their units.
Result<ReplicationPlan> make_plan(const std::vector<int>& tables, const std::vector<Profile>& profiles,
                       const ReplicateSettings& settings);

struct Shard {
  int index = 0;  ///< K of K/N
  int count = 1;  ///< N
};

/// The largest shard count N of --shard K/N.
inline constexpr int kMaxShards = 1'000'000;

/// Parses "K/N" exactly: decimal digits only, 1 <= N <= kMaxShards and 0 <= K < N.
Result<Shard> parse_shard(const std::string& text);

enum class ProgressStyle { kNone, kLines, kBar };

struct RunnerOptions {
  int jobs = 1;
  Shard shard;
  std::string out_dir;   ///< "" keeps everything in memory
  bool strict = false;   ///< a corrupt units.jsonl line stops instead of being skipped
  ProgressStyle progress = ProgressStyle::kLines;  ///< on stderr
  nlohmann::json manifest;    ///< written to out_dir/manifest.json; identity checked on resume
};

struct RunOutcome {
  std::vector<UnitRecord> records;  ///< finished units of this shard, in plan order
  std::size_t resumed = 0;          ///< of them, loaded from an earlier run
  std::size_t skipped_lines = 0;    ///< corrupt units.jsonl lines skipped
  bool interrupted = false;
  std::size_t remaining = 0;        ///< units of this shard not finished
};

/// What a units.jsonl text holds for a plan.
struct UnitsText {
  std::vector<UnitRecord> records;   ///< the valid records, each unit once, in file order
  std::vector<std::string> corrupt;  ///< "line N: why", for every other line
  bool unterminated = false;         ///< the last line lacks its newline (a cut-short write)
  bool sealed = false;               ///< its run's manifest is sealed (every line has a check)
};

/// The largest units.jsonl casevac reads: 1 GiB.
inline constexpr std::size_t kUnitsLimit = std::size_t{1} << 30;

/// Set by SIGINT; running units finish, no new one starts.
std::atomic<bool>& interrupt_flag();

/// Runs the plan's units of `options.shard` (resuming from out_dir/units.jsonl).
Result<RunOutcome> run_plan(const ReplicationPlan& plan, const RunnerOptions& options);

/// The records of each planned table's columns, from `records` (any order).
std::vector<std::vector<std::vector<UnitRecord>>> records_by_column(
    const ReplicationPlan& plan, const std::vector<UnitRecord>& records);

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

}  // namespace casevac::cli
