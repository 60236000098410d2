// Tables 1 and 5: epsilon-greedy tabular Q-learning on the 5x5 and 9x9 games.
//
// A unit is a trial: one whole training run, after which the final greedy policy is scored
// exactly on the game, and so is the policy as the authors printed it (T7, spec 3.4). The
// improved profile's table is over whole game states, where the printed and one-Q-value-away
// criteria do not apply: its rows are the greedy policy's exact value against the optimum.
#include <algorithm>
#include <cmath>
#include <map>
#include <memory>

#include "replicate/engine/method_column.h"
#include "replicate/engine/table.h"
#include "replicate/report/render.h"
#include "replicate/tables/summary.h"

namespace casevac::cli {
namespace {

using nlohmann::json;

// The authors' code, seeded, 1000 epochs on 5x5: the rate of successful greedy policies (spec 3.2,
// measured over 100 seeds per movement).
constexpr double kAuthorsClockwiseRate = 0.78;
constexpr double kAuthorsCounterclockwiseRate = 0.48;

// The tables' movement columns: keyword and header.
const std::pair<const char*, const char*> kMovementColumns[] = {
    {"clockwise", "Clockwise"}, {"counterclockwise", "Counter-clockwise"}, {"random", "Random"}};

Result<Column> make_column(const std::string& scenario, const std::string& movement,
                           const ReplicateSettings& settings, int epochs, std::string key,
                           std::string label, std::string block, int trials) {
  MethodParams params;
  params.profile = settings.profile;
  params.epochs = epochs;
  CASEVAC_TRY(auto method, ColumnMethod::make(scenario, movement, "tabular", params));
  return method_column(std::move(method), std::move(key), std::move(label), std::move(block),
                       trials);
}

bool greedy(const UnitRecord& u, const char* property) {
  return u.outcome["greedy"][property].get<bool>();
}

double number(const UnitRecord& u, const char* field) {
  return u.outcome[field].get<double>();
}

const json& evaluation(const UnitRecord& u) {
  return u.outcome["greedy"]["evaluation"];
}

// The improved profile's aim (issue 15): success probability >= 0.99 and the expected return
// within 0.5% of the exact optimum.
constexpr double kImprovedTolerance = 0.005;
UnitFilter near_optimal(const std::vector<Column>& columns) {
  std::map<std::string, double> optimum;
  for (const Column& c : columns) optimum[c.key] = c.inputs["exact_optimum"].get<double>();
  return [optimum](const UnitRecord& u) {
    const double best = optimum.at(u.column);
    // NaN (a policy that may not end) compares false.
    return u.outcome["greedy"]["successful"].get<bool>() &&
           number_at(u, "/greedy/evaluation/expected_return") >=
               best - kImprovedTolerance * std::abs(best);
  };
}

bool is_improved(const std::vector<Column>& columns) {
  return columns.front().inputs["config"].value("full_game_state", false);
}

// The epochs of a trial: the paper's count, or the improved profile's budget.
int epochs_for(const ReplicateSettings& settings, const std::string& scenario, int published) {
  if (settings.profile != Profile::kImproved) return published;
  return scenario == "paper-5x5" ? 5000 : 20000;
}

// The improved profile's rows (`with_reward`: also the probability of collecting a reward).
std::vector<Line> improved_lines(const SummaryBuilder& b, const std::vector<Column>& columns,
                                 bool with_reward) {
  auto successful = [](const UnitRecord& u) { return greedy(u, "successful"); };
  std::vector<Line> lines{
      b.count("# of Successes (greedy policy, success probability >= 0.99)", "successes",
              successful),
      b.count("Within 0.5% of the exact optimum and successful", "", near_optimal(columns)),
      b.count("Optimal (expected return equals the exact optimum)", "",
              [](const UnitRecord& u) { return greedy(u, "optimal"); }),
      b.mean(
          "Mean expected return of the greedy policy", "", every_unit,
          [](const UnitRecord& u) { return number_at(u, "/greedy/evaluation/expected_return"); },
          2),
      b.mean(
          "Mean success probability of the greedy policy", "", every_unit,
          [](const UnitRecord& u) { return evaluation(u)["success_probability"].get<double>(); },
          4),
      b.mean(
          "Avg. time(secs.)", "", every_unit, [](const UnitRecord& u) { return u.seconds; }, 3),
      b.mean(
          "Mean environment steps per trial", "", every_unit,
          [](const UnitRecord& u) { return number(u, "steps"); }, 0),
      b.input("Exact optimum of the game", "exact_optimum", 2),
  };
  if (with_reward) {
    lines.insert(lines.begin() + 5, b.mean(
                                        "Mean probability of collecting a reward", "", every_unit,
                                        [](const UnitRecord& u) {
                                          return evaluation(u)["reward_probability"].get<double>();
                                        },
                                        3));
  }
  return lines;
}

// What the improved profile is, for the differences, from its columns' configs (the learning
// rate's decay is that of the columns against random adversaries).
std::string improved_sentence(const std::vector<Column>& columns) {
  const json& config = columns.front().inputs["config"];
  double alpha_decay = 0;
  for (const Column& column : columns) {
    alpha_decay = std::max(alpha_decay, column.inputs["config"]["alpha_decay"].get<double>());
  }
  return "Profile improved: not the paper's method but tabular Q-learning built to learn the game "
         "(README, \"Improved tabular profile\"): the table's state is the whole game state (UAV "
         "cell, adversary cells, collected rewards), the max runs over legal moves of the next "
         "state, wins and captures are not bootstrapped, truncation at the step cap is, gamma 1, "
         "epsilon falls linearly from 1 to 0 over " +
         format_value(config["epsilon_linear_fraction"].get<double>() * 100, 0) +
         "% of the epochs, learning rate 1 / n^" + format_value(alpha_decay, 1) +
         " for an entry's n-th update against random adversaries, 1 against deterministic ones. "
         "It trains " +
         config["epochs"].dump() +
         " epochs, not the paper's count, and its successes are scored "
         "exactly, so they are not comparable with the published counts.";
}

// Histogram of the training wins of every trial, one series per column of `b`.
Chart wins_chart(const SummaryBuilder& b, const Block& block, const std::string& title) {
  Chart chart{title, "histogram", "training wins per trial", "trials", {}, "", {}};
  const auto samples = b.values(every_unit, [](const UnitRecord& u) { return number(u, "wins"); });
  for (std::size_t c = 0; c < samples.size(); ++c) {
    chart.series.push_back({block.columns[c], {}, samples[c]});
  }
  return chart;
}

// The setup lines after the first (begin_summary's).
std::vector<std::string> setup_lines(const ReplicateSettings& settings,
                                     const std::vector<Column>& columns) {
  const json& first = columns.front().inputs;
  const bool improved = first["config"].value("full_game_state", false);
  std::vector<std::string> lines;
  if (improved) {
    lines.push_back(
        "profile improved, scored exactly: the final greedy policy over whole game states "
        "(argmax over legal actions, ties to the lowest action id) is evaluated on the whole "
        "game; successful = success probability >= 0.99, within 0.5% = also an expected return "
        "at least 99.5% of the exact optimum; " +
        first["config"]["epochs"].dump() + " epochs per trial");
  } else {
    lines = {
        "scored exactly: the final greedy policy (argmax over legal actions, ties to the lowest "
        "action id) is evaluated on the whole game; successful = success probability >= 0.99, "
        "optimal = expected return equals the exact optimum, one Q-value away = some single "
        "(flag level, cell) change gives the property",
        "as printed (T7, what the authors could see): the policy of their printout (argmax over "
        "all four actions, illegal ones included, the first index winning ties) followed from the "
        "start against the adversary; it counts when no arrow on its way points off the grid and "
        "it has the property as above"};
  }
  lines.push_back(
      "rules: " +
      std::string(first["config"]["shared_random_coin"].get<bool>()
                      ? "random adversaries share one coin (E3)"
                      : "random adversaries move independently") +
      (first["config"]["step_cap"].is_null()
           ? ", no step cap (T1)"
           : ", training truncated at " + first["config"]["step_cap"].dump() + " steps"));
  if (settings.quick) lines.push_back("quick run: reduced sizes, not the paper's");
  return lines;
}

bool has_row_union(const std::vector<Column>& columns) {
  return columns.front().inputs["config"]["bootstrap_row_union"].get<bool>();
}

// What T9 does, and whether this profile has it.
std::string row_union_sentence(const std::vector<Column>& columns) {
  return "Failures: the authors' bootstrap max reads every cell of rows r' and c' of the flag "
         "level (T9: numpy takes Q[L, (r', c')] as two row indices), so the +200 flag entries "
         "feed back into themselves, Q climbs towards 200 / (1 - gamma) = 20,000, captures "
         "barely register and loops never correct themselves. That is why the paper's trials "
         "fail; " +
         std::string(has_row_union(columns)
                         ? "ours has T9 and fails the same way."
                         : "this profile takes the max over the next cell's actions instead.");
}

// The exact optimum of the random column, as printed.
std::string random_optimum(const std::vector<Column>& columns) {
  std::optional<double> optimum;
  for (const Column& column : columns) {
    if (column.key == "random") optimum = column.inputs["exact_optimum"].get<double>();
  }
  return format_value(optimum, 2);
}

std::string percent(double rate) {
  return std::to_string(std::lround(rate * 100)) + "%";
}

std::string range_text(int n, double rate) {
  const Interval range = binomial_range(n, rate);
  return std::to_string(static_cast<int>(range.low)) + "-" +
         std::to_string(static_cast<int>(range.high));
}

TableSummary start_summary(int number, std::string title, const ReplicateSettings& settings,
                           const std::vector<Column>& columns) {
  TableSummary summary = begin_summary(number, std::move(title), settings, columns, "trials");
  for (std::string& line : setup_lines(settings, columns)) summary.setup.push_back(std::move(line));
  return summary;
}

// ---- Table 1 ---------------------------------------------------------------------------------

Result<std::vector<Column>> table1_columns(const ReplicateSettings& settings) {
  const int trials = settings.trials.value_or(10);
  std::vector<Column> columns;
  for (const auto& [movement, label] : kMovementColumns) {
    CASEVAC_TRY(Column column,
                make_column("paper-5x5", movement, settings,
                            epochs_for(settings, "paper-5x5", 1000), movement, label, "", trials));
    columns.push_back(std::move(column));
  }
  return columns;
}

TableSummary table1_summary(const ReplicateSettings& settings, const std::vector<Column>& columns,
                            const std::vector<std::vector<UnitRecord>>& units,
                            const Published& published) {
  const bool improved = is_improved(columns);
  TableSummary summary =
      start_summary(1,
                    "5x5 Environment, epsilon-Greedy Tabular Method (trials x " +
                        columns.front().inputs["config"]["epochs"].dump() + " epochs per column)",
                    settings, columns);
  SummaryBuilder b(1, "", columns, units, published);
  if (improved) {
    Block block = b.block("");
    block.lines = improved_lines(b, columns, false);
    summary.charts.push_back(wins_chart(b, block, "Table 1: training wins per trial"));
    summary.blocks.push_back(std::move(block));
    summary.differences = {improved_sentence(columns), "Times: C++ against the authors' Python."};
    return summary;
  }
  auto successful = [](const UnitRecord& u) { return greedy(u, "successful"); };
  auto optimal = [](const UnitRecord& u) { return greedy(u, "optimal"); };
  auto unsuccessful = [](const UnitRecord& u) { return !greedy(u, "successful"); };
  auto wins = [](const UnitRecord& u) { return number(u, "wins"); };
  auto optimal_wins = [](const UnitRecord& u) { return number(u, "optimal_wins"); };
  auto seconds = [](const UnitRecord& u) { return u.seconds; };
  Block block = b.block("");
  block.lines = {
      b.count("# of Successes", "successes", successful),
      b.count("# of Successes as printed (T7)", "",
              [](const UnitRecord& u) { return greedy(u, "printed_successful"); }),
      b.mean("Avg. # of Wins if Successful", "avg_wins_if_successful", successful, wins, 1),
      b.count("Optimal Successes", "optimal_successes", optimal),
      b.mean("Avg. # of Optimal Wins if Optimal", "avg_optimal_wins_if_optimal", optimal,
             optimal_wins, 1),
      b.mean("Avg. # of Wins If Not Successful", "avg_wins_if_not_successful", unsuccessful, wins,
             1),
      b.mean("Avg. # of Optimal Wins If Not Successful", "avg_optimal_wins_if_not_successful",
             unsuccessful, optimal_wins, 1),
      b.mean("Time(secs.) If Successful", "seconds_if_successful", successful, seconds, 4),
      b.mean("Time(secs.) If Not Successful", "seconds_if_not_successful", unsuccessful, seconds,
             4),
      b.count("One Q-value away from optimal (of the non-optimal)", "one_q_value_away_from_optimal",
              [](const UnitRecord& u) {
                return !greedy(u, "optimal") && greedy(u, "one_away_from_optimal");
              }),
      b.count("One Q-value away from successful (of the unsuccessful)", "",
              [](const UnitRecord& u) {
                return !greedy(u, "successful") && greedy(u, "one_away_from_successful");
              }),
      b.mean(
          "Mean success probability of the greedy policy", "", every_unit,
          [](const UnitRecord& u) {
            return u.outcome["greedy"]["evaluation"]["success_probability"].get<double>();
          },
          3),
      b.mean(
          "Mean environment steps per trial", "", every_unit,
          [](const UnitRecord& u) { return number(u, "steps"); }, 0),
      b.input("Exact optimum of the game", "exact_optimum", 2),
  };
  summary.charts.push_back(wins_chart(b, block, "Table 1: training wins per trial"));
  summary.blocks.push_back(std::move(block));
  const int trials = columns.front().units;
  summary.differences = {
      row_union_sentence(columns),
      "The authors' code, seeded, 1000 epochs: " + percent(kAuthorsClockwiseRate) +
          " of trials successful clockwise, " + percent(kAuthorsCounterclockwiseRate) +
          " counterclockwise (spec 3.2); at those rates 95% of columns of " +
          std::to_string(trials) + " trials count " + range_text(trials, kAuthorsClockwiseRate) +
          " and " + range_text(trials, kAuthorsCounterclockwiseRate) + " successes (binomial).",
      "Clockwise and counterclockwise are mirror images (E4), but rows r' and c' are not the "
      "mirror of the mirrored cell's rows, so under T9 the two columns differ.",
      "Random column: a policy that ignores the adversary (T8) cannot be safe against it, so there "
      "are no successes in either; the long unsuccessful runs come from cycling (T1).",
      "Random column's \"optimal\": the exact optimum (" + random_optimum(columns) +
          ") dodges the adversary, which a policy that ignores it cannot, so \"one Q-value away "
          "from optimal\" is 0 by construction; the paper's 6 of 10 count against some other "
          "idea of optimal.",
      "Adversary start (E1): the paper's Game Setup puts it lower-left of the reward, its code "
      "and Computational Results upper-left; ours starts upper-left, as the code.",
      "Times: C++ against the authors' Python; only the ratio between columns is comparable."};
  if (settings.profile == Profile::kPaper) {
    summary.differences.push_back(
        "Profile paper: the method as the paper describes it (post-step flag level, max over legal "
        "actions, terminal steps not bootstrapped, independent adversaries, training truncated at "
        "10 n^2 steps); the published figures come from the reference code.");
  }
  return summary;
}

// ---- Table 5 ---------------------------------------------------------------------------------

// The paper's epoch counts; a quick run uses a tenth of each.
int table5_epochs(const ReplicateSettings& settings, int published) {
  const int epochs = settings.profile == Profile::kImproved
                         ? epochs_for(settings, "paper-9x9", 0) * published / 5000
                         : published;
  return settings.quick ? epochs / 10 : epochs;
}

Result<std::vector<Column>> table5_columns(const ReplicateSettings& settings) {
  const int trials = settings.trials.value_or(settings.quick ? 3 : 10);
  std::vector<Column> columns;
  for (int published : {2500, 5000}) {
    const int epochs = table5_epochs(settings, published);
    for (const auto& [movement, label] : kMovementColumns) {
      CASEVAC_TRY(Column column, make_column("paper-9x9", movement, settings, epochs,
                                             std::to_string(published) + "/" + movement, label,
                                             std::to_string(published), trials));
      columns.push_back(std::move(column));
    }
  }
  return columns;
}

TableSummary table5_summary(const ReplicateSettings& settings, const std::vector<Column>& columns,
                            const std::vector<std::vector<UnitRecord>>& units,
                            const Published& published) {
  TableSummary summary = start_summary(
      5, "9x9 Environment, epsilon-Greedy Tabular Method (trials per column)", settings, columns);
  int full_successes = 0;
  int trials = 0;
  for (int published_epochs : {2500, 5000}) {
    const std::string key = std::to_string(published_epochs);
    SummaryBuilder b(5, key, columns, units, published);
    const int epochs = table5_epochs(settings, published_epochs);
    Block block = b.block("Total number of training epochs: " + std::to_string(epochs));
    if (is_improved(columns)) {
      block.lines = improved_lines(b, columns, true);
      summary.charts.push_back(wins_chart(
          b, block, "Table 5, " + std::to_string(epochs) + " epochs: training wins per trial"));
      summary.blocks.push_back(std::move(block));
      continue;
    }
    auto award = [](const UnitRecord& u) { return greedy(u, "single_award"); };
    block.lines = {
        b.count("Number of successful single award policies", "single_award_successes", award),
        b.count("Successful single award policies as printed (T7)", "",
                [](const UnitRecord& u) { return greedy(u, "printed_single_award"); }),
        b.count("One Q-value away from a successful single award policy",
                "one_q_value_away_from_single_award",
                [](const UnitRecord& u) {
                  return !greedy(u, "single_award") && greedy(u, "one_away_from_single_award");
                }),
        b.mean(
            "Avg. time(secs.)", "avg_seconds", every_unit,
            [](const UnitRecord& u) { return u.seconds; }, 3),
        b.count("Policies collecting both rewards and exiting (successful)", "",
                [](const UnitRecord& u) { return greedy(u, "successful"); }),
        b.mean(
            "Mean probability of collecting a reward", "", every_unit,
            [](const UnitRecord& u) {
              return u.outcome["greedy"]["evaluation"]["reward_probability"].get<double>();
            },
            3),
        b.mean(
            "Mean training wins", "", every_unit,
            [](const UnitRecord& u) { return number(u, "wins"); }, 1),
        b.mean(
            "Mean environment steps per trial", "", every_unit,
            [](const UnitRecord& u) { return number(u, "steps"); }, 0),
        b.input("Exact optimum of the game", "exact_optimum", 2),
    };
    for (const auto& column_units : b.units()) {
      for (const UnitRecord& u : column_units) {
        full_successes += greedy(u, "successful");
        ++trials;
      }
    }
    summary.charts.push_back(wins_chart(
        b, block, "Table 5, " + std::to_string(epochs) + " epochs: training wins per trial"));
    summary.blocks.push_back(std::move(block));
  }
  if (is_improved(columns)) {
    summary.differences = {
        improved_sentence(columns),
        "Blocks: the paper's 2,500 and 5,000 epochs become half the improved budget and all of "
        "it, so that the two blocks still compare a shorter and a longer training.",
        "Times: C++ against the authors' Python."};
    return summary;
  }
  summary.differences = {
      row_union_sentence(columns),
      "Both rewards: " + std::to_string(full_successes) + " of " + std::to_string(trials) +
          " of our trials end with a greedy policy that collects both rewards and exits; the "
          "paper says none of its trials did.",
      "Single award: ours is exact (probability >= 0.99 of collecting a reward), and the row as "
      "printed scores the printout the authors could see (T7). Under T9, by 5000 epochs Q has "
      "saturated near its bound and our greedy policies loop near the start, while the paper "
      "counts more single awards at 5000 epochs than at 2500; the 9x9 file has the same "
      "expression, but spec 3.2's bit-for-bit replay is of 5x5 runs only.",
      "Times: C++ against the authors' Python (7,537 s per 5,000-epoch trial); the long runs "
      "come from cycling without a step cap (T1)."};
  if (settings.profile == Profile::kPaper) {
    summary.differences.push_back(
        "Profile paper: post-step flag level, max over legal actions, no bootstrap at terminal "
        "steps, independent adversaries, training truncated at 10 n^2 steps.");
  }
  return summary;
}

}  // namespace

std::vector<TableDefinition> tabular_tables() {
  const std::span<const RecordField> fields = find_method("tabular").value()->record_fields;
  return {{1, "tabular", fields, table1_columns, table1_summary},
          {5, "tabular", fields, table5_columns, table5_summary}};
}

}  // namespace casevac::cli
