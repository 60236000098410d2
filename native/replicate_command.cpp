// `casevac replicate`: the paper's tables, ours beside the published figures.
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <iostream>
#include <memory>
#include <sstream>

#include <CLI/CLI.hpp>

#include "casevac/game/rng.h"
#include "casevac/session/registry.h"
#include "cli_support.h"
#include "commands.h"
#include "replicate/manifest.h"
#include "replicate/render.h"
#include "replicate/report.h"
#include "replicate/runner.h"

namespace casevac::cli {
namespace {

struct ReplicateOptions {
  std::string tables = "all";
  std::string profile = "reference";
  std::string out;
  std::optional<int> trials;
  std::optional<int> reps;
  std::string seed = "1";
  int jobs = 1;
  bool quick = false;
  bool json = false;
  bool quiet = false;
  bool strict = false;
  std::string shard = "0/1";
  std::string observations;
  std::string estimate = "per-run";
};

Result<std::vector<int>> parse_tables(const std::string& text) {
  std::vector<int> tables;
  if (text == "all") {
    for (const TableDefinition& d : table_definitions()) tables.push_back(d.number);
    return tables;
  }
  std::stringstream stream(text);
  std::string item;
  while (std::getline(stream, item, ',')) {
    if (item.empty() || item.find_first_not_of("0123456789") != std::string::npos ||
        item.size() > 2 || std::stoi(item) < 1 || std::stoi(item) > 8) {
      return invalid_input("--tables: unknown table '" + item + "' (the paper has tables 1-8; " +
                           "give a comma list or all)");
    }
    if (std::find(tables.begin(), tables.end(), std::stoi(item)) == tables.end()) {
      tables.push_back(std::stoi(item));  // a table listed twice is one table
    }
  }
  if (tables.empty()) return invalid_input("--tables: must not be empty");
  return tables;
}

// A comma list of profile names, "both" (reference and paper) or "all"; each profile once.
Result<std::vector<Profile>> parse_profiles(const std::string& text) {
  if (text == "both") return std::vector<Profile>{Profile::kReference, Profile::kPaper};
  if (text == "all") return std::vector<Profile>{Profile::kReference, Profile::kPaper, Profile::kImproved};
  std::vector<Profile> profiles;
  std::stringstream stream(text);
  std::string item;
  while (std::getline(stream, item, ',')) {
    const auto profile = parse_profile(item);
    if (!profile) {
      return invalid_input("--profile: unknown profile " + in_quotes(item) + " (expected " +
                           profile_names() + ", a comma list of them, both or all)");
    }
    if (std::find(profiles.begin(), profiles.end(), *profile) == profiles.end()) {
      profiles.push_back(*profile);
    }
  }
  if (profiles.empty()) return invalid_input("--profile: must not be empty");
  return profiles;
}

Result<std::vector<int>> parse_observations(const std::string& text) {
  std::vector<int> values;
  if (text.empty()) return values;
  std::stringstream stream(text);
  std::string item;
  while (std::getline(stream, item, ',')) {
    if (item.empty() || item.size() > 7 || item.find_first_not_of("0123456789") != std::string::npos ||
        std::stoi(item) < 1 || std::stoi(item) > kMaxObservations) {
      return invalid_input("--observations: expected a comma list of integers 1.." +
                           std::to_string(kMaxObservations) + " (got " + in_quotes(item) + ")");
    }
    values.push_back(std::stoi(item));
  }
  return values;
}

void on_interrupt(int /*signal*/) {
  interrupt_flag().store(true);
  std::signal(SIGINT, SIG_DFL);  // a second Ctrl-C ends the process at once
}

int fail(const Error& error) { return report_error("replicate", error); }

int run_replicate(const ReplicateOptions& options) {
  auto tables = parse_tables(options.tables);
  if (!tables) return fail(tables.error());
  auto profiles = parse_profiles(options.profile);
  if (!profiles) return fail(profiles.error());
  auto observations = parse_observations(options.observations);
  if (!observations) return fail(observations.error());
  auto seed = parse_seed(options.seed, "--seed");
  if (!seed) return fail(seed.error());
  auto shard = parse_shard(options.shard);
  if (!shard) return fail(shard.error());
  if (options.estimate != "per-run" && options.estimate != "per-replication") {
    return fail(invalid_input("--estimate: must be per-run or per-replication (got '" +
                              options.estimate + "')"));
  }
  ReplicateRequest request;
  request.tables = *tables;
  request.profiles = *profiles;
  request.shard = *shard;
  ReplicateSettings& settings = request.settings;
  settings.seed = *seed;
  settings.trials = options.trials;
  settings.replications = options.reps;
  settings.quick = options.quick;
  settings.observations = *observations;
  settings.estimate = options.estimate;
  auto plan = make_plan(request.tables, request.profiles, settings);
  if (!plan) return fail(plan.error());
  RunnerOptions run;
  run.jobs = options.jobs;
  run.shard = *shard;
  run.out_dir = options.out;
  run.strict = options.strict;
  // Progress goes to stderr: a bar on a terminal, a line per unit otherwise, nothing with --quiet.
  run.progress = options.quiet                  ? ProgressStyle::kNone
                 : isatty(STDERR_FILENO) != 0 ? ProgressStyle::kBar
                                                : ProgressStyle::kLines;
  run.manifest = make_manifest(request, options.jobs);
  std::signal(SIGINT, on_interrupt);
  const auto outcome = run_plan(*plan, run);
  if (!outcome) return fail(outcome.error());
  if (outcome->interrupted) {
    std::cerr << "casevac replicate: interrupted; " << outcome->records.size()
              << " units finished, " << outcome->remaining
              << " remain: rerun the same command with the same --out to resume\n";
    return 130;
  }
  auto summaries = summarize_plan(*plan, outcome->records);
  if (!summaries) return fail(summaries.error());
  for (const TableSummary& summary : *summaries) {
    std::cout << (options.json ? to_json(summary).dump() : render_text(summary)) << "\n";
  }
  if (!options.out.empty()) {
    auto written = write_report(options.out, *summaries, run.manifest);
    if (!written) return fail(written.error());
    if (!options.quiet) {
      std::cerr << "casevac replicate: wrote " << options.out << "/report.md and report.html\n";
    }
  }
  return kExitOk;
}

}  // namespace

void add_replicate_command(CLI::App& app, std::function<int()>& run) {
  auto options = std::make_shared<ReplicateOptions>();
  CLI::App* command = app.add_subcommand(
      "replicate", "The paper's tables (1-8): ours beside the published figures");
  command->add_option("--tables", options->tables, "Tables to run: a comma list (e.g. 1,5) or all")
      ->capture_default_str();
  command->add_option("--profile", options->profile, "reference (the authors' code), paper, improved, a comma list, both (reference,paper) or all")
      ->capture_default_str();
  command->add_option("--out", options->out,
                      "Directory for units.jsonl and manifest.json (rerunning resumes)");
  command->add_option("--trials", options->trials, "Trials per column of Tables 1 and 5")
      ->check(CLI::Range(1, kMaxUnitsPerColumn));
  command->add_option("--reps", options->reps, "Replications per column of Tables 2-4 and 6-8")
      ->check(CLI::Range(1, kMaxUnitsPerColumn));
  command->add_option("--seed", options->seed, "Root seed; every unit derives its own")
      ->capture_default_str();
  command->add_option("--jobs", options->jobs, "Units run on this many threads (same results)")
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  command->add_option("--shard", options->shard, "Run only the units whose index is K mod N")
      ->capture_default_str();
  command->add_option("--observations", options->observations,
                      "Observation counts for Tables 4 and 8 (comma list)");
  command->add_option("--estimate", options->estimate,
                      "Online planner estimate: per-run (the authors') or per-replication")
      ->capture_default_str();
  command->add_flag("--quick", options->quick, "Reduced sizes (stated in the output)");
  command->add_flag("--json", options->json, "One JSON object per table instead of text");
  command->add_flag("--strict", options->strict, "Stop at a corrupt units.jsonl line");
  command->add_flag("--quiet", options->quiet, "No progress output");
  command->callback([options, &run] { run = [options] { return run_replicate(*options); }; });
}

}  // namespace casevac::cli
