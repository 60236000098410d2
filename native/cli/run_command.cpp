// `casevac run`: one unit (a trial, replication or game) of one method on one scenario, with its
// summary and optional trace. The flags are the run request's fields (methods/run_spec.h), one
// per row of the registry's parameter and hook tables, read and prepared by the core. `--seed`
// is the unit's own seed: the seed a units.jsonl record lists reproduces it.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include <CLI/CLI.hpp>

#include "casevac/methods/json_forms.h"
#include "casevac/methods/registry.h"
#include "casevac/methods/run_spec.h"
#include "cli/commands.h"
#include "cli/flags.h"
#include "io/errors.h"
#include "io/files.h"
#include "io/machine.h"
#include "io/scenario_files.h"

namespace casevac::cli {
namespace {

using nlohmann::json;

// The flags as given: the run request's fields (the registry's parameter table included) and
// the CLI's extras (the hook table's paths), each set only when given.
struct RunFlags {
  std::vector<std::pair<std::string, std::optional<std::string>>> fields;
  std::vector<std::pair<Hook, std::string>> hooks;  ///< the path of each hook (empty: none)
  bool json = false;

  /// The fields given, in the order of the flags' table.
  RunFields given() const {
    RunFields out;
    for (const auto& [name, value] : fields) {
      if (value) out.emplace_back(name, *value);
    }
    return out;
  }
  const std::string& hook(Hook which) const {
    for (const auto& [h, path] : hooks) {
      if (h == which) return path;
    }
    static const std::string none;
    return none;
  }
};

int run_failed(const Error& error) {
  return report_error("run", error);
}

// The hooks that were given but that the method's units do not offer.
Result<Ok> check_hooks(const RunFlags& flags, const MethodEntry& entry) {
  for (const auto& [hook, path] : flags.hooks) {
    if (!path.empty() && !entry.offers(hook)) {
      return invalid_input("--" + std::string(hook_spec(hook).name) + ": applies to method " +
                           methods_offering(hook) + " only, not to method " +
                           std::string(entry.name));
    }
  }
  return Ok{};
}

// The result files and directories the hooks name.
std::vector<NamedPath> outputs(const RunFlags& flags) {
  std::vector<NamedPath> paths;
  for (const auto& [hook, path] : flags.hooks) {
    if (!path.empty()) paths.push_back({"--" + std::string(hook_spec(hook).name), path});
  }
  return paths;
}

// The CLI's extras as unit hooks: the trace streamed into its result file, the network and LP
// models written as they come; a failed write is kept in `error` (the first one).
struct Extras {
  std::optional<ResultFile> trace;
  std::optional<Error> error;
  UnitHooks hooks = UnitHooks::timed(steady_seconds);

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
  if (const std::string& trace = flags.hook(Hook::kTrace); !trace.empty()) {
    CASEVAC_TRY(extras.trace, ResultFile::open(trace));
    extras.hooks.trace = [&extras](std::string line) {
      line += '\n';
      if (!extras.error) extras.keep(extras.trace->write(line));
    };
  }
  if (const std::string& save_model = flags.hook(Hook::kSaveModel); !save_model.empty()) {
    extras.hooks.network = [&extras, path = save_model](std::string network) {
      extras.keep(write_file_atomically(path, network));
    };
  }
  if (const std::string& dump_lp = flags.hook(Hook::kDumpLp); !dump_lp.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(dump_lp, ec);
    if (ec) return invalid_input("--dump-lp " + dump_lp + ": cannot create the directory");
    extras.hooks.model = [&extras, dir = dump_lp](int t, int model, const MipModel& mip) {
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

// An error of the run request as the command line names it: a field's error names its flag.
Error as_flag_error(Error error, const RunFlags& flags) {
  for (const auto& [name, value] : flags.fields) {
    if (error.message.rfind(name + ": ", 0) == 0) {
      error.message = "--" + error.message;
      break;
    }
  }
  return error;
}

// The run request of the flags, prepared: its method on the scenario file's game.
Result<PreparedRun> prepare(const RunFlags& flags) {
  auto spec = parse_run_fields(flags.given());
  if (!spec) return as_flag_error(spec.error(), flags);
  CASEVAC_TRY(const MethodEntry* entry, find_method(spec->method));
  if (!entry->has_cli) {
    return invalid_input("--method: " + std::string(entry->name) + " is played on the page only");
  }
  CASEVAC_CHECK_OK(check_hooks(flags, *entry));
  CASEVAC_CHECK_OK(check_distinct_paths({{"--scenario", spec->scenario}}, outputs(flags)));
  CASEVAC_TRY(const Scenario base, load_scenario_file(spec->scenario));
  auto game = prepare_game(base, spec->adversary, exact_options());
  if (!game) return invalid_input(spec->scenario + ": " + game.error().message);
  auto run = prepare_run(*spec, std::move(game).value());
  if (!run) return as_flag_error(run.error(), flags);
  return run;
}

int run_unit(const RunFlags& flags) {
  auto prepared = prepare(flags);
  if (!prepared) return run_failed(prepared.error());
  const RunSpec spec = parse_run_fields(flags.given()).value();
  const MethodEntry& entry = *prepared->entry;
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
  auto unit = prepared->method->run_unit(spec.seed, extras.hooks);
  progress.reset();
  if (!unit) return run_failed(unit.error());
  if (extras.error) return run_failed(*extras.error);
  if (extras.trace) {
    if (auto written = extras.trace->commit(); !written) return run_failed(written.error());
  }
  json summary = json::parse(run_report_json(spec, *prepared, *unit));
  summary["scenario_file"] = spec.scenario;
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
  // The request's fields, then one flag per row of the registry's parameter and hook tables.
  const std::pair<const char*, std::string> request[] = {
      {"scenario", "Scenario file (JSON)"},
      {"method", method_names()},
      {"profile",
       "reference (the authors' code, the default), paper (as the paper describes it) "
       "or improved (as a careful practitioner builds it), where the method has it"},
      {"adversary", "scenario (its own, the default), clockwise, counterclockwise or random"}};
  std::size_t count = std::size(request) + param_table().size() + 1;
  flags->fields.reserve(count);  // the options keep pointers into it
  for (const auto& [name, help] : request) {
    auto& [field, value] = flags->fields.emplace_back(name, std::nullopt);
    CLI::Option* option = command->add_option("--" + field, value, help);
    if (field == "scenario" || field == "method") option->required();
    if (field == "scenario") option->check(non_empty_path());
  }
  for (const ParamSpec& param : param_table()) {
    auto& [field, value] = flags->fields.emplace_back(std::string(param.name), std::nullopt);
    if (param.kind == ParamKind::kSwitch) {
      command->add_flag_callback(
          "--" + field, [&value = value] { value = "true"; }, std::string(param.help));
      continue;
    }
    CLI::Option* option = command->add_option("--" + field, value, std::string(param.help));
    if (param.kind == ParamKind::kCount) option->check(decimal_integer());
    if (param.kind == ParamKind::kNumber) option->check(decimal_number());
  }
  auto& [seed_field, seed] = flags->fields.emplace_back("seed", std::nullopt);
  command->add_option("--" + seed_field, seed, "The unit's seed (0 .. 2^64-1, default 1)");
  flags->hooks.reserve(hook_table().size());
  for (const HookSpec& hook : hook_table()) {
    auto& [which, path] = flags->hooks.emplace_back(hook.hook, std::string());
    command->add_option("--" + std::string(hook.name), path, std::string(hook.help))
        ->check(non_empty_path());
  }
  command->add_flag("--json", flags->json, "Print one JSON object");
  command->callback([flags, &run] { run = [flags] { return run_unit(*flags); }; });
}

}  // namespace casevac::cli
