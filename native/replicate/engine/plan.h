// The plan of a run: every (table, profile, column, unit) of the tables asked for, each unit
// with its name and the seed derived from the root seed and that name (so results do not depend
// on --jobs, shards or order), and the shards (--shard K/N) that split it over machines.
#pragma once

#include <string>
#include <vector>

#include "replicate/engine/table.h"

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
Result<ReplicationPlan> make_plan(const std::vector<int>& tables,
                                  const std::vector<Profile>& profiles,
                                  const ReplicateSettings& settings);

struct Shard {
  int index = 0;  ///< K of K/N
  int count = 1;  ///< N
};

/// The largest shard count N of --shard K/N.
inline constexpr int kMaxShards = 1'000'000;

/// Parses "K/N" exactly: decimal digits only, 1 <= N <= kMaxShards and 0 <= K < N.
Result<Shard> parse_shard(const std::string& text);

/// The records of each planned table's columns, from `records` (any order).
std::vector<std::vector<std::vector<UnitRecord>>> records_by_column(
    const ReplicationPlan& plan, const std::vector<UnitRecord>& records);

}  // namespace casevac::cli
