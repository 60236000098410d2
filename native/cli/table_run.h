// What `casevac replicate` and `casevac compare` share: a request of tables is planned, run by
// the replication engine (--jobs, --out, resume, --shard) and printed (with --out also written
// as the report), and the profile lists and method names both take.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "casevac/game/scenario.h"
#include "replicate/engine/manifest.h"

namespace casevac::cli {

/// How a run shows itself: --out, --jobs, --json, --quiet and --strict, and the command's name.
struct Display {
  std::string command;
  std::string out;
  int jobs = 1;
  bool json = false;
  bool quiet = false;
  bool strict = false;
};

/// Plans `request`, runs it and prints (and with --out writes) its tables; the exit code.
int execute(const ReplicateRequest& request, const Display& display);

/// Summarises `records` of `plan`, writes DIR/report.{md,html} and prints the tables (`report`,
/// `merge`); the exit code.
int report_to(const char* command, const std::string& dir, const ReplicationPlan& plan,
              const std::vector<UnitRecord>& records, const nlohmann::json& manifest);

/// A comma list of profile names, "both" (reference and paper) or "all"; each profile once.
Result<std::vector<Profile>> parse_profiles(const std::string& text, const std::string& flag);

/// A scenario as the comparison's manifest keeps it: its file's JSON, territories as cells.
nlohmann::json scenario_object(const Scenario& scenario);

/// Every method `casevac run` plays, in the registry's order.
std::vector<std::string> cli_methods();

}  // namespace casevac::cli
