// `casevac run`: one trial or game of one method on one scenario, with its summary and optional
// trace. `--seed` is the unit's own seed: the seed a units.jsonl record lists reproduces it.
#include <chrono>
#include <iostream>
#include <memory>

#include "casevac/optimal_method.h"
#include "casevac/tabular.h"
#include "cli_support.h"
#include "commands.h"
#include "method_json.h"

namespace casevac::cli {
namespace {

using nlohmann::json;

struct RunOptions {
  std::string scenario;
  std::string method;
  std::string profile = "reference";
  std::string adversary = "scenario";
  std::optional<int> epochs;
  uint64_t seed = 1;
  bool json = false;
  std::string trace;
};

struct Prepared {
  Scenario scenario;
  Profile profile;
};

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

Result<Ok> write_trace(const std::string& path, const std::vector<json>& lines) {
  std::string content;
  for (const json& line : lines) content += line.dump() + "\n";
  return write_file_atomically(path, content);
}

int fail(const Error& error) {
  std::cerr << "casevac run: " << error.message << "\n";
  return error.code == ErrorCode::kInvalidInput ? kExitBadInput : kExitInternal;
}

// Prints the summary (JSON, or its fields as "key: value" lines) and writes the trace.
int finish(const RunOptions& options, const json& summary, const std::vector<json>& trace) {
  if (!options.trace.empty()) {
    auto written = write_trace(options.trace, trace);
    if (!written) return fail(written.error());
  }
  if (options.json) {
    std::cout << summary.dump() << "\n";
    return kExitOk;
  }
  for (const auto& [key, value] : summary.items()) {
    if (value.is_object()) {
      for (const auto& [inner, v] : value.items()) std::cout << key << "." << inner << ": " << v.dump() << "\n";
    } else {
      std::cout << key << ": " << (value.is_string() ? value.get<std::string>() : value.dump()) << "\n";
    }
  }
  return kExitOk;
}

json header(const RunOptions& options, const Prepared& p) {
  return {{"scenario", p.scenario.name()},
          {"scenario_file", options.scenario},
          {"method", options.method},
          {"profile", profile_name(p.profile)},
          {"adversary", movement_name(p.scenario.patrol(0).movement())},
          {"seed", std::to_string(options.seed)}};
}

int run_tabular(const RunOptions& options, const Prepared& p) {
  const TabularConfig config = tabular_config(p.profile, p.scenario, options.epochs.value_or(1000));
  Rules rules = tabular_rules(p.scenario, config);
  rules.step_cap.reset();
  const auto started = std::chrono::steady_clock::now();
  auto model = ExactModel::build(p.scenario, rules);
  if (!model) return fail(model.error());
  auto optimum = solve_optimum(*model);
  if (!optimum) return fail(optimum.error());
  auto trial = run_tabular_trial(p.scenario, config, options.seed, *model, optimum->expected_return);
  if (!trial) return fail(trial.error());
  json summary = header(options, p);
  summary["config"] = to_json(config);
  summary["exact_optimum"] = optimum->expected_return;
  summary["trial"] = to_json(*trial);
  summary["seconds"] = seconds_since(started);
  std::vector<json> trace;
  for (const TabularEpisode& episode : trial->episodes) trace.push_back(to_json(episode));
  return finish(options, summary, trace);
}

int run_optimum(const RunOptions& options, const Prepared& p) {
  const Rules rules = default_rules(p.scenario);
  auto model = ExactModel::build(p.scenario, rules);
  if (!model) return fail(model.error());
  auto solution = solve_optimum(*model);
  if (!solution) return fail(solution.error());
  OptimalMethod optimal(*model, *solution);
  Rng adversary = Rng::stream(options.seed, "adversary");
  Rng own = Rng::stream(options.seed, "method");
  std::vector<json> trace;
  const State end = play_episode(p.scenario, rules, optimal, adversary, own,
                                 [&](const State& before, Action action, const StepResult& r) {
                                   trace.push_back({{"t", before.t},
                                                    {"action", action_name(action)},
                                                    {"agent", r.next.agent},
                                                    {"reward", r.reward},
                                                    {"status", status_name(r.next.status)}});
                                 })
                        .final_state;
  json summary = header(options, p);
  summary["exact_optimum"] = solution->expected_return;
  summary["success_probability"] = solution->success_probability;
  summary["outcome"] = status_name(end.status);
  summary["reward"] = end.score;
  summary["steps"] = end.t;
  return finish(options, summary, trace);
}

int run_method(const RunOptions& options) {
  const auto profile = parse_profile(options.profile);
  if (!profile) {
    return fail(invalid_input("--profile: must be reference or paper (got '" + options.profile + "')"));
  }
  auto base = load_scenario_file(options.scenario);
  if (!base) return fail(base.error());
  auto scenario = with_adversary(*base, options.adversary);
  if (!scenario) return fail(invalid_input(options.scenario + ": " + scenario.error().message));
  if (options.epochs && options.method == "optimum") {
    return fail(invalid_input("--epochs: applies to learning methods, not to --method optimum"));
  }
  const Prepared prepared{std::move(scenario).value(), *profile};
  if (options.method == "tabular") return run_tabular(options, prepared);
  if (options.method == "optimum") return run_optimum(options, prepared);
  return fail(invalid_input("--method: unknown method '" + options.method +
                            "' (available: tabular, optimum)"));
}

}  // namespace

void add_run_command(CLI::App& app, std::function<int()>& run) {
  auto options = std::make_shared<RunOptions>();
  CLI::App* command =
      app.add_subcommand("run", "One trial (learning methods) or game (planners) on a scenario");
  command->add_option("--scenario", options->scenario, "Scenario file (JSON)")
      ->required()
      ->check(CLI::ExistingFile);
  command->add_option("--method", options->method, "tabular or optimum")->required();
  command->add_option("--profile", options->profile, "reference (the authors' code) or paper")
      ->capture_default_str();
  command->add_option("--adversary", options->adversary,
                      "scenario (its own), clockwise, counterclockwise or random")
      ->capture_default_str();
  command->add_option("--epochs", options->epochs, "Training epochs (default 1000)")
      ->check(CLI::Range(1, 10'000'000));
  command->add_option("--seed", options->seed, "The unit's seed")->capture_default_str();
  command->add_flag("--json", options->json, "Print one JSON object");
  command->add_option("--trace", options->trace,
                      "Write the log as JSON lines (tabular: one per epoch; optimum: one per step)");
  command->callback([options, &run] { run = [options] { return run_method(*options); }; });
}

}  // namespace casevac::cli
