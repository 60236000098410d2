// Tables 3, 4, 7 and 8: the online optimization planner (GLPK) on the 5x5 and 9x9 games, and
// the paper's success-vs-observations figures.
//
// A unit is a replication: one game. In the authors' mode (--estimate per-run) every game of a
// column shares one transition estimate, made from the column's own seed; per-replication
// estimates from each game's seed.
#include <algorithm>
#include <map>
#include <memory>

#include "replicate/engine/method_column.h"
#include "replicate/engine/table.h"
#include "replicate/tables/summary.h"

namespace casevac::cli {
namespace {

using nlohmann::json;

struct OnlineTableShape {
  int number;
  const char* scenario;
  const char* title;
  int published_optimum;  ///< the paper's regret is against 294 / 475
  bool random;            ///< columns are observation counts of a random adversary
  const char* time_row;   ///< the published time row and its unit
  double time_divisor;    ///< seconds per published time unit
  int replications;
  int quick_replications;
};

constexpr OnlineTableShape kOnlineTables[] = {
    {3, "paper-5x5", "5x5 Environment, Online Optimization Results (8 observations)", 294, false,
     "seconds", 1, 50, 10},
    {4, "paper-5x5", "5x5 Environment, Online Optimization Results (random adversary)", 294, true,
     "seconds", 1, 50, 10},
    {7, "paper-9x9", "9x9 Environment, Online Optimization Results (8 observations)", 475, false,
     "seconds", 1, 50, 3},
    {8, "paper-9x9", "9x9 Environment, Online Optimization Results (random adversaries)", 475, true,
     "hours", 3600, 50, 2},
};

const OnlineTableShape& online_table_shape(int number) {
  for (const OnlineTableShape& shape : kOnlineTables) {
    if (shape.number == number) return shape;
  }
  return kOnlineTables[0];
}

// Spec 5.9: Table 8's 75-observation column (50 successes, 453.4, 8.75 h) is consistent with two
// pooled runs of 25 replications, each with its own estimate (the stored 9x9 random run is 25
// replications, 4.58 h, 454.76). The reference profile's column with shared estimates runs so.
int estimate_runs(const OnlineTableShape& shape, const ReplicateSettings& settings,
                  int observations) {
  const bool pooled = shape.number == 8 && observations == 75 &&
                      settings.profile == Profile::kReference && settings.estimate == "per-run";
  return pooled ? 2 : 1;
}

Result<std::vector<Column>> online_columns(int number, const ReplicateSettings& settings) {
  const OnlineTableShape& shape = online_table_shape(number);
  const int replications = settings.replications.value_or(settings.quick ? shape.quick_replications
                                                                         : shape.replications);
  std::vector<Column> columns;
  auto add = [&](const std::string& movement, const std::string& key, const std::string& label,
                 int observations) -> Result<Ok> {
    const std::string seed_name = "table" + std::to_string(number) + "/" +
                                  std::string(profile_name(settings.profile)) + "/" + key +
                                  "/estimate";
    std::vector<std::shared_ptr<const ColumnMethod>> runs;  // one per shared estimate
    json seed_names = json::array();
    for (int run = 0; run < estimate_runs(shape, settings, observations); ++run) {
      const std::string name = seed_name + (run == 0 ? "" : "/" + std::to_string(run + 1));
      MethodParams params;
      params.profile = settings.profile;
      params.observations = observations;
      if (settings.estimate == "per-run") params.estimate_seed = derive_seed(settings.seed, name);
      CASEVAC_TRY(auto method, ColumnMethod::make(shape.scenario, movement, "online", params));
      runs.push_back(std::move(method));
      seed_names.push_back(name);
    }
    Column column =
        method_column(runs.front(), key, label, "", replications,
                      {{"estimate", settings.estimate},
                       {"estimate_seed_name", runs.size() == 1 ? seed_names[0] : seed_names}});
    if (runs.size() > 1) {  // pooled runs: replications in consecutive equal shares
      column.run = [runs, replications](int index, uint64_t seed) {
        return runs[static_cast<std::size_t>(index) * runs.size() / replications]->run(seed);
      };
    }
    columns.push_back(std::move(column));
    return Ok{};
  };
  if (shape.random) {
    const std::vector<int> observations =
        settings.observations.empty() ? std::vector<int>{10, 25, 50, 75} : settings.observations;
    for (int k : observations) {
      CASEVAC_CHECK_OK(add("random", "k=" + std::to_string(k), std::to_string(k), k));
    }
  } else {
    CASEVAC_CHECK_OK(add("clockwise", "clockwise", "Clockwise", 8));
    CASEVAC_CHECK_OK(add("counterclockwise", "counterclockwise", "Counterclockwise", 8));
  }
  return columns;
}

double reward(const UnitRecord& u) {
  return u.outcome["total_reward"].get<double>();
}

// The published column a column of ours is compared with: the same observation count.
int published_index(const OnlineTableShape& shape, const Column& column, int position) {
  if (!shape.random) return position;
  const int k = column.inputs["config"]["observations"].get<int>();
  const int published[] = {10, 25, 50, 75};
  for (int i = 0; i < 4; ++i) {
    if (published[i] == k) return i;
  }
  return -1;
}

// Lines of our own with the published row aligned to our columns.
Line aligned(Line line, const OnlineTableShape& shape, const std::vector<Column>& columns,
             const Published& published, const std::string& row) {
  line.paper.clear();
  if (row.empty()) return line;
  for (std::size_t c = 0; c < columns.size(); ++c) {
    const int index = published_index(shape, columns[c], static_cast<int>(c));
    line.paper.push_back(index < 0 ? std::nullopt : published.value(shape.number, "", row, index));
  }
  return line;
}

Chart success_chart(const OnlineTableShape& shape, const std::vector<Column>& columns,
                    const Line& successes, const Published& published) {
  Chart chart;
  chart.title = std::string(shape.number == 4 ? "5x5" : "9x9") +
                ": successes vs observations (random adversary)";
  chart.kind = "line";
  chart.x_label = "observations k";
  chart.y_label = "successes";
  chart.file = shape.number == 4 ? "figure-5x5-success-vs-observations"
                                 : "figure-9x9-success-vs-observations";
  Chart::Series ours{
      "ours (" + std::to_string(columns.empty() ? 0 : columns[0].units) + " games per point)",
      {},
      {}};
  for (std::size_t c = 0; c < columns.size(); ++c) {
    if (!successes.ours[c]) continue;
    ours.x.push_back(columns[c].inputs["config"]["observations"].get<double>());
    ours.y.push_back(*successes.ours[c]);
  }
  Chart::Series paper{"paper (50 games per point)", {}, {}};
  const int published_k[] = {10, 25, 50, 75};
  for (int i = 0; i < 4; ++i) {
    if (auto v = published.value(shape.number, "", "successes", i)) {
      paper.x.push_back(published_k[i]);
      paper.y.push_back(*v);
    }
  }
  chart.series = {ours, paper};
  return chart;
}

TableSummary online_summary(int number, const ReplicateSettings& settings,
                            const std::vector<Column>& columns,
                            const std::vector<std::vector<UnitRecord>>& units,
                            const Published& published) {
  const OnlineTableShape& shape = online_table_shape(number);
  TableSummary summary = begin_summary(number, shape.title, settings, columns, "replications");
  const json& config = columns.front().inputs["config"];
  summary.setup.insert(
      summary.setup.end(),
      {"estimate: " + settings.estimate +
           (settings.estimate == "per-run" ? " (one estimate shared by a column's games, as the "
                                             "authors' code)"
                                           : " (each game estimates from its own seed)"),
       "planner: " + config["formulation"].get<std::string>() + ", phi " + config["phi"].dump() +
           ", planning reward " + config["planning_reward"].dump() + ", horizon " +
           config["horizon_rule"].get<std::string>() + " " + config["horizon"].dump() +
           ", early exit " + config["early_exit"].get<std::string>() +
           (config.contains("risk_steps") && !config["risk_steps"].is_null()
                ? ", risk of the next " + config["risk_steps"].dump() + " steps (later ones x " +
                      config["later_risk_weight"].dump() + ")"
                : "") +
           "; solved with GLPK"});
  for (const Column& column : columns) {
    if (column.inputs["estimate_seed_name"].is_array()) {
      summary.setup.push_back("column " + column.label + ": " +
                              std::to_string(column.inputs["estimate_seed_name"].size()) +
                              " pooled runs of equal shares of the replications, each with its own "
                              "estimate (spec 5.9's "
                              "reading of the published column; --estimate per-replication runs "
                              "one estimate per game)");
    }
  }
  if (settings.quick) summary.setup.push_back("quick run: reduced replications, not the paper's");
  SummaryBuilder b(number, "", columns, units, published);
  Block block = b.block(shape.random ? "Observations" : "Adversary movement");
  auto regret_from = [](double optimum) {
    return [optimum](const UnitRecord& u) { return optimum - reward(u); };
  };
  Line successes =
      aligned(b.count("# of Successes", "", succeeded), shape, columns, published, "successes");
  const Line time = b.column_time("Time (" + std::string(shape.time_row) + ")", "",
                                  shape.time_divisor, shape.time_divisor > 1 ? 6 : 4);
  // Regret against the exact optimum of each column's own game.
  std::map<std::string, double> optimum_of;  // by column key
  for (const Column& c : columns) optimum_of[c.key] = c.inputs["exact_optimum"].get<double>();
  const Line exact_regret = b.mean(
      "Regret vs the exact optimum (over successes)", "", succeeded,
      [&](const UnitRecord& u) { return optimum_of.at(u.column) - reward(u); }, 2);
  // The return of every game (captures included): what the exact optimum is the expectation of.
  Line mean_return = b.mean("Mean return (every game)", "", every_unit, reward, 2, true);
  // The slowest single step's GLPK solve of each column.
  const Line worst_solve = b.max(
      "Worst solve seconds (one step)",
      [](const UnitRecord& u) { return u.outcome["max_solve_seconds"].get<double>(); }, 4);
  block.lines = {
      successes,
      aligned(b.mean("Average Reward (over successes)", "", succeeded, reward, 2, true), shape,
              columns, published, "average_reward"),
      aligned(b.mean("Average Regret (vs " + std::to_string(shape.published_optimum) + ")", "",
                     succeeded, regret_from(shape.published_optimum), 2),
              shape, columns, published, "average_regret"),
      aligned(time, shape, columns, published, shape.time_row),
      b.count("Captured", "", [](const UnitRecord& u) { return outcome_is(u, "captured"); }),
      b.count("Infeasible model (the authors' code would crash, O4)", "",
              [](const UnitRecord& u) { return outcome_is(u, "infeasible"); }),
      b.count("Solver errors", "",
              [](const UnitRecord& u) { return outcome_is(u, "solver_error"); }),
      b.count("Failed or truncated", "",
              [](const UnitRecord& u) {
                return outcome_is(u, "failed") || outcome_is(u, "truncated");
              }),
      b.count(
          "Successes by an early exit (O10)", "",
          [](const UnitRecord& u) { return succeeded(u) && u.outcome["early_exit"].get<bool>(); }),
      b.input("Exact optimum of the game", "exact_optimum", 2),
      exact_regret,
      mean_return,
      b.mean(
          "Mean steps per game", "", every_unit,
          [](const UnitRecord& u) { return u.outcome["steps"].get<double>(); }, 1),
      b.mean(
          "Mean solve seconds per step", "", every_unit,
          [](const UnitRecord& u) {
            const double steps = std::max(1.0, u.outcome["steps"].get<double>());
            return u.outcome["solve_seconds"].get<double>() / steps;
          },
          4),
      worst_solve,
      b.count("Games with a step stopped at the node limit (its plan unproven)", "",
              [](const UnitRecord& u) { return u.outcome["capped_steps"].get<int>() > 0; }),
  };
  summary.blocks.push_back(std::move(block));
  if (shape.random) summary.charts.push_back(success_chart(shape, columns, successes, published));
  Chart rewards_chart{"Table " + std::to_string(number) + ": rewards of the successful games",
                      "histogram",
                      "total reward",
                      "games",
                      {},
                      "",
                      {}};
  const auto rewards = b.values(succeeded, reward);
  for (std::size_t c = 0; c < columns.size(); ++c) {
    rewards_chart.series.push_back({columns[c].label, {}, rewards[c]});
  }
  summary.charts.push_back(rewards_chart);
  summary.differences = {
      "Solver: GLPK instead of Gurobi; equal-cost plans are broken differently (O13), which moves "
      "the random columns' rewards by a few points; the deterministic columns are 294 / 475 in "
      "either.",
      "Estimates: the authors' one per run comes from one k-step trajectory, so a column's "
      "successes depend strongly on that trajectory; ours is one such draw per run (--estimate "
      "per-replication averages over draws).",
      "Infeasible models: the authors' code crashes where the shrinking horizon T runs out (O4); "
      "here such a game is counted as a failure with status infeasible.",
      "Times: ours are the summed game times of the column; the paper's include Python model "
      "building, which dominated.",
      "Exact optimum: an expectation over all games, captures included; the regret against it "
      "uses the average over successes only, so it can be negative."};
  if (settings.profile == Profile::kImproved) {
    summary.differences.push_back(
        "Profile improved: one route to an exit through every remaining reward with revisits, "
        "each move priced as the game pays it and phi = step - capture (the objective is the "
        "plan's expected return under the forecast), every adversary watched with a Laplace "
        "prior and the estimate refreshed from every move seen; GLPK solves it every step, "
        "seeded with the exact DP's plan.");
  }
  if (settings.profile == Profile::kPaper) {
    summary.differences.push_back(
        "Profile paper: formulation (1a)-(1h) as printed (whole route, r = 200, time term t, a "
        "relative horizon, the estimate refreshed during play). With phi = 1e5, a reward is "
        "worth less than a 0.2% capture risk, and on 9x9 the time term of both rewards "
        "outweighs their bonus, so the plan exits after one reward: an early exit, a failure.");
  }
  return summary;
}

}  // namespace

std::vector<TableDefinition> online_tables() {
  return numbered_tables({3, 4, 7, 8}, "online", online_columns, online_summary);
}

}  // namespace casevac::cli
