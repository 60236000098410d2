// The report of a replication directory: DIR/report.md and a self-contained DIR/report.html
// (inline CSS and SVG, no external files) with every table beside the published figures, 95%
// intervals, the exact optimum of each game, the differences, and charts.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "replicate/engine/plan.h"
#include "replicate/engine/run_directory.h"
#include "replicate/engine/table.h"

namespace casevac::cli {

/// Every planned table summarised from `records` beside assets/paper-results.json.
Result<std::vector<TableSummary>> summarize_plan(const ReplicationPlan& plan,
                                                 const std::vector<UnitRecord>& records);

std::string report_markdown(const std::vector<TableSummary>& summaries,
                            const nlohmann::json& manifest);
std::string report_html(const std::vector<TableSummary>& summaries, const nlohmann::json& manifest);

/// An SVG drawing of `chart` (inline-able in HTML).
std::string chart_svg(const Chart& chart);

/// A replication directory: its manifest, the plan it describes and its finished units, read
/// under a shared lock (no run writes it meanwhile; the lock is held as long as this is).
struct LoadedRun {
  nlohmann::json manifest;
  ReplicationPlan plan;
  std::vector<UnitRecord> records;
  std::size_t skipped_lines = 0;
  std::optional<DirectoryLock> lock;
};

/// Reads DIR/manifest.json and DIR/units.jsonl: each corruption a warning (its units skipped),
/// or with `strict` an error. A directory that a run is writing is refused.
Result<LoadedRun> load_run(const std::string& dir, bool strict);

/// Writes DIR/report.md and DIR/report.html atomically.
Result<Ok> write_report(const std::string& dir, const std::vector<TableSummary>& summaries,
                        const nlohmann::json& manifest);

}  // namespace casevac::cli
