// The comparison's rows, computed once for the CLI and the page: every unit counts, a unit's
// return is its policy's where it was scored, regret is against the exact optimum or, without
// one, against the best column; a unit's record reads back as the same unit.
#include "casevac/methods/comparison.h"
#include "support.h"

using namespace casevac;

namespace {

UnitOutcome game_unit(double reward, Ending ending, std::optional<double> optimum) {
  UnitOutcome unit;
  unit.success = ending == Ending::kSuccess;
  unit.ending = ending;
  unit.reward = reward;
  unit.optimum = optimum;
  unit.steps = 10;
  return unit;
}

UnitOutcome policy_unit(double expected, double success_probability) {
  UnitOutcome unit;
  score_by_policy({.expected_return = expected,
                   .success_probability = success_probability,
                   .reward_probability = 1,
                   .termination_probability = 1,
                   .always_terminates = true},
                  unit);
  unit.optimum = 300;
  unit.training_games = 100;
  unit.steps = 5000;
  return unit;
}

const ComparisonRow& row_named(const std::vector<ComparisonRow>& rows, std::string_view prefix) {
  for (const ComparisonRow& row : rows) {
    if (row.label.rfind(prefix, 0) == 0) return row;
  }
  FAIL("no row " << prefix);
  return rows.front();
}

}  // namespace

TEST_CASE("comparison rows: every unit counts, and regret is against the exact optimum") {
  std::vector<ComparisonColumn> columns(3);
  columns[0].optimum = 300;  // a learner: two trials, one successful
  columns[0].units = {{policy_unit(290, 1.0), 2.0}, {policy_unit(100, 0.5), 4.0}};
  columns[1].optimum = 300;  // a planner: a won game and a capture
  columns[1].units = {{game_unit(294, Ending::kSuccess, 300), 0.5},
                      {game_unit(-1000, Ending::kCaptured, 300), 0.5}};
  columns[1].units[0].unit.decision_seconds_mean = 0.002;
  columns[1].units[0].unit.decision_seconds_max = 0.010;
  // A method that refused the game: no units, no values.
  const auto rows = comparison_rows(columns);
  CHECK(row_named(rows, "Units").values == std::vector<std::optional<double>>{2, 2, std::nullopt});
  CHECK(row_named(rows, "Successful units").values[0] == 1);
  CHECK(row_named(rows, "Success probability").values[0] == doctest::Approx(0.75));
  CHECK_FALSE(row_named(rows, "Success probability").values[1].has_value());  // no policy
  CHECK(row_named(rows, "Return").values[0] == doctest::Approx(195));
  CHECK(row_named(rows, "Return").values[1] == doctest::Approx(-353));
  CHECK(row_named(rows, "Regret vs the exact optimum").values[1] == doctest::Approx(653));
  CHECK(row_named(rows, "Exact optimum").values[2] == std::nullopt);
  CHECK(row_named(rows, "Seconds per unit").values[0] == doctest::Approx(3));
  CHECK(row_named(rows, "Decision milliseconds per step").values[1] == doctest::Approx(2));
  CHECK(row_named(rows, "Decision milliseconds, worst").values[1] == doctest::Approx(10));
  CHECK(row_named(rows, "Ended captured").values[1] == 1);
  CHECK(row_named(rows, "Ended captured").values[0] == 0);  // scored by its policy: no ending
  CHECK(row_named(rows, "Successful units").samples[1] == std::vector<double>{1, 0});
}

TEST_CASE("comparison rows: without an exact optimum, regret is against the best column") {
  std::vector<ComparisonColumn> columns(2);
  columns[0].units = {{game_unit(400, Ending::kSuccess, std::nullopt), 1}};
  columns[1].units = {{game_unit(350, Ending::kSuccess, std::nullopt), 1},
                      {game_unit(-600, Ending::kTruncated, std::nullopt), 1}};
  const auto rows = comparison_rows(columns);
  const ComparisonRow& regret = row_named(rows, "Regret vs the best method here");
  CHECK(regret.values[0] == doctest::Approx(0));
  CHECK(regret.values[1] == doctest::Approx(525));
  CHECK_FALSE(regret.interval);
  CHECK(row_named(rows, "Ended truncated").values[1] == 1);
}

TEST_CASE("a comparison unit's record reads back as the same unit, and columns from JSON") {
  UnitOutcome unit = policy_unit(290, 0.995);
  unit.decision_seconds_mean = 0.5;
  const UnitOutcome back = parse_comparison_record(comparison_record_json(unit)).value();
  CHECK(back.success == unit.success);
  CHECK(back.reward == unit.reward);
  CHECK(back.policy->success_probability == unit.policy->success_probability);
  CHECK(back.training_games == 100);
  CHECK(back.decision_seconds_mean == 0.5);
  CHECK_FALSE(back.decision_seconds_max.has_value());
  CHECK(comparison_record_json(back) == comparison_record_json(unit));
  const UnitOutcome captured = game_unit(-1000, Ending::kCaptured, 300);
  CHECK(parse_comparison_record(comparison_record_json(captured))->ending == Ending::kCaptured);
  const auto columns =
      parse_comparison_columns(R"([{"units": [{"unit": )" + comparison_record_json(captured) +
                               R"(, "seconds": 2}], "optimum": 300},
          {"units": [], "optimum": null}])");
  REQUIRE(columns.ok());
  CHECK(columns->size() == 2);
  CHECK((*columns)[0].units[0].seconds == 2);
  CHECK_FALSE((*columns)[1].optimum.has_value());
  CHECK_FALSE(parse_comparison_columns(R"({"units": []})").ok());
  CHECK(comparison_rows_json(comparison_rows(*columns))
            .rfind(R"([{"decimals":0,"kind":"count","label":"Units","values":[1.0,null]})", 0) ==
        0);
}
