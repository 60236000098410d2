// `casevac replicate`: the paper's tables, ours beside the published figures; and `casevac
// compare`: every method against the exact optimum on any scenario (the comparison table, run
// by the same runner, so --jobs, --out, resume, --shard and merge work alike).
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <iostream>
#include <memory>

#include <CLI/CLI.hpp>

#include "casevac/game/rng.h"
#include "casevac/session/registry.h"
#include "cli_flags.h"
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

// A comma list of profile names, "both" (reference and paper) or "all"; each profile once.
Result<std::vector<Profile>> parse_profiles(const std::string& text, const std::string& flag) {
  if (text == "both") return std::vector<Profile>{Profile::kReference, Profile::kPaper};
  if (text == "all") return std::vector<Profile>{Profile::kReference, Profile::kPaper, Profile::kImproved};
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

Result<std::vector<int>> parse_observations(const std::string& text) {
  std::vector<int> values;
  if (text.empty()) return values;
  for (const std::string& item : comma_items(text)) {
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
  std::signal(SIGINT, SIG_DFL);  // a second Ctrl-C (or SIGTERM) ends the process at once
  std::signal(SIGTERM, SIG_DFL);
}

int fail(const Error& error) { return report_error("replicate", error); }

// How a run shows itself: --out, --jobs, --json, --quiet and --strict, and the command's name.
struct Display {
  std::string command;
  std::string out;
  int jobs = 1;
  bool json = false;
  bool quiet = false;
  bool strict = false;
};

// A scenario as the comparison's manifest keeps it: its file's JSON, territories as cells.
nlohmann::json scenario_object(const Scenario& scenario) {
  return nlohmann::json::parse(scenario_to_json(scenario.spec()));
}

// Every method `casevac run` plays, in the registry's order.
std::vector<std::string> shipped_comparison_methods() {
  std::vector<std::string> names;
  for (const MethodEntry& entry : method_registry()) {
    if (entry.has_cli) names.emplace_back(entry.name);
  }
  return names;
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
  if (ec) return invalid_input(dir + ": cannot list the shipped scenarios (" + ec.message() +
                               "; set CASEVAC_ASSETS to casevac's assets directory)");
  std::sort(files.begin(), files.end());
  for (const auto& file : files) {
    CASEVAC_TRY(const Scenario scenario, load_scenario_file(file));
    compare.scenarios.push_back(scenario_object(scenario));
  }
  compare.methods = shipped_comparison_methods();
  return compare;
}

// Plans `request`, runs it and prints (and with --out writes) its tables.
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
  run.progress = display.quiet                  ? ProgressStyle::kNone
                 : isatty(STDERR_FILENO) != 0 ? ProgressStyle::kBar
                                                : ProgressStyle::kLines;
  run.manifest = make_manifest(request, display.jobs);
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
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

int run_replicate(const ReplicateOptions& options) {
  auto tables = parse_tables(options.tables);
  if (!tables) return fail(tables.error());
  auto profiles = parse_profiles(options.profile, "--profile");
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
  if (std::find(request.tables.begin(), request.tables.end(), kCompareTable) != request.tables.end()) {
    auto compare = shipped_comparison();
    if (!compare) return fail(compare.error());
    settings.compare = std::move(compare).value();
  }
  return execute(request, {"replicate", options.out, options.jobs, options.json, options.quiet,
                           options.strict});
}

struct CompareOptions {
  std::vector<std::string> scenarios;
  std::string adversaries = "scenario";
  std::string methods = "all";
  std::string profiles = "improved";
  std::optional<int> games;
  std::string seed = "1";
  std::string shard = "0/1";
  bool quick = false;
  Display display;  ///< its command set by run_compare
};

// A comma list, each item once, in the order given.
std::vector<std::string> comma_list(const std::string& text) {
  std::vector<std::string> items;
  for (const std::string& item : comma_items(text)) {
    if (std::find(items.begin(), items.end(), item) == items.end()) items.push_back(item);
  }
  return items;
}

// The request of `casevac compare`: every flag checked, every scenario file read and validated.
Result<ReplicateRequest> compare_request(const CompareOptions& options) {
  ReplicateRequest request;
  request.tables = {kCompareTable};
  CASEVAC_TRY(request.profiles, parse_profiles(options.profiles, "--profiles"));
  CASEVAC_TRY(request.shard, parse_shard(options.shard));
  ReplicateSettings& settings = request.settings;
  CASEVAC_TRY(settings.seed, parse_seed(options.seed, "--seed"));
  settings.quick = options.quick;
  CompareSettings& compare = settings.compare;
  compare.games = options.games;
  for (const std::string& file : options.scenarios) {
    CASEVAC_TRY(const Scenario scenario, load_scenario_file(file));
    compare.scenarios.push_back(scenario_object(scenario));
  }
  compare.adversaries = comma_list(options.adversaries);
  for (const std::string& keyword : compare.adversaries) {
    auto valid = parse_adversary(keyword);
    if (!valid && keyword != "all") return invalid_input("--adversary: " + valid.error().message);
  }
  if (compare.adversaries.empty()) return invalid_input("--adversary: must not be empty");
  compare.methods = options.methods == "all" ? shipped_comparison_methods() : comma_list(options.methods);
  for (const std::string& name : compare.methods) {
    auto entry = find_method(name);
    if (!entry || !(*entry)->has_cli) {
      std::string known;
      for (const std::string& m : shipped_comparison_methods()) known += (known.empty() ? "" : ", ") + m;
      return invalid_input("--methods: unknown method " + in_quotes(name) +
                           " (expected a comma list of " + known + ", or all)");
    }
  }
  if (compare.methods.empty()) return invalid_input("--methods: must not be empty");
  return request;
}

int run_compare(const CompareOptions& options) {
  auto request = compare_request(options);
  if (!request) return report_error("compare", request.error());
  Display display = options.display;
  display.command = "compare";
  return execute(*request, display);
}

}  // namespace

void add_compare_command(CLI::App& app, std::function<int()>& run) {
  auto options = std::make_shared<CompareOptions>();
  CLI::App* command = app.add_subcommand(
      "compare", "Every method against the exact optimum on any scenario: success, return, "
                 "regret and cost per method and profile");
  command->add_option("--scenario", options->scenarios, "Scenario files (one block each)")
      ->required()
      ->expected(1, -1);
  command->add_option("--adversary", options->adversaries,
                      "Adversary movements: a comma list of scenario (as the file says), "
                      "clockwise, counterclockwise, random, or all (the three, skipping those a "
                      "territory does not allow)")
      ->capture_default_str();
  command->add_option("--methods", options->methods, "Methods: a comma list or all")
      ->capture_default_str();
  command->add_option("--profiles", options->profiles,
                      "Profiles: a comma list of reference, paper, improved, both or all")
      ->capture_default_str();
  command->add_option("--games", options->games,
                      "Units per method (trials, replications or games; default 10, --quick 3)")
      ->check(decimal_integer())
      ->check(CLI::Range(1, kMaxUnitsPerColumn));
  command->add_option("--seed", options->seed, "Root seed; every unit derives its own")
      ->capture_default_str();
  command->add_option("--jobs", options->display.jobs, "Units run on this many threads (same results)")
      ->check(decimal_integer())
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  command->add_option("--out", options->display.out,
                      "Directory for units.jsonl, manifest.json and the report (rerunning resumes)")
      ->check(non_empty_path());
  command->add_option("--shard", options->shard, "Run only the units whose index is K mod N")
      ->capture_default_str();
  command->add_flag("--quick", options->quick, "Fewer units (stated in the output)");
  command->add_flag("--json", options->display.json, "One JSON object instead of text");
  command->add_flag("--strict", options->display.strict, "Stop at a corrupt units.jsonl line");
  command->add_flag("--quiet", options->display.quiet, "No progress output");
  command->callback([options, &run] { run = [options] { return run_compare(*options); }; });
}

void add_replicate_command(CLI::App& app, std::function<int()>& run) {
  auto options = std::make_shared<ReplicateOptions>();
  CLI::App* command = app.add_subcommand(
      "replicate", "The paper's tables (1-8): ours beside the published figures");
  command->add_option("--tables", options->tables, "Tables to run: a comma list (e.g. 1,5) or all")
      ->capture_default_str();
  command->add_option("--profile", options->profile, "reference (the authors' code), paper, improved, a comma list, both (reference,paper) or all")
      ->capture_default_str();
  command->add_option("--out", options->out,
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
