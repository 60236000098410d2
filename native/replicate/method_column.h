// A table column's method, built through the registry like every other front end's: the shipped
// scenario with the column's movement, the method with the column's parameters, and the exact
// optimum its units are scored against. Units run on any thread (run_unit is const).
#pragma once

#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "casevac/session/registry.h"
#include "experiment.h"

namespace casevac::cli {

/// A game as a table's columns play it: the scenario with its movements and its exact optimum,
/// shared by the columns of one block, so the game's model is built and held once.
struct ColumnGame {
  explicit ColumnGame(Scenario played);
  const Scenario scenario;
  ExactOptimum optimum;
};

class ColumnMethod {
 public:
  /// `method` (a registry name) on assets/scenarios/<scenario>.json with every adversary moving
  /// by `movement`.
  static Result<std::shared_ptr<const ColumnMethod>> make(const std::string& scenario,
                                                          const std::string& movement,
                                                          const std::string& method,
                                                          const MethodParams& params);
  /// `method` on `played` (a scenario with its adversaries' movements as they are to be played).
  static Result<std::shared_ptr<const ColumnMethod>> make(Scenario played,
                                                          const std::string& method,
                                                          const MethodParams& params);
  /// `method` on `game`, sharing its exact model with the game's other columns.
  static Result<std::shared_ptr<const ColumnMethod>> make(std::shared_ptr<ColumnGame> game,
                                                          const std::string& method,
                                                          const MethodParams& params);
  const Scenario& scenario() const { return game_->scenario; }
  /// The column's inputs: scenario, adversary, config and exact_optimum.
  nlohmann::json inputs() const;
  /// Unit `seed`'s record (the method's JSON of it).
  Result<nlohmann::json> run(uint64_t seed) const;
  /// Unit `seed` as every method reports it, the planner's decisions timed on the steady clock.
  Result<UnitOutcome> run_unit(uint64_t seed) const;

 private:
  ColumnMethod() = default;
  std::shared_ptr<ColumnGame> game_;
  std::unique_ptr<SessionMethod> method_;
  std::optional<double> unit_optimum_;
};

/// A column running `method`'s units (its inputs() merged with `extra_inputs`).
Column method_column(std::shared_ptr<const ColumnMethod> method, std::string key, std::string label,
                     std::string block, int units, const nlohmann::json& extra_inputs = {});

}  // namespace casevac::cli
