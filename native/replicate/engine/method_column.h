// A table column's method, a run request prepared like every other front end's
// (methods/run_spec.h): the shipped scenario with the column's movement, the method with the
// column's parameters, and the exact optimum its units are scored against (shared by the columns
// of one game). Units run on any thread (run_unit is const).
#pragma once

#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "casevac/methods/run_spec.h"
#include "replicate/engine/table.h"

namespace casevac::cli {

class ColumnMethod {
 public:
  /// `method` (a registry name) on assets/scenarios/<scenario>.json with every adversary moving
  /// by `movement`.
  static Result<std::shared_ptr<const ColumnMethod>> make(const std::string& scenario,
                                                          const std::string& movement,
                                                          const std::string& method,
                                                          const MethodParams& params);
  /// `method` on `game`, sharing its exact model with the game's other columns.
  static Result<std::shared_ptr<const ColumnMethod>> make(std::shared_ptr<PreparedGame> game,
                                                          const std::string& method,
                                                          const MethodParams& params);
  const Scenario& scenario() const { return run_.game->scenario(); }
  /// The column's inputs: scenario, adversary, config and exact_optimum.
  nlohmann::json inputs() const;
  /// Unit `seed`'s record (the method's JSON of it).
  Result<nlohmann::json> run(uint64_t seed) const;
  /// Unit `seed` as every method reports it.
  /// (The planner's decisions are timed on the steady clock.)
  Result<UnitOutcome> run_unit(uint64_t seed) const;

 private:
  ColumnMethod() = default;
  PreparedRun run_;
  std::optional<double> unit_optimum_;
};

/// A column running `method`'s units (its inputs() merged with `extra_inputs`).
Column method_column(std::shared_ptr<const ColumnMethod> method, std::string key, std::string label,
                     std::string block, int units, const nlohmann::json& extra_inputs = {});

}  // namespace casevac::cli
