#include "casevac/methods/comparison.h"

#include <algorithm>
#include <functional>

#include <nlohmann/json.hpp>

#include "casevac/game/strict_json.h"
#include "casevac/methods/json_forms.h"

namespace casevac {
namespace {

using nlohmann::json;
using Value = std::function<std::optional<double>(const TimedUnit&)>;

// A row of `kind` over every column: per unit `value` (none: the unit has no such value).
ComparisonRow row_of(std::string label, ComparisonRow::Kind kind, int decimals, bool interval,
                     std::span<const ComparisonColumn> columns, const Value& value) {
  ComparisonRow row{std::move(label), kind, decimals, interval, {}, {}};
  for (const ComparisonColumn& column : columns) {
    std::vector<double>& sample = row.samples.emplace_back();
    for (const TimedUnit& unit : column.units) {
      if (const auto v = value(unit)) sample.push_back(*v);
    }
    std::optional<double> summary;
    if (kind == ComparisonRow::Kind::kCount && !column.units.empty()) {
      summary = 0;
      for (double v : sample) *summary += v;
    } else if (kind == ComparisonRow::Kind::kMean && !sample.empty()) {
      double sum = 0;
      for (double v : sample) sum += v;
      summary = sum / static_cast<double>(sample.size());
    } else if (kind == ComparisonRow::Kind::kMax && !sample.empty()) {
      summary = *std::max_element(sample.begin(), sample.end());
    }
    row.values.push_back(summary);
  }
  return row;
}

ComparisonRow count_of(std::string label, bool interval, std::span<const ComparisonColumn> columns,
                       const std::function<bool(const UnitOutcome&)>& counted) {
  return row_of(std::move(label), ComparisonRow::Kind::kCount, 0, interval, columns,
                [&](const TimedUnit& u) { return std::optional<double>(counted(u.unit) ? 1 : 0); });
}

ComparisonRow mean_of(std::string label, int decimals, bool interval,
                      std::span<const ComparisonColumn> columns, const Value& value) {
  return row_of(std::move(label), ComparisonRow::Kind::kMean, decimals, interval, columns, value);
}

std::optional<double> scaled(const std::optional<double>& x, double k) {
  return x ? std::optional<double>(*x * k) : std::nullopt;
}

bool ended(const UnitOutcome& unit, std::initializer_list<Ending> endings) {
  return unit.ending && std::find(endings.begin(), endings.end(), *unit.ending) != endings.end();
}

// Regret: against the exact optimum, or against the block's best mean return.
ComparisonRow regret_row(std::span<const ComparisonColumn> columns, const ComparisonRow& returns) {
  const bool exact = std::any_of(columns.begin(), columns.end(),
                                 [](const ComparisonColumn& c) { return c.optimum.has_value(); });
  if (exact) {
    return mean_of("Regret vs the exact optimum", 2, false, columns, [](const TimedUnit& u) {
      const auto r = unit_return(u.unit);
      return u.unit.optimum && r ? std::optional<double>(*u.unit.optimum - *r) : std::nullopt;
    });
  }
  ComparisonRow row = returns;
  row.label = "Regret vs the best method here (no exact optimum)";
  row.interval = false;
  std::optional<double> best;
  for (const auto& mean : returns.values) {
    if (mean && (!best || *mean > *best)) best = mean;
  }
  for (auto& mean : row.values) {
    if (mean) mean = *best - *mean;
  }
  for (auto& sample : row.samples) sample.clear();  // not a mean of its units
  return row;
}

std::optional<double> number_of(const json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? std::optional<double>(j[key].get<double>())
                                               : std::nullopt;
}

}  // namespace

std::optional<double> unit_return(const UnitOutcome& unit) {
  return unit.policy ? unit.policy->expected_return : unit.reward;
}

std::vector<ComparisonRow> comparison_rows(std::span<const ComparisonColumn> columns) {
  using Kind = ComparisonRow::Kind;
  std::vector<ComparisonRow> rows;
  rows.push_back(count_of("Units", false, columns, [](const UnitOutcome&) { return true; }));
  rows.push_back(count_of("Successful units (the method's own test)", true, columns,
                          [](const UnitOutcome& u) { return u.success; }));
  rows.push_back(mean_of(
      "Success probability of the final policy (exact)", 4, true, columns, [](const TimedUnit& u) {
        return u.unit.policy ? std::optional(u.unit.policy->success_probability) : std::nullopt;
      }));
  rows.push_back(mean_of("Return (exact expected return of the policy, or the game's score)", 2,
                         true, columns, [](const TimedUnit& u) { return unit_return(u.unit); }));
  rows.push_back(regret_row(columns, rows.back()));
  ComparisonRow optimum{"Exact optimum of the game", Kind::kInput, 2, false, {}, {}};
  for (const ComparisonColumn& column : columns) {
    optimum.values.push_back(column.optimum);
    optimum.samples.emplace_back();
  }
  rows.push_back(std::move(optimum));
  rows.push_back(mean_of("Training games per unit", 0, false, columns, [](const TimedUnit& u) {
    return std::optional<double>(static_cast<double>(u.unit.training_games));
  }));
  rows.push_back(mean_of("Environment steps per unit", 0, false, columns, [](const TimedUnit& u) {
    return std::optional<double>(static_cast<double>(u.unit.steps));
  }));
  rows.push_back(mean_of("Seconds per unit", 3, false, columns,
                         [](const TimedUnit& u) { return std::optional<double>(u.seconds); }));
  rows.push_back(
      mean_of("Decision milliseconds per step (mean)", 3, false, columns,
              [](const TimedUnit& u) { return scaled(u.unit.decision_seconds_mean, 1000); }));
  rows.push_back(
      row_of("Decision milliseconds, worst step", Kind::kMax, 3, false, columns,
             [](const TimedUnit& u) { return scaled(u.unit.decision_seconds_max, 1000); }));
  rows.push_back(count_of("Ended captured", true, columns,
                          [](const UnitOutcome& u) { return ended(u, {Ending::kCaptured}); }));
  rows.push_back(count_of("Ended truncated", true, columns,
                          [](const UnitOutcome& u) { return ended(u, {Ending::kTruncated}); }));
  rows.push_back(
      count_of("Ended infeasible or with a solver error", true, columns, [](const UnitOutcome& u) {
        return ended(u, {Ending::kInfeasible, Ending::kSolverError});
      }));
  return rows;
}

std::string comparison_record_json(const UnitOutcome& u) {
  json policy = nullptr;
  if (u.policy) {
    policy = {{"success_probability", u.policy->success_probability},
              {"expected_return", optional_json(u.policy->expected_return)}};
  }
  return dump({{"outcome", outcome_name(u)},
               {"success", u.success},
               {"reward", optional_json(u.reward)},
               {"optimum", optional_json(u.optimum)},
               {"steps", u.steps},
               {"training_games", u.training_games},
               {"policy", policy},
               {"decision_seconds_mean", optional_json(u.decision_seconds_mean)},
               {"decision_seconds_max", optional_json(u.decision_seconds_max)}});
}

std::span<const RecordField> comparison_record_fields() {
  using F = RecordField;
  static constexpr RecordField kFields[] = {
      {"/outcome", F::kString},
      {"/success", F::kBoolean},
      {"/reward", F::kNumber, F::kRequired, true},
      {"/optimum", F::kNumber, F::kRequired, true},
      {"/steps", F::kNumber},
      {"/training_games", F::kNumber},
      {"/policy", F::kObject, F::kRequired, true},
      {"/policy/success_probability", F::kNumber, F::kWithParent},
      {"/policy/expected_return", F::kNumber, F::kWithParent, true},
      {"/decision_seconds_mean", F::kNumber, F::kRequired, true},
      {"/decision_seconds_max", F::kNumber, F::kRequired, true}};
  return kFields;
}

Result<UnitOutcome> parse_comparison_record(std::string_view text) {
  CASEVAC_TRY(const StrictJson parsed, parse_strict_json(text));
  const json& j = parsed.value;
  if (!j.is_object() || !j.contains("outcome") || !j["outcome"].is_string() ||
      !j.contains("success") || !j["success"].is_boolean()) {
    return invalid_input("comparison record: must be an object with outcome and success");
  }
  UnitOutcome unit;
  unit.success = j["success"].get<bool>();
  const std::string outcome = j["outcome"].get<std::string>();
  for (Ending e : {Ending::kSuccess, Ending::kCaptured, Ending::kFailed, Ending::kTruncated,
                   Ending::kInfeasible, Ending::kSolverError}) {
    if (outcome == ending_name(e)) unit.ending = e;
  }
  unit.reward = number_of(j, "reward");
  unit.optimum = number_of(j, "optimum");
  unit.steps = static_cast<int64_t>(number_of(j, "steps").value_or(0));
  unit.training_games = static_cast<int64_t>(number_of(j, "training_games").value_or(0));
  if (j.contains("policy") && j["policy"].is_object()) {
    unit.policy =
        UnitOutcome::PolicyScore{number_of(j["policy"], "success_probability").value_or(0),
                                 number_of(j["policy"], "expected_return")};
  }
  unit.decision_seconds_mean = number_of(j, "decision_seconds_mean");
  unit.decision_seconds_max = number_of(j, "decision_seconds_max");
  return unit;
}

std::string comparison_rows_json(std::span<const ComparisonRow> rows) {
  static constexpr const char* kKinds[] = {"count", "mean", "max", "input"};
  json out = json::array();
  for (const ComparisonRow& row : rows) {
    json values = json::array();
    for (const auto& v : row.values) values.push_back(v ? json(*v) : json(nullptr));
    out.push_back({{"label", row.label},
                   {"kind", kKinds[static_cast<int>(row.kind)]},
                   {"decimals", row.decimals},
                   {"values", values}});
  }
  return dump(out);
}

Result<std::vector<ComparisonColumn>> parse_comparison_columns(std::string_view text) {
  CASEVAC_TRY(const StrictJson parsed, parse_strict_json(text));
  if (!parsed.value.is_array()) return invalid_input("comparison: must be an array of columns");
  std::vector<ComparisonColumn> columns;
  for (const json& c : parsed.value) {
    if (!c.is_object() || !c.contains("units") || !c["units"].is_array()) {
      return invalid_input("comparison: a column must be an object with units");
    }
    ComparisonColumn& column = columns.emplace_back();
    column.optimum = number_of(c, "optimum");
    for (const json& u : c["units"]) {
      if (!u.is_object() || !u.contains("unit")) {
        return invalid_input("comparison: a unit must be an object with unit and seconds");
      }
      CASEVAC_TRY(UnitOutcome unit, parse_comparison_record(u["unit"].dump()));
      column.units.push_back({std::move(unit), number_of(u, "seconds").value_or(0)});
    }
  }
  return columns;
}

}  // namespace casevac
