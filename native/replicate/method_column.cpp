#include "method_column.h"

#include "casevac/session/json_forms.h"
#include "cli_support.h"

namespace casevac::cli {

using nlohmann::json;

Result<std::shared_ptr<const ColumnMethod>> ColumnMethod::make(const std::string& scenario,
                                                               const std::string& movement,
                                                               const std::string& method,
                                                               const MethodParams& params) {
  CASEVAC_TRY(const Scenario base,
              load_scenario_file(assets_dir() + "/scenarios/" + scenario + ".json"));
  CASEVAC_TRY(Scenario played, with_adversary(base, movement));
  return make(std::move(played), method, params);
}

ColumnGame::ColumnGame(Scenario played)
    : scenario(std::move(played)), optimum(scenario, default_rules(scenario), exact_options()) {}

Result<std::shared_ptr<const ColumnMethod>> ColumnMethod::make(Scenario played,
                                                               const std::string& method,
                                                               const MethodParams& params) {
  return make(std::make_shared<ColumnGame>(std::move(played)), method, params);
}

Result<std::shared_ptr<const ColumnMethod>> ColumnMethod::make(std::shared_ptr<ColumnGame> game,
                                                               const std::string& method,
                                                               const MethodParams& params) {
  CASEVAC_TRY(const MethodEntry* entry, find_method(method));
  std::shared_ptr<ColumnMethod> column(new ColumnMethod());
  column->game_ = std::move(game);
  CASEVAC_TRY(column->method_, make_method(*entry, {column->game_->scenario, params, /*seed=*/0,
                                                    column->game_->optimum}));
  CASEVAC_TRY(column->unit_optimum_, column->method_->unit_optimum());
  return std::shared_ptr<const ColumnMethod>(std::move(column));
}

json ColumnMethod::inputs() const {
  return {{"scenario", scenario().name()},
          {"adversary", movement_label(scenario())},
          {"config", json::parse(method_->config_json())},
          {"exact_optimum", optional_json(unit_optimum_)}};
}

Result<UnitOutcome> ColumnMethod::run_unit(uint64_t seed) const {
  return method_->run_unit(seed, UnitHooks{.clock = steady_seconds});
}

Result<json> ColumnMethod::run(uint64_t seed) const {
  CASEVAC_TRY(const UnitOutcome unit, run_unit(seed));
  return json::parse(unit.record);
}

Column method_column(std::shared_ptr<const ColumnMethod> method, std::string key, std::string label,
                     std::string block, int units, const json& extra_inputs) {
  Column column;
  column.key = std::move(key);
  column.label = std::move(label);
  column.block = std::move(block);
  column.units = units;
  column.inputs = method->inputs();
  if (extra_inputs.is_object()) column.inputs.update(extra_inputs);
  column.run = [method](int /*index*/, uint64_t seed) { return method->run(seed); };
  return column;
}

}  // namespace casevac::cli
