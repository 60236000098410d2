// Tables 2 and 6: Deep Q-learning on the 5x5 and 9x9 games.
//
// A unit is a replication: a new network trained for up to 1000 games, stopping at its first win
// in the reference profile (spec 4.4). After training, the network plays one more game greedily,
// without exploration or learning, which shows what it learned: the published successes are the
// exploration's wins under the frozen action set (spec 4.9), not the network's. The improved
// profile plays all its games and scores the trained network's greedy policy exactly on the game
// instead (success = success probability >= 0.99, reward = its expected return).
#include "replicate/engine/method_column.h"
#include "replicate/engine/table.h"
#include "replicate/tables/summary.h"

namespace casevac::cli {
namespace {

using nlohmann::json;

struct DqnTableShape {
  int number;
  const char* scenario;
  const char* title;
  int published_optimum;  ///< the paper's regret is against 294 / 475
  const char* time_row;   ///< the published time row and its unit
  double time_divisor;    ///< seconds per published time unit
  int quick_replications;
  int quick_epochs;  ///< 0: the profile's own
};

constexpr DqnTableShape kDqnTables[] = {
    {2, "paper-5x5", "5x5 Environment, Deep Q-Learning Results", 294, "seconds", 1, 10, 0},
    {6, "paper-9x9", "9x9 Environment, Deep Q-Learning Results", 475, "days", 86400, 2, 10},
};

const DqnTableShape& dqn_table_shape(int number) {
  return number == 2 ? kDqnTables[0] : kDqnTables[1];
}

Result<Column> make_column(const DqnTableShape& shape, const ReplicateSettings& settings,
                           const std::string& movement, std::string label) {
  MethodParams params;
  params.profile = settings.profile;
  if (settings.quick && shape.quick_epochs > 0) params.epochs = shape.quick_epochs;
  CASEVAC_TRY(auto method, ColumnMethod::make(shape.scenario, movement, "dqn", params));
  const int replications =
      settings.replications.value_or(settings.quick ? shape.quick_replications : 50);
  return method_column(std::move(method), movement, std::move(label), "", replications);
}

Result<std::vector<Column>> dqn_columns(int number, const ReplicateSettings& settings) {
  const DqnTableShape& shape = dqn_table_shape(number);
  std::vector<Column> columns;
  for (const auto& [movement, label] :
       {std::pair{"clockwise", "Clockwise"}, std::pair{"counterclockwise", "Counterclockwise"},
        std::pair{"random", "Random"}}) {
    CASEVAC_TRY(Column column, make_column(shape, settings, movement, label));
    columns.push_back(std::move(column));
  }
  return columns;
}

bool greedy_won(const UnitRecord& u) {
  return u.outcome["greedy_game"]["outcome"] == "success";
}
double best_reward(const UnitRecord& u) {
  return u.outcome["best_total_reward"].get<double>();
}
UnitValue field(const char* name) {
  return [name](const UnitRecord& u) { return u.outcome[name].get<double>(); };
}
// Null when the record has none (a record of another profile read as this one's).
const json& greedy_evaluation(const UnitRecord& u) {
  static const json kNone;
  static const json::json_pointer kPointer("/greedy_policy/evaluation");
  return u.outcome.contains(kPointer) ? u.outcome.at(kPointer) : kNone;
}
// The greedy policy's exact expected return (a successful policy ends, so it is finite).
double expected_return(const UnitRecord& u) {
  return number_at(u, "/greedy_policy/evaluation/expected_return");
}
double success_probability(const UnitRecord& u) {
  return number_at(u, "/greedy_policy/evaluation/success_probability");
}
// False when the evaluation did not converge (the unit failed without a score).
bool evaluated(const UnitRecord& u) {
  return !greedy_evaluation(u).is_null();
}

bool scores_greedy_policy(const json& config) {
  return config.value("unit_score", "") == "greedy_policy";
}

// The setup line of the improved profile's switches.
std::string improved_setup(const json& config) {
  return "input: one-hot planes (UAV, each adversary, uncollected rewards); illegal moves masked "
         "in acting and in the target; target network synced every " +
         config["target_sync_steps"].dump() +
         " training steps, Double DQN, Huber loss, minibatch " + config["batch_size"].dump() +
         " per step, replay memory " + config["memory_capacity"].dump() + ", epsilon " +
         config["epsilon_start"].dump() + " -> " + config["epsilon"].dump() + " over " +
         config["epsilon_anneal_steps"].dump() + " steps, discount " + config["discount"].dump() +
         ", games truncated at " + config["rules"]["step_cap"].dump() +
         " steps; scored exactly: the trained network's greedy policy evaluated on the whole game, "
         "successful = success probability >= 0.99, reward = its expected return";
}

// The rows of a profile whose units are scored by their training games (spec 4.5).
std::vector<Line> training_game_lines(const SummaryBuilder& b, const DqnTableShape& shape,
                                      const Line& time) {
  const double optimum = shape.published_optimum;
  return {
      b.count("# of Successes", "successes", succeeded),
      b.mean("Average Reward (over successes)", "average_reward", succeeded, best_reward, 2, true),
      b.mean(
          "Average Regret (vs " + std::to_string(shape.published_optimum) + ")", "average_regret",
          succeeded, [optimum](const UnitRecord& u) { return optimum - best_reward(u); }, 2),
      time,
  };
}

// The rows of a profile whose units are scored by their greedy policy's exact value.
std::vector<Line> greedy_policy_lines(const SummaryBuilder& b, const DqnTableShape& shape,
                                      const Line& time) {
  const double optimum = shape.published_optimum;
  return {
      b.count("# of Successes (greedy policy, success probability >= 0.99)", "successes",
              succeeded),
      b.mean("Average Reward (greedy policy's expected return, over successes)", "average_reward",
             succeeded, expected_return, 2, true),
      b.mean(
          "Average Regret (vs " + std::to_string(shape.published_optimum) + ")", "average_regret",
          succeeded, [optimum](const UnitRecord& u) { return optimum - expected_return(u); }, 2),
      time,
      b.mean("Mean success probability of the greedy policy", "", evaluated, success_probability,
             4),
      b.count("Greedy policy not evaluated (its evaluation did not converge)", "",
              [](const UnitRecord& u) { return !evaluated(u); }),
  };
}

TableSummary dqn_summary(int number, const ReplicateSettings& settings,
                         const std::vector<Column>& columns,
                         const std::vector<std::vector<UnitRecord>>& units,
                         const Published& published) {
  const DqnTableShape& shape = dqn_table_shape(number);
  TableSummary summary = begin_summary(number, shape.title, settings, columns, "replications");
  const json& config = columns.front().inputs["config"];
  const bool exact_score = scores_greedy_policy(config);
  summary.setup.front() +=
      (exact_score ? ", " : ", up to ") + config["epochs"].dump() + " games each" +
      (config["stop_at_first_win"].get<bool>() ? ", stopping at the first win" : "");
  summary.setup.insert(
      summary.setup.end(),
      {"network " + config["hidden_width"].dump() + "-wide x " + config["hidden_layers"].dump() +
           " hidden LeakyReLU layers, float32, Adam; actions: " +
           config["action_set"].get<std::string>() + ", exploration " +
           config["exploration"].get<std::string>() +
           (config["exploration"] == "constant" ? " " + config["epsilon"].dump() : "") +
           ", adversaries carried over between games: " + config["carry_over_adversaries"].dump(),
       "after training, the network plays one greedy game without learning (the greedy row)"});
  if (exact_score) summary.setup.push_back(improved_setup(config));
  if (settings.quick) {
    summary.setup.push_back("quick run: reduced replications" +
                            std::string(shape.quick_epochs > 0 ? " and games" : "") +
                            ", not the paper's");
  }
  SummaryBuilder b(number, "", columns, units, published);
  Block block = b.block("Adversary movement");
  const Line time = b.column_time("Time (" + std::string(shape.time_row) + ")", shape.time_row,
                                  shape.time_divisor, shape.time_divisor > 1 ? 6 : 2);
  block.lines =
      exact_score ? greedy_policy_lines(b, shape, time) : training_game_lines(b, shape, time);
  block.lines.insert(block.lines.end(),
                     {
                         b.count("Greedy game of the trained network won", "", greedy_won),
                         b.mean("Mean games played", "", every_unit, field("epochs"), 1),
                         b.mean("Mean captures", "", every_unit, field("captures"), 1),
                         b.mean("Mean training steps", "", every_unit, field("training_steps"), 0),
                         b.input("Exact optimum of the game", "exact_optimum", 2),
                     });
  summary.blocks.push_back(std::move(block));
  Chart rewards_chart{
      "Table " + std::to_string(number) + ": rewards of the successful replications",
      "histogram",
      exact_score ? "expected return" : "best total reward",
      "replications",
      {},
      "",
      {}};
  const auto rewards = b.values(succeeded, exact_score ? expected_return : best_reward);
  for (std::size_t c = 0; c < columns.size(); ++c) {
    rewards_chart.series.push_back({columns[c].label, {}, rewards[c]});
  }
  summary.charts.push_back(rewards_chart);
  if (settings.profile == Profile::kReference) {
    summary.differences.push_back(
        "Reference profile: the published successes come from the frozen action set {right, "
        "down} (D1) and epsilon 0.8 (D2), not from learning (spec 4.9): a walk of right/down "
        "moves, with random substitutions at the borders, wins the 5x5 game within a few games "
        "and the 9x9 game rarely. The greedy row shows how seldom the trained network itself "
        "wins.");
  } else if (settings.profile == Profile::kPaper) {
    summary.differences.push_back(
        "Profile paper: true legal actions, epsilon 0.2, adversaries reset every game, the input "
        "shows the remaining rewards, and a capture fails the replication. The input does not "
        "show the adversary and the first game starts untrained, so most replications end with "
        "a capture in their first game.");
  } else {
    summary.differences.push_back(
        "Profile improved: not the paper's method but a DQN built to learn the game (the setup "
        "line lists its switches), every game played, a capture ending only its game. Its "
        "successes count trained networks whose greedy policy wins with probability >= 0.99, "
        "scored exactly; the published successes count replications with one won training game "
        "(from the reference code), a different and much weaker criterion.");
  }
  summary.differences.push_back(
      "Metrics as the paper's (D7): the average reward is over successful replications; the "
      "regret is against the deterministic optimum (294 / 475), also for the random column, "
      "whose exact optimum is lower.");
  summary.differences.push_back(
      "Times: ours are the summed replication times of the column (Eigen, float32, batched "
      "predictions); the paper's are Keras's, one prediction at a time.");
  return summary;
}

}  // namespace

std::vector<TableDefinition> dqn_tables() {
  return numbered_tables({2, 6}, "dqn", dqn_columns, dqn_summary);
}

}  // namespace casevac::cli
