// `casevac run`: one trial or game of one method on one scenario, with its summary and optional
// trace. `--seed` is the unit's own seed: the seed a units.jsonl record lists reproduces it.
#include <chrono>
#include <iostream>
#include <memory>

#include <cstdio>
#include <filesystem>
#include <map>

#include "casevac/learn/dqn.h"
#include "casevac/plan/online.h"
#include "casevac/plan/optimal_method.h"
#include "casevac/learn/tabular.h"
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
  std::optional<int> observations;
  std::optional<double> phi;
  std::optional<uint64_t> estimate_seed;
  std::string dump_lp;
  std::string save_model;
  bool all_epochs = false;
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

// One replication; the trained network played greedily once more (without learning) shows what
// it learned, apart from the exploration that won the replication.
int run_dqn(const RunOptions& options, const Prepared& p) {
  DqnConfig config = dqn_config(p.profile, p.scenario);
  if (options.epochs) config.epochs = *options.epochs;
  if (options.all_epochs) {
    config.stop_at_first_win = false;
    config.capture_fails_replication = false;
  }
  auto valid = check_dqn_config(p.scenario, config);
  if (!valid) return fail(valid.error());
  std::vector<json> trace;
  const auto started = std::chrono::steady_clock::now();
  auto replication = run_dqn_replication(
      p.scenario, config, options.seed, [&](int epoch, const State& start, const State& end) {
        trace.push_back({{"epoch", epoch},
                         {"start_adversaries", start.adversaries},
                         {"steps", end.t},
                         {"return", end.score},
                         {"outcome", status_name(end.status)}});
      });
  if (!replication) return fail(replication.error());
  const double seconds = seconds_since(started);
  if (!options.save_model.empty()) {
    auto written = write_file_atomically(options.save_model, save_mlp(replication->network));
    if (!written) return fail(written.error());
  }
  const State greedy = play_dqn_greedy(p.scenario, config, replication->network, options.seed);
  json summary = header(options, p);
  summary["config"] = to_json(config);
  summary["replication"] = to_json(*replication);
  summary["greedy_game"] = {{"outcome", status_name(greedy.status)},
                            {"reward", greedy.score},
                            {"steps", greedy.t}};
  summary["seconds"] = seconds;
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

int run_online(const RunOptions& options, const Prepared& p) {
  OnlineConfig config = online_config(p.profile, p.scenario);
  if (options.observations) config.observations = *options.observations;
  if (options.phi) config.phi = *options.phi;
  auto valid = check_online_config(config);
  if (!valid) return fail(valid.error());
  std::optional<TransitionEstimate> estimate;
  if (options.estimate_seed) {
    auto made = estimate_transitions(p.scenario, config.observations, config.observed,
                                     *options.estimate_seed);
    if (!made) return fail(made.error());
    estimate = std::move(made).value();
  }
  std::optional<Error> dump_error;
  ModelObserver observer;
  if (!options.dump_lp.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(options.dump_lp, ec);
    if (ec) return fail(invalid_input("--dump-lp " + options.dump_lp + ": cannot create the directory"));
    observer = [&, models = std::map<int, int>()](const State& state, const OnlineModel& model) mutable {
      (void)model;
      char name[64];
      std::snprintf(name, sizeof name, "step-%03d-model-%d.lp", state.t, ++models[state.t]);
      auto written = write_cplex_lp(model.mip, (std::filesystem::path(options.dump_lp) / name).string());
      if (!written && !dump_error) dump_error = written.error();
    };
  }
  const auto started = std::chrono::steady_clock::now();
  auto game = run_online_replication(p.scenario, config, estimate, options.seed, observer);
  if (!game) return fail(game.error());
  if (dump_error) return fail(*dump_error);
  json summary = header(options, p);
  summary["config"] = to_json(config);
  summary["estimate"] = options.estimate_seed ? "seed " + std::to_string(*options.estimate_seed)
                                              : std::string("from the game's seed");
  summary["game"] = to_json(*game, p.scenario);
  summary["seconds"] = seconds_since(started);
  std::vector<json> trace;
  for (std::size_t i = 0; i < game->solves.size(); ++i) {
    json line = {{"t", i}, {"solve", to_json(game->solves[i])}};
    if (i < game->moves.size()) line["action"] = action_name(game->moves[i]);
    trace.push_back(line);
  }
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
  if (options.epochs && options.method != "tabular" && options.method != "dqn") {
    return fail(invalid_input("--epochs: applies to learning methods, not to --method " +
                              options.method));
  }
  if ((options.observations || options.phi || options.estimate_seed || !options.dump_lp.empty()) &&
      options.method != "online") {
    return fail(invalid_input(
        "--observations, --phi, --estimate-seed and --dump-lp apply to --method online only"));
  }
  if ((!options.save_model.empty() || options.all_epochs) && options.method != "dqn") {
    return fail(invalid_input("--save-model and --all-epochs apply to --method dqn only"));
  }
  const Prepared prepared{std::move(scenario).value(), *profile};
  if (options.method == "tabular") return run_tabular(options, prepared);
  if (options.method == "optimum") return run_optimum(options, prepared);
  if (options.method == "online") return run_online(options, prepared);
  if (options.method == "dqn") return run_dqn(options, prepared);
  return fail(invalid_input("--method: unknown method '" + options.method +
                            "' (available: tabular, dqn, online, optimum)"));
}

}  // namespace

void add_run_command(CLI::App& app, std::function<int()>& run) {
  auto options = std::make_shared<RunOptions>();
  CLI::App* command =
      app.add_subcommand("run", "One trial (learning methods) or game (planners) on a scenario");
  command->add_option("--scenario", options->scenario, "Scenario file (JSON)")
      ->required()
      ->check(CLI::ExistingFile);
  command->add_option("--method", options->method, "tabular, dqn, online or optimum")->required();
  command->add_option("--profile", options->profile, "reference (the authors' code) or paper")
      ->capture_default_str();
  command->add_option("--adversary", options->adversary,
                      "scenario (its own), clockwise, counterclockwise or random")
      ->capture_default_str();
  command->add_option("--epochs", options->epochs, "Training epochs (default 1000)")
      ->check(CLI::Range(1, 10'000'000));
  command->add_option("--observations", options->observations,
                      "online: steps the adversaries are watched before the game (k)")
      ->check(CLI::Range(0, 1'000'000));
  command->add_option("--phi", options->phi, "online: importance of avoiding adversaries")
      ->check(CLI::NonNegativeNumber);
  command->add_option("--estimate-seed", options->estimate_seed,
                      "online: estimate from this seed's observations (a per-run column's "
                      "estimate); default: from the game's seed");
  command->add_option("--dump-lp", options->dump_lp,
                      "online: write every step's model as CPLEX LP into this directory");
  command->add_option("--save-model", options->save_model,
                      "dqn: write the trained network to this file (JSON, see core/casevac/learn/mlp.h)");
  command->add_flag("--all-epochs", options->all_epochs,
                    "dqn: play every epoch, a win or a capture ending only its game (a learning "
                    "curve; a replication stops at its first win, and in the paper profile fails at "
                    "its first capture)");
  command->add_option("--seed", options->seed, "The unit's seed")->capture_default_str();
  command->add_flag("--json", options->json, "Print one JSON object");
  command->add_option("--trace", options->trace,
                      "Write the log as JSON lines (tabular, dqn: one per epoch; online, optimum: one per step)");
  command->callback([options, &run] { run = [options] { return run_method(*options); }; });
}

}  // namespace casevac::cli
