// `casevac replicate`: the paper's tables, ours beside the published figures (and the
// comparison on every shipped scenario, `--tables compare`).
#include <algorithm>
#include <filesystem>
#include <memory>

#include <CLI/CLI.hpp>

#include "casevac/methods/registry.h"
#include "cli/commands.h"
#include "cli/flags.h"
#include "cli/table_run.h"
#include "io/errors.h"
#include "io/scenario_files.h"
#include "io/text.h"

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

// A comma list of table numbers 1-8 and "compare"; "all" is the paper's eight.
Result<std::vector<int>> parse_tables(const std::string& text) {
  std::vector<int> tables;
  if (text == "all") {
    for (const TableDefinition& d : table_definitions()) {
      if (d.number != kCompareTable) tables.push_back(d.number);
    }
    return tables;
  }
  for (const std::string& item : comma_items(text)) {
    const bool number = !item.empty() && item.size() <= 2 &&
                        item.find_first_not_of("0123456789") == std::string::npos &&
                        std::stoi(item) >= 1 && std::stoi(item) <= 8;
    if (!number && item != "compare") {
      return invalid_input("--tables: unknown table '" + item + "' (the paper has tables 1-8; " +
                           "give a comma list of them and compare, or all)");
    }
    const int table = number ? std::stoi(item) : kCompareTable;
    if (std::find(tables.begin(), tables.end(), table) == tables.end()) {
      tables.push_back(table);  // a table listed twice is one table
    }
  }
  if (tables.empty()) return invalid_input("--tables: must not be empty");
  return tables;
}

Result<std::vector<int>> parse_observations(const std::string& text) {
  std::vector<int> values;
  if (text.empty()) return values;
  for (const std::string& item : comma_items(text)) {
    if (item.empty() || item.size() > 7 ||
        item.find_first_not_of("0123456789") != std::string::npos || std::stoi(item) < 1 ||
        std::stoi(item) > kMaxObservations) {
      return invalid_input("--observations: expected a comma list of integers 1.." +
                           std::to_string(kMaxObservations) + " (got " + in_quotes(item) + ")");
    }
    values.push_back(std::stoi(item));
  }
  return values;
}

int replicate_failed(const Error& error) {
  return report_error("replicate", error);
}

// The comparison on every shipped scenario with every method (`replicate --tables compare`).
Result<CompareSettings> shipped_comparison() {
  CompareSettings compare;
  std::vector<std::filesystem::path> files;
  const std::string dir = assets_dir() + "/scenarios";
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    if (entry.path().extension() == ".json") files.push_back(entry.path());
  }
  if (ec)
    return invalid_input(dir + ": cannot list the shipped scenarios (" + ec.message() +
                         "; set CASEVAC_ASSETS to casevac's assets directory)");
  std::sort(files.begin(), files.end());
  for (const auto& file : files) {
    CASEVAC_TRY(const Scenario scenario, load_scenario_file(file));
    compare.scenarios.push_back(scenario_object(scenario));
  }
  compare.methods = cli_methods();
  return compare;
}

int run_replicate(const ReplicateOptions& options) {
  auto tables = parse_tables(options.tables);
  if (!tables) return replicate_failed(tables.error());
  auto profiles = parse_profiles(options.profile, "--profile");
  if (!profiles) return replicate_failed(profiles.error());
  auto observations = parse_observations(options.observations);
  if (!observations) return replicate_failed(observations.error());
  auto seed = parse_seed(options.seed, "--seed");
  if (!seed) return replicate_failed(seed.error());
  auto shard = parse_shard(options.shard);
  if (!shard) return replicate_failed(shard.error());
  if (options.estimate != "per-run" && options.estimate != "per-replication") {
    return replicate_failed(invalid_input("--estimate: must be per-run or per-replication (got '" +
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
  if (std::find(request.tables.begin(), request.tables.end(), kCompareTable) !=
      request.tables.end()) {
    auto compare = shipped_comparison();
    if (!compare) return replicate_failed(compare.error());
    settings.compare = std::move(compare).value();
  }
  return execute(request, {"replicate", options.out, options.jobs, options.json, options.quiet,
                           options.strict});
}

}  // namespace

void add_replicate_command(CLI::App& app, std::function<int()>& run) {
  auto options = std::make_shared<ReplicateOptions>();
  CLI::App* command = app.add_subcommand(
      "replicate", "The paper's tables (1-8): ours beside the published figures");
  command->add_option("--tables", options->tables, "Tables to run: a comma list (e.g. 1,5) or all")
      ->capture_default_str();
  command
      ->add_option("--profile", options->profile,
                   "reference (the authors' code), paper, improved, a comma list, both "
                   "(reference,paper) or all")
      ->capture_default_str();
  command
      ->add_option("--out", options->out,
                   "Directory for units.jsonl and manifest.json (rerunning resumes)")
      ->check(non_empty_path());
  command->add_option("--trials", options->trials, "Trials per column of Tables 1 and 5")
      ->check(decimal_integer())
      ->check(CLI::Range(1, kMaxUnitsPerColumn));
  command->add_option("--reps", options->reps, "Replications per column of Tables 2-4 and 6-8")
      ->check(decimal_integer())
      ->check(CLI::Range(1, kMaxUnitsPerColumn));
  command->add_option("--seed", options->seed, "Root seed; every unit derives its own")
      ->capture_default_str();
  command->add_option("--jobs", options->jobs, "Units run on this many threads (same results)")
      ->check(decimal_integer())
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  command->add_option("--shard", options->shard, "Run only the units whose index is K mod N")
      ->capture_default_str();
  command
      ->add_option("--observations", options->observations,
                   "Observation counts for Tables 4 and 8 (comma list)")
      ->check(non_empty_value());
  command
      ->add_option("--estimate", options->estimate,
                   "Online planner estimate: per-run (the authors') or per-replication")
      ->capture_default_str();
  command->add_flag("--quick", options->quick, "Reduced sizes (stated in the output)");
  command->add_flag("--json", options->json, "One JSON object per table instead of text");
  command->add_flag("--strict", options->strict, "Stop at a corrupt units.jsonl line");
  command->add_flag("--quiet", options->quiet, "No progress output");
  command->callback([options, &run] { run = [options] { return run_replicate(*options); }; });
}

}  // namespace casevac::cli
