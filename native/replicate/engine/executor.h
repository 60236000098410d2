// Running a plan: its units of one shard on N threads (no more than units), with progress on
// stderr, resuming from and appending to a run directory, and a clean stop on Ctrl-C or SIGTERM
// (running units finish, the rest are left for a rerun).
#pragma once

#include <atomic>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "replicate/engine/plan.h"

namespace casevac::cli {

enum class ProgressStyle { kNone, kLines, kBar };

struct RunnerOptions {
  int jobs = 1;
  Shard shard;
  std::string out_dir;  ///< "" keeps everything in memory
  bool strict = false;  ///< a corrupt units.jsonl line stops instead of being skipped
  ProgressStyle progress = ProgressStyle::kLines;  ///< on stderr
  nlohmann::json manifest;  ///< written to out_dir/manifest.json; identity checked on resume
};

struct RunOutcome {
  std::vector<UnitRecord> records;  ///< finished units of this shard, in plan order
  std::size_t resumed = 0;          ///< of them, loaded from an earlier run
  std::size_t skipped_lines = 0;    ///< corrupt units.jsonl lines skipped
  bool interrupted = false;
  std::size_t remaining = 0;  ///< units of this shard not finished
};

/// Set by SIGINT; running units finish, no new one starts.
std::atomic<bool>& interrupt_flag();

/// Runs the plan's units of `options.shard` (resuming from out_dir/units.jsonl).
Result<RunOutcome> run_plan(const ReplicationPlan& plan, const RunnerOptions& options);

}  // namespace casevac::cli
