// `casevac optimum`: the exact optimum (value iteration over the whole game) of scenarios.
#include <chrono>
#include <iostream>
#include <memory>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "casevac/game/exact.h"
#include "casevac/methods/json_forms.h"
#include "cli/commands.h"
#include "cli/flags.h"
#include "io/errors.h"
#include "io/machine.h"
#include "io/scenario_files.h"
#include "io/text.h"

namespace casevac::cli {
namespace {

struct OptimumOptions {
  std::vector<std::string> scenarios;
  std::string adversary = "scenario";
  bool shared_coin = false;
  bool json = false;
};

// One requested movement: the scenario's own (nullopt) or an override.
using MovementChoice = std::optional<Movement>;

Result<std::vector<MovementChoice>> parse_choices(const std::string& text, bool& skip_invalid) {
  std::vector<MovementChoice> choices;
  skip_invalid = false;
  for (const std::string& item : comma_items(text)) {
    if (item == "all") {
      skip_invalid = true;
      for (Movement m : kMovements) {
        choices.push_back(m);
      }
    } else if (auto movement = parse_adversary(item)) {
      choices.push_back(*movement);
    } else {
      return invalid_input("--adversary: unknown movement " + in_quotes(item) +
                           " (expected scenario, clockwise, counterclockwise, random or all)");
    }
  }
  if (choices.empty()) return invalid_input("--adversary: must not be empty");
  return choices;
}

struct Row {
  std::string file;
  std::string adversary;
  Scenario scenario;
  Rules rules;
};

nlohmann::json row_json(const Row& row, const ExactModel& model, const ExactSolution& solution,
                        double seconds) {
  return {{"scenario", row.scenario.name()},
          {"scenario_file", row.file},
          {"adversary", row.adversary},
          {"shared_random_coin", row.rules.shared_random_coin},
          {"step_cap", row.rules.step_cap ? nlohmann::json(*row.rules.step_cap) : nlohmann::json()},
          {"expected_return", solution.expected_return},
          {"success_probability", solution.success_probability},
          {"states", model.state_count()},
          {"transitions", model.transition_count()},
          {"sweeps", solution.sweeps},
          {"seconds", seconds}};
}

// Builds the (file, movement) rows; invalid combinations are errors unless `skip_invalid`.
Result<std::vector<Row>> build_rows(const OptimumOptions& options,
                                    std::vector<std::string>& notes) {
  bool skip_invalid = false;
  CASEVAC_TRY(const auto choices, parse_choices(options.adversary, skip_invalid));
  std::vector<Row> rows;
  for (const std::string& file : options.scenarios) {
    CASEVAC_TRY(const Scenario base, load_scenario_file(file));
    for (const MovementChoice& choice : choices) {
      auto scenario = casevac::with_adversary(base, choice);
      Rules rules = scenario ? default_rules(*scenario) : Rules{};
      rules.shared_random_coin = options.shared_coin;
      auto valid = scenario ? check_rules(*scenario, rules) : Result<Ok>(scenario.error());
      if (!valid) {
        const std::string message = file + " with --adversary " +
                                    std::string(choice ? movement_name(*choice) : "scenario") +
                                    ": " + valid.error().message;
        if (!skip_invalid) return invalid_input(message);
        notes.push_back("skipped " + message);
        continue;
      }
      rows.push_back({file, movement_label(*scenario), *scenario, rules});
    }
  }
  return rows;
}

void print_table_head() {
  std::cout << "Exact optimum: value iteration over the whole game (expected undiscounted total "
               "reward of the optimal policy, and that policy's success probability)\n\n";
  std::printf("%-16s %-26s %10s %17s %20s %9s\n", "scenario", "adversary", "states",
              "expected return", "success probability", "seconds");
}

int run_optimum(const OptimumOptions& options) {
  std::vector<std::string> notes;
  auto rows = build_rows(options, notes);
  if (!rows) return report_error("optimum", rows.error());
  int solved = 0;
  for (const Row& row : *rows) {
    const auto started = std::chrono::steady_clock::now();
    const ExactOptions limits = exact_options();
    auto model = ExactModel::build(row.scenario, row.rules, limits);
    auto solution = model ? solve_optimum(*model, limits) : Result<ExactSolution>(model.error());
    if (!solution) {
      const Error error{solution.error().code, row.file + ": " + solution.error().message};
      // In a batch, a scenario beyond the exact model's size limit is skipped, like an invalid
      // movement under --adversary all; alone, it is the command's error.
      if (error.code != ErrorCode::kLimitExceeded || rows->size() == 1) {
        return report_error("optimum", error);
      }
      notes.push_back("skipped " + error.message);
      continue;
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    if (solved++ == 0 && !options.json) print_table_head();
    if (options.json) {
      std::cout << dump(row_json(row, *model, *solution, seconds)) << "\n";
    } else {
      std::printf("%-16s %-26s %10d %17s %20s %9.3f\n", one_line(row.scenario.name()).c_str(),
                  (row.adversary + (row.rules.shared_random_coin ? " (shared coin)" : "")).c_str(),
                  model->state_count(), fixed(solution->expected_return).c_str(),
                  fixed(solution->success_probability).c_str(), seconds);
    }
  }
  for (const std::string& note : notes) std::cerr << one_line("casevac optimum: " + note) << "\n";
  if (solved == 0) {  // every row skipped: nothing to show
    return report_error("optimum", invalid_input("--scenario: no scenario (with its --adversary) "
                                                 "could be solved; the notes above say why"));
  }
  return kExitOk;
}

}  // namespace

void add_optimum_command(CLI::App& app, std::function<int()>& run) {
  auto options = std::make_shared<OptimumOptions>();
  CLI::App* command = app.add_subcommand(
      "optimum", "Exact optimum of scenarios: optimal expected return and success probability");
  command->add_option("--scenario", options->scenarios, "Scenario file(s) (JSON)")
      ->check(non_empty_path())
      ->required()
      ->check(CLI::ExistingFile);
  command
      ->add_option("--adversary", options->adversary,
                   "Adversary movement: scenario (each file's own), clockwise, "
                   "counterclockwise, random, a comma list, or all (skips invalid ones)")
      ->capture_default_str();
  command->add_flag("--shared-coin", options->shared_coin,
                    "Random adversaries share one coin per step (the tabular code's rule, E3)");
  command->add_flag("--json", options->json,
                    "One JSON object per (scenario, adversary) line instead of a table");
  command->callback([options, &run] { run = [options] { return run_optimum(*options); }; });
}

}  // namespace casevac::cli
