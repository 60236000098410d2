#include "casevac/methods/run_spec.h"

#include <algorithm>
#include <set>

#include <nlohmann/json.hpp>

#include "casevac/game/rng.h"
#include "casevac/game/strict_json.h"
#include "casevac/methods/json_forms.h"

namespace casevac {
namespace {

constexpr std::string_view kRequestFields[] = {"scenario", "adversary", "method", "profile",
                                               "seed"};

std::string field_names() {
  std::string names;
  for (std::string_view name : kRequestFields) names += std::string(name) + ", ";
  for (const ParamSpec& spec : param_table()) names += std::string(spec.name) + ", ";
  names.resize(names.size() - 2);
  return names;
}

Result<Ok> check_field_names(const RunFields& fields) {
  std::set<std::string> seen;
  for (const auto& [name, value] : fields) {
    if (!seen.insert(name).second) return invalid_input(shortened(name) + ": given twice");
    const bool request = std::find(std::begin(kRequestFields), std::end(kRequestFields), name) !=
                         std::end(kRequestFields);
    if (!request && find_param(name) == nullptr) {
      return invalid_input("unknown field " + in_quotes(name) + " (the fields: " + field_names() +
                           ")");
    }
  }
  return Ok{};
}

const std::string* field(const RunFields& fields, std::string_view name) {
  for (const auto& [key, value] : fields) {
    if (key == name) return &value;
  }
  return nullptr;
}

Result<Profile> profile_of(const MethodEntry& entry, const std::string* text) {
  if (text == nullptr) return entry.default_profile();
  if (entry.profiles.empty()) {
    return invalid_input("profile: method " + std::string(entry.name) + " has no profiles");
  }
  const auto profile = parse_profile(*text);
  if (!profile) {
    return invalid_input("profile: unknown profile " + in_quotes(*text) + " (expected one of " +
                         profile_names() + ")");
  }
  return *profile;
}

// The parameters of `fields` into `params`, each one the method reads.
Result<Ok> read_params(const RunFields& fields, const MethodEntry& entry, MethodParams& params) {
  for (const auto& [name, value] : fields) {
    const ParamSpec* spec = find_param(name);
    if (spec == nullptr) continue;
    if (!entry.uses(spec->param)) {
      return invalid_input(name + ": applies to method " + methods_using(spec->param) +
                           " only, not to method " + std::string(entry.name));
    }
    CASEVAC_CHECK_OK(spec->read(value, params));
  }
  return Ok{};
}

// `text` as one word of a POSIX shell command.
std::string shell_word(std::string_view text) {
  const bool plain = !text.empty() && text.find_first_not_of(
                                          "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                          "0123456789_./:=+-,@%") == std::string_view::npos;
  if (plain) return std::string(text);
  std::string quoted = "'";
  for (char c : text) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

}  // namespace

Result<RunSpec> parse_run_fields(const RunFields& fields) {
  CASEVAC_CHECK_OK(check_field_names(fields));
  RunSpec spec;
  const std::string* method = field(fields, "method");
  if (method == nullptr) return invalid_input("method: missing");
  auto entry = find_method(*method);
  if (!entry) return entry.error();
  spec.method = *method;
  if (const std::string* scenario = field(fields, "scenario")) spec.scenario = *scenario;
  if (const std::string* adversary = field(fields, "adversary")) {
    CASEVAC_CHECK_OK(parse_adversary(*adversary));
    spec.adversary = *adversary;
  }
  CASEVAC_TRY(spec.params.profile, profile_of(**entry, field(fields, "profile")));
  CASEVAC_CHECK_OK(read_params(fields, **entry, spec.params));
  if (const std::string* seed = field(fields, "seed")) {
    CASEVAC_TRY(spec.seed, parse_seed(*seed, "seed"));
  }
  return spec;
}

RunFields run_fields(const RunSpec& spec) {
  RunFields fields{
      {"scenario", spec.scenario}, {"adversary", spec.adversary}, {"method", spec.method}};
  const auto entry = find_method(spec.method);
  if (entry && !(*entry)->profiles.empty()) {
    fields.emplace_back("profile", std::string(profile_name(spec.params.profile)));
  }
  for (const ParamSpec& param : param_table()) {
    if (const auto value = param.write(spec.params)) fields.emplace_back(param.name, *value);
  }
  fields.emplace_back("seed", std::to_string(spec.seed));
  return fields;
}

std::string command_line(const RunSpec& spec, std::string_view scenario_file) {
  std::string line = "casevac run";
  for (const auto& [name, value] : run_fields(spec)) {
    if (name == "adversary" && value == "scenario") continue;  // the default
    const ParamSpec* param = find_param(name);
    const bool is_switch = param != nullptr && param->kind == ParamKind::kSwitch;
    line.append(" --").append(name);
    if (!is_switch) line.append(" ").append(shell_word(name == "scenario" ? scenario_file : value));
  }
  return line;
}

std::string run_spec_json(const RunSpec& spec) {
  nlohmann::json object = nlohmann::json::object();
  for (const auto& [name, value] : run_fields(spec)) object[name] = value;
  return object.dump();
}

Result<RunSpec> parse_run_spec_json(std::string_view text) {
  CASEVAC_TRY(const StrictJson parsed, parse_strict_json(text));
  if (!parsed.duplicates.empty()) return invalid_input("run: " + parsed.duplicates.front());
  if (!parsed.value.is_object()) return invalid_input("run: must be a JSON object");
  RunFields fields;
  for (const auto& item : parsed.value.items()) {
    if (!item.value().is_string()) {
      return invalid_input(shortened(item.key()) + ": must be a string (got " +
                           item.value().type_name() + ")");
    }
    fields.emplace_back(item.key(), item.value().get<std::string>());
  }
  return parse_run_fields(fields);
}

PreparedGame::PreparedGame(Scenario scenario, const ExactOptions& options)
    : scenario_(std::move(scenario)), optimum_(scenario_, default_rules(scenario_), options) {}

Result<std::shared_ptr<PreparedGame>> prepare_game(const Scenario& base, std::string_view adversary,
                                                   const ExactOptions& options) {
  CASEVAC_TRY(const std::optional<Movement> movement, parse_adversary(adversary));
  CASEVAC_TRY(Scenario played, with_adversary(base, movement));
  return std::make_shared<PreparedGame>(std::move(played), options);
}

std::string run_report_json(const RunSpec& spec, const PreparedRun& run, const UnitOutcome& unit) {
  const MethodEntry& entry = *run.entry;
  nlohmann::json report = {
      {"scenario", run.game->scenario().name()},
      {"method", entry.name},
      {"profile", entry.profiles.empty() ? nlohmann::json(nullptr)
                                         : nlohmann::json(profile_name(spec.params.profile))},
      {"adversary", movement_label(run.game->scenario())},
      {"seed", std::to_string(spec.seed)}};
  report.update(nlohmann::json::parse(unit.report));
  return dump(report);
}

Result<PreparedRun> prepare_run(const RunSpec& spec, std::shared_ptr<PreparedGame> game) {
  PreparedRun run;
  CASEVAC_TRY(run.entry, find_method(spec.method));
  run.game = std::move(game);
  CASEVAC_TRY(run.method, make_method(*run.entry, {run.game->scenario(), spec.params, spec.seed,
                                                   run.game->optimum()}));
  return run;
}

}  // namespace casevac
