// `casevac compare`: every method against the exact optimum on any scenario (the comparison
// table, run by the replication engine, so --jobs, --out, resume, --shard and merge work as for
// `casevac replicate`).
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
  compare.methods = options.methods == "all" ? cli_methods() : comma_list(options.methods);
  for (const std::string& name : compare.methods) {
    auto entry = find_method(name);
    if (!entry || !(*entry)->has_cli) {
      std::string known;
      for (const std::string& m : cli_methods()) known += (known.empty() ? "" : ", ") + m;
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
  CLI::App* command =
      app.add_subcommand("compare",
                         "Every method against the exact optimum on any scenario: success, return, "
                         "regret and cost per method and profile");
  command->add_option("--scenario", options->scenarios, "Scenario files (one block each)")
      ->check(non_empty_path())
      ->required()
      ->expected(1, -1);
  command
      ->add_option("--adversary", options->adversaries,
                   "Adversary movements: a comma list of scenario (as the file says), "
                   "clockwise, counterclockwise, random, or all (the three, skipping those a "
                   "territory does not allow)")
      ->capture_default_str();
  command->add_option("--methods", options->methods, "Methods: a comma list or all")
      ->capture_default_str();
  command
      ->add_option("--profiles", options->profiles,
                   "Profiles: a comma list of reference, paper, improved, both or all")
      ->capture_default_str();
  command
      ->add_option("--games", options->games,
                   "Units per method (trials, replications or games; default 10, --quick 3)")
      ->check(decimal_integer())
      ->check(CLI::Range(1, kMaxUnitsPerColumn));
  command->add_option("--seed", options->seed, "Root seed; every unit derives its own")
      ->capture_default_str();
  command
      ->add_option("--jobs", options->display.jobs, "Units run on this many threads (same results)")
      ->check(decimal_integer())
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  command
      ->add_option("--out", options->display.out,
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

}  // namespace casevac::cli
