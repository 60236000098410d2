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

/// Parses "K/N" with 0 <= K < N.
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

/// Set by SIGINT; running units finish, no new one starts.
std::atomic<bool>& interrupt_flag();

/// Runs the plan's units of `options.shard` (resuming from out_dir/units.jsonl).
Result<RunOutcome> run_plan(const ReplicationPlan& plan, const RunnerOptions& options);

/// The records of each planned table's columns, from `records` (any order).
std::vector<std::vector<std::vector<UnitRecord>>> records_by_column(
    const ReplicationPlan& plan, const std::vector<UnitRecord>& records);

/// Reads a units.jsonl file; corrupt lines are counted (or, with strict, an error naming them).
Result<std::vector<UnitRecord>> read_units(const std::string& path, bool strict,
                                           std::size_t& skipped_lines);

nlohmann::json to_json(const UnitRecord& record);

}  // namespace casevac::cli
