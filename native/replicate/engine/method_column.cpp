#include "replicate/engine/method_column.h"

#include "casevac/methods/json_forms.h"
#include "io/machine.h"
#include "io/scenario_files.h"

namespace casevac::cli {

using nlohmann::json;

Result<std::shared_ptr<const ColumnMethod>> ColumnMethod::make(const std::string& scenario,
                                                               const std::string& movement,
                                                               const std::string& method,
                                                               const MethodParams& params) {
  CASEVAC_TRY(const Scenario base,
              load_scenario_file(assets_dir() + "/scenarios/" + scenario + ".json"));
  CASEVAC_TRY(auto game, prepare_game(base, movement, exact_options()));
  return make(std::move(game), method, params);
}

Result<std::shared_ptr<const ColumnMethod>> ColumnMethod::make(std::shared_ptr<PreparedGame> game,
                                                               const std::string& method,
                                                               const MethodParams& params) {
  std::shared_ptr<ColumnMethod> column(new ColumnMethod());
  const RunSpec spec{.scenario = game->scenario().name(),
                     .adversary = "scenario",
                     .method = method,
                     .params = params,
                     .seed = 0};
  CASEVAC_TRY(column->run_, prepare_run(spec, std::move(game)));
  CASEVAC_TRY(column->unit_optimum_, column->run_.method->unit_optimum());
  return std::shared_ptr<const ColumnMethod>(std::move(column));
}

json ColumnMethod::inputs() const {
  return {{"scenario", scenario().name()},
          {"adversary", movement_label(scenario())},
          {"config", json::parse(run_.method->config_json())},
          {"exact_optimum", optional_json(unit_optimum_)}};
}

Result<UnitOutcome> ColumnMethod::run_unit(uint64_t seed) const {
  return run_.method->run_unit(seed, UnitHooks::timed(steady_seconds));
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
