// `casevac run`: one unit (a trial, replication or game) of one method on one scenario, with its
// summary and optional trace. The method comes from the registry (core/casevac/session/
// registry.h), which also says which flags apply to it. `--seed` is the unit's own seed: the seed
// a units.jsonl record lists reproduces it.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include <CLI/CLI.hpp>

#include "casevac/session/json_forms.h"
#include "casevac/session/registry.h"
#include "cli_flags.h"
#include "cli_support.h"
#include "commands.h"

namespace casevac::cli {
namespace {

using nlohmann::json;

struct RunFlags {
  std::string scenario;
  std::string method;
  std::optional<std::string> profile;
  std::string adversary = "scenario";
  std::optional<int> epochs;
  std::optional<int> observations;
  std::optional<double> phi;
  std::optional<std::string> estimate_seed;
  bool all_epochs = false;
  std::string dump_lp;
  std::string save_model;
  std::string trace;
  std::string seed = "1";
  bool json = false;
};

int run_failed(const Error& error) {
  return report_error("run", error);
}

// The registry's parameters and hooks that were given but do not apply to `entry`.
Result<Ok> check_applicable(const RunFlags& flags, const MethodEntry& entry) {
  const std::pair<Param, bool> params[] = {{Param::kEpochs, flags.epochs.has_value()},
                                           {Param::kObservations, flags.observations.has_value()},
                                           {Param::kPhi, flags.phi.has_value()},
                                           {Param::kEstimateSeed, flags.estimate_seed.has_value()},
                                           {Param::kAllEpochs, flags.all_epochs}};
  for (const auto& [param, given] : params) {
    if (given && !entry.uses(param)) {
      return invalid_input("--" + std::string(param_info(param).name) + ": applies to --method " +
                           methods_using(param) + " only, not to --method " +
                           std::string(entry.name));
    }
  }
  const std::pair<Hook, bool> hooks[] = {{Hook::kTrace, !flags.trace.empty()},
                                         {Hook::kSaveModel, !flags.save_model.empty()},
                                         {Hook::kDumpLp, !flags.dump_lp.empty()}};
  for (const auto& [hook, given] : hooks) {
    if (given && !entry.offers(hook)) {
      return invalid_input("--" + std::string(hook_info(hook).name) + ": applies to --method " +
                           methods_offering(hook) + " only, not to --method " +
                           std::string(entry.name));
    }
  }
  if (flags.profile && entry.profiles.empty()) {
    return invalid_input("--profile: --method " + std::string(entry.name) + " has no profiles");
  }
  return Ok{};
}

// The result files and directories the flags name.
std::vector<NamedPath> outputs(const RunFlags& flags) {
  std::vector<NamedPath> paths;
  for (const auto& [flag, path] : {std::pair{"--trace", &flags.trace},
                                   {"--save-model", &flags.save_model},
                                   {"--dump-lp", &flags.dump_lp}}) {
    if (!path->empty()) paths.push_back({flag, *path});
  }
  return paths;
}

Result<MethodParams> params_of(const RunFlags& flags, const MethodEntry& entry) {
  MethodParams params;
  params.profile = entry.default_profile();
  if (flags.profile) {
    const auto profile = parse_profile(*flags.profile);
    if (!profile) {
      return invalid_input("--profile: unknown profile " + in_quotes(*flags.profile) +
                           " (expected one of " + profile_names() + ")");
    }
    params.profile = *profile;
  }
  params.epochs = flags.epochs;
  params.observations = flags.observations;
  params.phi = flags.phi;
  if (flags.estimate_seed) {
    CASEVAC_TRY(params.estimate_seed, parse_seed(*flags.estimate_seed, "--estimate-seed"));
  }
  params.all_epochs = flags.all_epochs;
  auto valid = check_params(entry, params);
  if (!valid) return invalid_input("--" + valid.error().message);
  return params;
}

// The CLI's extras as unit hooks: the trace streamed into its result file, the network and LP
// models written as they come; a failed write is kept in `error` (the first one).
struct Extras {
  std::optional<ResultFile> trace;
  std::optional<Error> error;
  UnitHooks hooks{.clock = steady_seconds};

  void keep(const Result<Ok>& written) {
    if (!written && !error) error = written.error();
  }
};

// A progress line on stderr while a learner trains: epochs, environment steps and the time left
// at the pace so far, redrawn at most 5 times a second and erased at the end.
class ProgressLine {
 public:
  void update(const UnitProgress& progress) {
    const auto now = std::chrono::steady_clock::now();
    if (progress.epochs_done < progress.epochs && now - shown_ < std::chrono::milliseconds(200))
      return;
    shown_ = now;
    const double elapsed = std::chrono::duration<double>(now - started_).count();
    const double left = elapsed / progress.epochs_done * (progress.epochs - progress.epochs_done);
    const int seconds = static_cast<int>(left + 0.5);
    std::fprintf(stderr, "\rcasevac run: epoch %d of %d, %lld steps, ETA %d:%02d:%02d   ",
                 progress.epochs_done, progress.epochs, static_cast<long long>(progress.steps),
                 seconds / 3600, seconds / 60 % 60, seconds % 60);
    drawn_ = true;
  }
  ~ProgressLine() {
    if (drawn_) std::fprintf(stderr, "\r\033[K");
  }

 private:
  std::chrono::steady_clock::time_point started_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point shown_{};
  bool drawn_ = false;
};

Result<Ok> install_extras(const RunFlags& flags, Extras& extras, ProgressLine* progress) {
  if (!flags.trace.empty()) {
    CASEVAC_TRY(extras.trace, ResultFile::open(flags.trace));
    extras.hooks.trace = [&extras](std::string line) {
      line += '\n';
      if (!extras.error) extras.keep(extras.trace->write(line));
    };
  }
  if (!flags.save_model.empty()) {
    extras.hooks.network = [&extras, path = flags.save_model](std::string network) {
      extras.keep(write_file_atomically(path, network));
    };
  }
  if (!flags.dump_lp.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(flags.dump_lp, ec);
    if (ec) return invalid_input("--dump-lp " + flags.dump_lp + ": cannot create the directory");
    extras.hooks.model = [&extras, dir = flags.dump_lp](int t, int model, const MipModel& mip) {
      char name[64];
      std::snprintf(name, sizeof name, "step-%03d-model-%d.lp", t, model);
      extras.keep(write_cplex_lp(mip, (std::filesystem::path(dir) / name).string()));
    };
  }
  if (progress != nullptr) {
    extras.hooks.progress = [progress](const UnitProgress& p) { progress->update(p); };
  }
  return Ok{};
}

// Prints the summary (JSON, or its fields as "key: value" lines).
void print(const json& summary, bool as_json) {
  if (as_json) {
    std::cout << dump(summary) << "\n";
    return;
  }
  for (const auto& [key, value] : summary.items()) {
    if (value.is_object()) {
      for (const auto& [inner, v] : value.items())
        std::cout << key << "." << inner << ": " << dump(v) << "\n";
    } else {
      std::cout << key << ": "
                << (value.is_string() ? one_line(value.get<std::string>()) : dump(value)) << "\n";
    }
  }
}

int run_unit(const RunFlags& flags) {
  auto found = find_method(flags.method);
  if (!found) return run_failed(invalid_input("--" + found.error().message));
  const MethodEntry& entry = **found;
  if (!entry.has_cli) {
    return run_failed(
        invalid_input("--method: " + std::string(entry.name) + " is played on the page only"));
  }
  if (auto applicable = check_applicable(flags, entry); !applicable)
    return run_failed(applicable.error());
  if (auto distinct = check_distinct_paths({{"--scenario", flags.scenario}}, outputs(flags));
      !distinct) {
    return run_failed(distinct.error());
  }
  auto params = params_of(flags, entry);
  if (!params) return run_failed(params.error());
  auto seed = parse_seed(flags.seed, "--seed");
  if (!seed) return run_failed(seed.error());
  auto movement = parse_adversary(flags.adversary);
  if (!movement) return run_failed(invalid_input("--" + movement.error().message));
  auto base = load_scenario_file(flags.scenario);
  if (!base) return run_failed(base.error());
  auto scenario = with_adversary(*base, *movement);
  if (!scenario) return run_failed(invalid_input(flags.scenario + ": " + scenario.error().message));
  ExactOptimum optimum(*scenario, default_rules(*scenario), exact_options());
  auto method = make_method(entry, {*scenario, *params, *seed, optimum});
  if (!method) return run_failed(method.error());
  const bool terminal = isatty(STDERR_FILENO) != 0;
  exit_on_interrupt(terminal ? "\ncasevac run: interrupted; no result file was written\n"
                             : "casevac run: interrupted; no result file was written\n");
  Extras extras;
  std::optional<ProgressLine> progress;
  if (terminal && entry.learns) progress.emplace();
  if (auto installed = install_extras(flags, extras, progress ? &*progress : nullptr); !installed) {
    return run_failed(installed.error());
  }
  const auto started = std::chrono::steady_clock::now();
  auto unit = (*method)->run_unit(*seed, extras.hooks);
  progress.reset();
  if (!unit) return run_failed(unit.error());
  if (extras.error) return run_failed(*extras.error);
  if (extras.trace) {
    if (auto written = extras.trace->commit(); !written) return run_failed(written.error());
  }
  json summary = {
      {"scenario", scenario->name()},
      {"scenario_file", flags.scenario},
      {"method", entry.name},
      {"profile", entry.profiles.empty() ? json(nullptr) : json(profile_name(params->profile))},
      {"adversary", movement_label(*scenario)},
      {"seed", std::to_string(*seed)}};
  summary.update(json::parse(unit->report));
  summary["seconds"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  print(summary, flags.json);
  return kExitOk;
}

std::string method_names() {
  std::string names;
  for (const MethodEntry& entry : method_registry()) {
    if (entry.has_cli) names += (names.empty() ? "" : ", ") + std::string(entry.name);
  }
  return names;
}

std::string methods_help() {
  std::string help = "Methods (--method):";
  for (const MethodEntry& entry : method_registry()) {
    if (entry.has_cli) help += "\n  " + std::string(entry.name) + ": " + std::string(entry.help);
  }
  return help;
}

}  // namespace

void add_run_command(CLI::App& app, std::function<int()>& run) {
  auto flags = std::make_shared<RunFlags>();
  CLI::App* command =
      app.add_subcommand("run",
                         "One unit of a method on a scenario: a trial or replication "
                         "(learners), a game (planners)");
  command->footer(methods_help());
  command->add_option("--scenario", flags->scenario, "Scenario file (JSON)")->required();
  command->add_option("--method", flags->method, method_names())->required();
  command->add_option(
      "--profile", flags->profile,
      "reference (the authors' code, the default), paper (as the paper describes "
      "it) or improved (as a careful practitioner builds it), where the method has it");
  command
      ->add_option("--adversary", flags->adversary,
                   "scenario (its own), clockwise, counterclockwise or random")
      ->capture_default_str();
  const auto help = [](Param p) { return std::string(param_info(p).help); };
  command->add_option("--epochs", flags->epochs, help(Param::kEpochs) + " (default 1000)")
      ->check(decimal_integer());
  command->add_option("--observations", flags->observations, help(Param::kObservations))
      ->check(decimal_integer());
  command->add_option("--phi", flags->phi, help(Param::kPhi))->check(decimal_number());
  command->add_option("--estimate-seed", flags->estimate_seed, help(Param::kEstimateSeed));
  command->add_flag("--all-epochs", flags->all_epochs, help(Param::kAllEpochs));
  const auto hook = [](Hook h) { return std::string(hook_info(h).help); };
  command->add_option("--dump-lp", flags->dump_lp, hook(Hook::kDumpLp))->check(non_empty_path());
  command->add_option("--save-model", flags->save_model, hook(Hook::kSaveModel))
      ->check(non_empty_path());
  command->add_option("--trace", flags->trace, hook(Hook::kTrace))->check(non_empty_path());
  command->add_option("--seed", flags->seed, "The unit's seed (0 .. 2^64-1)")
      ->capture_default_str();
  command->add_flag("--json", flags->json, "Print one JSON object");
  command->callback([flags, &run] { run = [flags] { return run_unit(*flags); }; });
}

}  // namespace casevac::cli
