#include "cli/table_run.h"

#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <iostream>

#include "casevac/methods/registry.h"
#include "io/errors.h"
#include "io/text.h"
#include "replicate/engine/executor.h"
#include "replicate/report/render.h"
#include "replicate/report/report.h"

namespace casevac::cli {
namespace {

void stop_at_next_unit(int /*signal*/) {
  interrupt_flag().store(true);
  std::signal(SIGINT, SIG_DFL);  // a second Ctrl-C (or SIGTERM) ends the process at once
  std::signal(SIGTERM, SIG_DFL);
}

}  // namespace

Result<std::vector<Profile>> parse_profiles(const std::string& text, const std::string& flag) {
  if (text == "both") return std::vector<Profile>{Profile::kReference, Profile::kPaper};
  if (text == "all")
    return std::vector<Profile>{Profile::kReference, Profile::kPaper, Profile::kImproved};
  std::vector<Profile> profiles;
  for (const std::string& item : comma_items(text)) {
    const auto profile = parse_profile(item);
    if (!profile) {
      return invalid_input(flag + ": unknown profile " + in_quotes(item) + " (expected " +
                           profile_names() + ", a comma list of them, both or all)");
    }
    if (std::find(profiles.begin(), profiles.end(), *profile) == profiles.end()) {
      profiles.push_back(*profile);
    }
  }
  if (profiles.empty()) return invalid_input(flag + ": must not be empty");
  return profiles;
}

nlohmann::json scenario_object(const Scenario& scenario) {
  return nlohmann::json::parse(scenario_to_json(scenario.spec()));
}

std::vector<std::string> cli_methods() {
  std::vector<std::string> names;
  for (const MethodEntry& entry : method_registry()) {
    if (entry.has_cli) names.emplace_back(entry.name);
  }
  return names;
}

int execute(const ReplicateRequest& request, const Display& display) {
  const auto fail = [&](const Error& error) { return report_error(display.command, error); };
  auto plan = make_plan(request.tables, request.profiles, request.settings);
  if (!plan) return fail(plan.error());
  RunnerOptions run;
  run.jobs = display.jobs;
  run.shard = request.shard;
  run.out_dir = display.out;
  run.strict = display.strict;
  // Progress goes to stderr: a bar on a terminal, a line per unit otherwise, nothing with --quiet.
  run.progress = display.quiet                ? ProgressStyle::kNone
                 : isatty(STDERR_FILENO) != 0 ? ProgressStyle::kBar
                                              : ProgressStyle::kLines;
  run.manifest = make_manifest(request, display.jobs);
  std::signal(SIGINT, stop_at_next_unit);
  std::signal(SIGTERM, stop_at_next_unit);
  const auto outcome = run_plan(*plan, run);
  if (!outcome) return fail(outcome.error());
  if (outcome->interrupted) {
    std::cerr << "casevac " << display.command << ": interrupted; " << outcome->records.size()
              << " units finished, " << outcome->remaining
              << " remain: rerun the same command with the same --out to resume\n";
    return 130;
  }
  auto summaries = summarize_plan(*plan, outcome->records);
  if (!summaries) return fail(summaries.error());
  for (const TableSummary& summary : *summaries) {
    std::cout << (display.json ? to_json(summary).dump() : render_text(summary)) << "\n";
  }
  if (!display.out.empty()) {
    auto written = write_report(display.out, *summaries, run.manifest);
    if (!written) return fail(written.error());
    if (!display.quiet) {
      std::cerr << "casevac " << display.command << ": wrote " << display.out
                << "/report.md and report.html\n";
    }
  }
  return kExitOk;
}

int report_to(const char* command, const std::string& dir, const ReplicationPlan& plan,
              const std::vector<UnitRecord>& records, const nlohmann::json& manifest) {
  auto summaries = summarize_plan(plan, records);
  if (!summaries) return report_error(command, summaries.error());
  auto written = write_report(dir, *summaries, manifest);
  if (!written) return report_error(command, written.error());
  for (const TableSummary& summary : *summaries) std::cout << render_text(summary) << "\n";
  std::cerr << "casevac " << command << ": wrote " << dir << "/report.md and report.html\n";
  return kExitOk;
}

}  // namespace casevac::cli
