// The interactive Session the web page drives (tested natively and under node): the method
// registry, training in slices, shown games, overlays and replications.
#include <cmath>
#include <numeric>

#include <nlohmann/json.hpp>

#include "casevac/game/input_limits.h"
#include "casevac/learn/dqn.h"
#include "casevac/learn/tabular.h"
#include "casevac/plan/online.h"
#include "casevac/plan/optimal_method.h"
#include "casevac/session/session.h"
#include "casevac/session/share.h"
#include "support.h"

using namespace casevac;

namespace {

std::string scenario_text(const std::string& name) {
  return casevac::testing::read_text(casevac::testing::assets_dir() + "/scenarios/" + name +
                                     ".json");
}

void load(Session& session, const std::string& name, std::string_view method = "optimum",
          MethodParams params = {}) {
  REQUIRE(session.load(scenario_text(name)).ok());
  const auto chosen = session.set_method(method, params);
  REQUIRE_MESSAGE(chosen.ok(), (chosen.ok() ? "" : chosen.error().message));
}

MethodParams learner_params(Profile profile, int epochs) {
  MethodParams params;
  params.profile = profile;
  params.epochs = epochs;
  return params;
}

}  // namespace

TEST_CASE("a session plays the optimal game to the end") {
  Session session;
  load(session, "paper-5x5");
  const auto optimum = session.optimum();
  REQUIRE(optimum.ok());
  CHECK(optimum->expected_return == 294.0);
  while (session.state().status == Status::kOngoing) REQUIRE(session.step(std::nullopt).ok());
  CHECK(session.state().status == Status::kSuccess);
  CHECK(session.state().score == 294);
  const auto over = session.step(Action::kUp);
  REQUIRE_FALSE(over.ok());
  CHECK(over.error().message == "the game is over (success): reset to play again");
  session.new_game();
  CHECK(session.state() == initial_state(session.scenario()));
}

TEST_CASE("a session rejects bad scenarios and illegal moves with messages") {
  Session session;
  CHECK(session.step(Action::kRight).error().message == "no scenario loaded");
  CHECK(session.load("{").error().message.find("malformed JSON") == 0);
  REQUIRE(session.load(scenario_text("paper-5x5")).ok());
  CHECK(session.step(Action::kUp).error().message == "action 'up' leaves the grid at (0, 0)");
  // A rejected scenario leaves the loaded one in place.
  CHECK_FALSE(session.load(R"({"name": "x"})").ok());
  CHECK(session.scenario().name() == "paper-5x5");
}

TEST_CASE("the same seed replays the same adversary moves") {
  Session a;
  Session b;
  load(a, "ace", "manual");
  load(b, "ace", "manual");
  REQUIRE(a.reset(9).ok());
  REQUIRE(b.reset(9).ok());
  for (int i = 0; i < 6; ++i) {
    const Action move = i % 2 ? Action::kRight : Action::kDown;
    REQUIRE(a.step(move).ok());
    REQUIRE(b.step(move).ok());
  }
  CHECK(a.state() == b.state());
}

TEST_CASE("the registry lists every method, each available in this build") {
  std::string names;
  for (const MethodEntry& entry : method_registry()) {
    names += (names.empty() ? "" : ", ") + std::string(entry.name);
    CHECK_MESSAGE((entry.create != nullptr), entry.name);
  }
  CHECK(find_method("tabular").value()->learns);
  CHECK(find_method("dqn").value()->learns);
  CHECK(find_method("online").value()->uses(Param::kObservations));
  CHECK_FALSE(find_method("tabular").value()->uses(Param::kObservations));
  CHECK(find_method("dqn").value()->offers(Hook::kSaveModel));
  CHECK_FALSE(find_method("online").value()->offers(Hook::kSaveModel));
  CHECK(find_method("optimum").value()->profiles.empty());
  CHECK(find_method("online").value()->has_profile(Profile::kPaper));
  CHECK_FALSE(find_method("manual").value()->has_cli);
  CHECK(methods_using(Param::kEpochs) == "tabular or dqn");
  CHECK(methods_offering(Hook::kTrace) == "tabular, dqn, online or optimum");
  Session session;
  load(session, "paper-5x5", "tabular");
  CHECK(session.set_method("sarsa", {}).error().message ==
        "method: unknown method 'sarsa' (available: " + names + ")");
  MethodParams bad;
  bad.epochs = 0;
  CHECK(session.set_method("tabular", bad).error().message ==
        "epochs: must be 1..10000000 (got 0)");
  CHECK(session.set_method("dqn", bad).error().message == "epochs: must be 1..10000000 (got 0)");
  CHECK(session.method().name == "tabular");  // unchanged by the failures
}

TEST_CASE("the registry gives a planner's own phi: the capture's cost in the improved profile") {
  const Scenario scenario = casevac::testing::load_scenario("paper-5x5");
  const MethodEntry& online = **find_method("online");
  CHECK(default_phi(online, Profile::kImproved, scenario) == 999.0);  // step - capture
  CHECK(default_phi(online, Profile::kReference, scenario) == 100000.0);
  CHECK(default_phi(online, Profile::kPaper, scenario) == 100000.0);
  CHECK_FALSE(default_phi(**find_method("tabular"), Profile::kImproved, scenario).has_value());
}

TEST_CASE("the registry gives a learner's own epochs and a comparison unit's name") {
  const Scenario five = parse_scenario(scenario_text("paper-5x5")).value();
  const Scenario nine = parse_scenario(scenario_text("paper-9x9")).value();
  const MethodEntry& tabular = *find_method("tabular").value();
  const MethodEntry& optimum = *find_method("optimum").value();
  CHECK(default_epochs(tabular, Profile::kImproved, five) == improved_tabular_epochs(five));
  CHECK(default_epochs(tabular, Profile::kImproved, nine) == improved_tabular_epochs(nine));
  CHECK(default_epochs(tabular, Profile::kReference, nine) == 1000);
  CHECK(default_epochs(*find_method("dqn").value(), Profile::kImproved, five) ==
        dqn_config(Profile::kImproved, five).epochs);
  CHECK_FALSE(default_epochs(optimum, Profile::kImproved, five).has_value());
  // The session's method trains for that budget when no epochs are given.
  Session session;
  MethodParams improved;
  improved.profile = Profile::kImproved;
  load(session, "paper-5x5", "tabular", improved);
  CHECK(session.epochs() == improved_tabular_epochs(five));
  // A method without profiles has no profile in its key (`casevac compare`'s unit names).
  CHECK(compare_unit_name(compare_column_key("paper-5x5", "scenario", tabular, Profile::kImproved),
                          0) == "compare/paper-5x5/scenario/tabular/improved/0");
  CHECK(compare_unit_name(compare_column_key("ace", "random", optimum, Profile::kImproved), 7) ==
        "compare/ace/random/optimum/7");
  load(session, "paper-5x5", "optimum");
  CHECK(session.unit_optimum().value() == 294.0);
  const auto unit = session.run_unit(42);
  REQUIRE(unit.ok());
  CHECK(unit->seed == 42);
  CHECK(session.replications().empty());  // not kept
}

TEST_CASE("tabular training in slices is the CLI's trial, epoch for epoch") {
  for (const Profile profile : {Profile::kReference, Profile::kPaper}) {
    const Scenario scenario = casevac::testing::load_scenario("paper-5x5", Movement::kRandom);
    const TabularConfig config = tabular_config(profile, scenario, 60);
    Rules rules = tabular_rules(scenario, config);
    rules.step_cap.reset();
    const auto game = casevac::testing::solve_game(scenario, rules);
    std::vector<TrainingEpisode> cli;  // the epochs as the CLI's trace sees them
    const auto trial =
        run_tabular_trial(scenario, config, 11, game.model, game.solution.expected_return,
                          [&](const TabularTraining& t) { cli.push_back(t.last_episode()); });
    REQUIRE(trial.ok());

    Session session;
    load(session, "paper-5x5", "tabular", learner_params(profile, 60));
    REQUIRE(session.set_adversary(Movement::kRandom).ok());
    REQUIRE(session.reset(11).ok());
    std::vector<TrainingEpisode> episodes;
    while (session.epochs_done() < session.epochs()) {
      const auto slice = session.train(7);
      REQUIRE(slice.ok());
      CHECK(slice->episodes.size() <= 7);
      CHECK(slice->epochs_done == session.epochs_done());
      episodes.insert(episodes.end(), slice->episodes.begin(), slice->episodes.end());
    }
    REQUIRE(episodes.size() == cli.size());
    long long steps = 0;
    for (std::size_t i = 0; i < episodes.size(); ++i) {
      CHECK(episodes[i].epoch == cli[i].epoch);
      CHECK(episodes[i].steps == cli[i].steps);
      CHECK(episodes[i].score == cli[i].score);
      CHECK(episodes[i].epsilon == cli[i].epsilon);
      steps += episodes[i].steps;
    }
    CHECK(steps == trial->steps);
    CHECK(session.train(5)->episodes.empty());  // the trial is over
    // Visits count every cell entered, plus the start of each epoch.
    const auto& visits = session.visits();
    CHECK(std::accumulate(visits.begin(), visits.end(), int64_t{0}) ==
          steps + static_cast<int64_t>(episodes.size()));
    const auto evaluation = session.evaluation();
    REQUIRE(evaluation.ok());
    REQUIRE(evaluation->has_value());
    CHECK((*evaluation)->success_probability == trial->greedy->evaluation.success_probability);
  }
}

TEST_CASE("an untrained greedy policy cycles until the shown game's cap") {
  Session session;
  load(session, "paper-5x5", "tabular", learner_params(Profile::kReference, 100));
  CHECK_FALSE(session.rules().shared_random_coin);  // a clockwise adversary
  REQUIRE(session.rules().step_cap == 250);
  while (session.state().status == Status::kOngoing) REQUIRE(session.step(std::nullopt).ok());
  CHECK(session.state().status == Status::kTruncated);
  CHECK(session.state().t == 250);
  CHECK(session.optimum().ok());
  CHECK(session.train(1).ok());  // training goes on beside the shown game
  CHECK(session.epochs_done() == 1);
}

TEST_CASE("methods shown with one seed face the same adversary draws") {
  Session optimal;
  Session learner;
  load(optimal, "paper-5x5", "optimum");
  load(learner, "paper-5x5", "tabular", learner_params(Profile::kPaper, 200));
  for (Session* s : {&optimal, &learner}) {
    REQUIRE(s->set_adversary(Movement::kRandom).ok());
    REQUIRE(s->reset(4).ok());
  }
  REQUIRE(learner.train(200).ok());
  learner.new_game();
  int compared = 0;
  while (optimal.state().status == Status::kOngoing && learner.state().status == Status::kOngoing) {
    REQUIRE(optimal.step(std::nullopt).ok());
    REQUIRE(learner.step(std::nullopt).ok());
    CHECK(optimal.state().adversaries == learner.state().adversaries);
    ++compared;
  }
  CHECK(compared > 0);
}

TEST_CASE("manual play needs the user's moves") {
  Session session;
  load(session, "paper-5x5", "manual");
  CHECK(session.step(std::nullopt).error().message ==
        "manual play: choose a move (arrow keys or the move buttons)");
  REQUIRE(session.step(Action::kRight).ok());
  CHECK(session.state().agent == 1);
  CHECK(session.replicate_next().error().message ==
        "manual play has no replications: choose a method");
  CHECK(session.train(1).error().message == "method 'manual' does not learn: nothing to train");
  CHECK_FALSE(session.action_values()->has_value());
}

TEST_CASE("action values: the optimum's Q and the tabular table, with their greedy moves") {
  Session session;
  load(session, "paper-9x9", "optimum");
  const auto values = session.action_values();
  REQUIRE(values.ok());
  REQUIRE(values->has_value());
  const ActionValues& v = **values;
  const int start = session.scenario().start();
  const Action optimal = static_cast<Action>(v.greedy[start]);
  CHECK(v.values[start][static_cast<int>(optimal)] == doctest::Approx(475.0));
  CHECK(std::isnan(v.values[start][static_cast<int>(Action::kUp)]));  // off the grid
  REQUIRE(session.step(std::nullopt).ok());
  CHECK(session.state().agent == session.scenario().move(start, optimal));
  const auto evaluation = session.evaluation();
  REQUIRE(evaluation.ok());
  CHECK((*evaluation)->expected_return == doctest::Approx(475.0));

  load(session, "paper-5x5", "tabular", learner_params(Profile::kReference, 300));
  REQUIRE(session.train(300).ok());
  const auto learned = session.action_values();
  REQUIRE(learned->has_value());
  int nonzero = 0;
  for (const auto& cell : (*learned)->values) {
    for (double q : cell) nonzero += !std::isnan(q) && q != 0.0;
  }
  CHECK(nonzero > 0);
}

TEST_CASE("the forecast overlay is the true model's for methods without an estimate") {
  Session session;
  load(session, "ace", "optimum");
  const std::vector<std::vector<double>> forecast = session.forecast(4);
  const std::vector<double> flat = forecast_risk(
      session.scenario(), exact_estimate(session.scenario()), session.state().adversaries, 4);
  const std::size_t cells = session.scenario().grid().cell_count();
  REQUIRE(forecast.size() == 4);
  for (std::size_t s = 0; s < 4; ++s) {
    CHECK(forecast[s] ==
          std::vector<double>(flat.begin() + s * cells, flat.begin() + (s + 1) * cells));
  }
  CHECK(session.planned_path().empty());
  CHECK(session.transitions().empty());
}

TEST_CASE("replication i is the game of its unit seed, as `casevac run --seed` plays it") {
  Session session;
  load(session, "paper-5x5", "optimum");
  REQUIRE(session.set_adversary(Movement::kRandom).ok());
  REQUIRE(session.reset(3).ok());
  for (int i = 0; i < 6; ++i) {
    const auto unit = session.replicate_next();
    REQUIRE(unit.ok());
    CHECK(unit->seed == derive_seed(3, "replication/" + std::to_string(i)));
  }
  const std::vector<UnitOutcome> units = session.replications();
  REQUIRE(units.size() == 6);
  // Unit 2 replayed by hand.
  const auto game =
      casevac::testing::solve_game(session.scenario(), default_rules(session.scenario()));
  OptimalMethod optimal(game.model, game.solution);
  Rng adversary = Rng::stream(units[2].seed, "adversary");
  Rng own = Rng::stream(units[2].seed, "method");
  const State end =
      play_episode(session.scenario(), default_rules(session.scenario()), optimal, adversary, own)
          .final_state;
  CHECK(units[2].reward == end.score);
  CHECK(units[2].steps == end.t);
  const UnitSummary summary = session.replication_summary();
  CHECK(summary.units == 6);
  CHECK(summary.successes == 6);  // the optimum never gets caught on the 5x5 ring
  double reward = 0;
  for (const auto& u : units) reward += *u.reward;
  CHECK(*summary.mean_reward == doctest::Approx(reward / 6));
  CHECK(*summary.mean_regret == doctest::Approx(*units[0].optimum - reward / 6));
  REQUIRE(session.reset(3).ok());
  CHECK(session.replications().empty());
}

TEST_CASE("a tabular replication is the CLI's trial of its unit seed") {
  Session session;
  load(session, "paper-5x5", "tabular", learner_params(Profile::kReference, 40));
  REQUIRE(session.replicate_next().ok());
  const auto unit = session.replicate_next();
  REQUIRE(unit.ok());
  const Scenario& scenario = session.scenario();
  const TabularConfig config = tabular_config(Profile::kReference, scenario, 40);
  const auto game = casevac::testing::solve_game(scenario, tabular_rules(scenario, config));
  const auto trial =
      run_tabular_trial(scenario, config, unit->seed, game.model, game.solution.expected_return);
  CHECK(unit->steps == trial->steps);
  CHECK(unit->success == trial->greedy->successful);
  CHECK(unit->optimum == 294.0);
  CHECK(session.epochs_done() == 0);  // the session's own trial is untouched
}

TEST_CASE("the adversary override follows the validator") {
  Session session;
  load(session, "ace", "optimum");
  const auto refused = session.set_adversary(Movement::kClockwise);
  REQUIRE_FALSE(refused.ok());
  CHECK(refused.error().message.find("clockwise needs a territory that is a simple loop") !=
        std::string::npos);
  CHECK_FALSE(session.adversary_override().has_value());
  load(session, "paper-5x5", "optimum");
  REQUIRE(session.set_adversary(Movement::kCounterclockwise).ok());
  CHECK(session.scenario().patrol(0).movement() == Movement::kCounterclockwise);
  CHECK(session.loaded_scenario().patrol(0).movement() == Movement::kClockwise);
  CHECK(session.optimum()->expected_return == 294.0);
  REQUIRE(session.set_adversary(std::nullopt).ok());
  CHECK(session.scenario().patrol(0).movement() == Movement::kClockwise);
}

TEST_CASE("the online planner in a session: its game, plan, estimate and forecast") {
  Session session;
  MethodParams params;
  params.observations = 8;
  load(session, "paper-5x5", "online", params);
  REQUIRE(session.reset(3).ok());
  const std::vector<TransitionView> views = session.transitions();
  REQUIRE(views.size() == 1);
  CHECK(views[0].observations == 8);
  CHECK(views[0].estimated == views[0].truth);  // 8 clockwise moves visit every ring cell once
  REQUIRE(session.step(std::nullopt).ok());
  const std::vector<PlannedStep> path = session.planned_path();
  REQUIRE(path.size() == 5);  // leg by leg (O2): the plan ends on the reward at t = 4
  CHECK(path.front().t == 0);
  const Grid& grid = session.scenario().grid();
  CHECK(path.front().cell == grid.cell(session.scenario().start()));
  CHECK(path[1].cell == grid.cell(session.state().agent));
  CHECK(path.back().cell == grid.cell(session.scenario().reward_cell(0)));
  const std::vector<double> truth = forecast_risk(
      session.scenario(), exact_estimate(session.scenario()), session.state().adversaries, 3);
  CHECK(session.forecast(3).back() ==
        std::vector<double>(truth.end() - grid.cell_count(), truth.end()));
  while (session.state().status == Status::kOngoing) REQUIRE(session.step(std::nullopt).ok());
  CHECK(session.state().score == 294);
}

TEST_CASE("a planner without a plan ends the shown game as its unit does") {
  // The reference horizon T = n^2 = 9 runs out before the third reward's leg reaches the exit.
  const std::string text = R"({"name": "short horizon", "size": 3, "start": [1, 0],
      "exits": [[0, 0]], "rewards": [{"cell": [2, 2]}, {"cell": [2, 0]}, {"cell": [0, 2]}],
      "adversaries": []})";
  Session session;
  REQUIRE(session.load(text).ok());
  REQUIRE(session.set_method("online", {}).ok());
  while (session.snapshot().status == "ongoing") REQUIRE(session.step(std::nullopt).ok());
  const Snapshot end = session.snapshot();
  CHECK(end.status == "infeasible");
  CHECK(end.message.find("no plan reaches the destination") != std::string::npos);
  CHECK(session.step(std::nullopt).error().message ==
        "the game is over (infeasible): reset to play again");
  const auto unit = session.replicate_next();
  REQUIRE(unit.ok());
  CHECK(unit->ending == Ending::kInfeasible);
  CHECK(unit->steps == end.t);
  session.new_game();
  CHECK(session.snapshot().status == "ongoing");
}

TEST_CASE("an online replication in a session is the CLI's game of its unit seed") {
  Session session;
  MethodParams params;
  params.observations = 10;
  const Scenario scenario = casevac::testing::load_scenario("paper-5x5", Movement::kRandom);
  REQUIRE(session.load(scenario_to_json(scenario.spec())).ok());
  REQUIRE(session.set_method("online", params).ok());
  const auto unit = session.replicate_next();
  REQUIRE(unit.ok());
  OnlineConfig config = online_config(Profile::kReference, scenario);
  config.observations = 10;
  const auto game = run_online_replication(scenario, config, std::nullopt, unit->seed);
  REQUIRE(game.ok());
  CHECK(unit->reward == game->total_reward);
  CHECK(unit->steps == game->steps);
  CHECK(unit->ending == game->outcome);
}

TEST_CASE("DQN training in a session is the CLI's replication, game for game") {
  for (const Profile profile : {Profile::kReference, Profile::kPaper}) {
    const Scenario scenario = casevac::testing::load_scenario("paper-5x5");
    DqnConfig config = dqn_config(profile, scenario);
    config.epochs = 12;
    std::vector<State> ends;
    const auto replication = run_dqn_replication(
        scenario, config, 21, [&](int, const State&, const State& end) { ends.push_back(end); });
    REQUIRE(replication.ok());

    Session session;
    load(session, "paper-5x5", "dqn", learner_params(profile, 12));
    REQUIRE(session.reset(21).ok());
    std::vector<TrainingEpisode> episodes;
    while (session.epochs_done() < session.epochs()) {
      const auto slice = session.train(5);
      REQUIRE(slice.ok());
      episodes.insert(episodes.end(), slice->episodes.begin(), slice->episodes.end());
    }
    REQUIRE(episodes.size() == ends.size());
    for (std::size_t i = 0; i < episodes.size(); ++i) {
      CHECK(episodes[i].epoch == static_cast<int>(i));
      CHECK(episodes[i].steps == ends[i].t);
      CHECK(episodes[i].score == ends[i].score);
      CHECK(episodes[i].status == ends[i].status);
    }
    // A replication that stopped at its first win is a trial of that many epochs.
    CHECK(session.epochs() == replication->epochs);
    CHECK(session.train(3)->episodes.empty());
  }
}

TEST_CASE("DQN overlays: the reference network chooses only right or down (D1)") {
  Session reference;
  load(reference, "paper-5x5", "dqn", learner_params(Profile::kReference, 1000));
  const auto values = reference.action_values();
  REQUIRE(values.ok());
  REQUIRE(values->has_value());
  for (int a : (*values)->greedy) {
    CHECK((a == static_cast<int>(Action::kRight) || a == static_cast<int>(Action::kDown)));
  }
  CHECK(std::isnan((*values)->values[0][static_cast<int>(Action::kUp)]));  // illegal at (0, 0)
  // The frozen set makes it choose an illegal move at the right border: no stationary policy.
  const auto frozen = reference.evaluation();
  REQUIRE(frozen.ok());
  CHECK_FALSE(frozen->has_value());

  Session paper;
  load(paper, "paper-5x5", "dqn", learner_params(Profile::kPaper, 1000));
  const auto legal = paper.evaluation();  // over the legal moves: a policy of the exact model
  REQUIRE(legal.ok());
  REQUIRE(legal->has_value());
  CHECK((*legal)->success_probability >= 0);
  REQUIRE(paper.step(std::nullopt).ok());
}

TEST_CASE("a DQN replication in a session is the CLI's replication of its unit seed") {
  const int epochs = casevac::testing::sized(1000, 200);
  Session session;
  load(session, "paper-5x5", "dqn", learner_params(Profile::kReference, epochs));
  const auto unit = session.replicate_next();
  REQUIRE(unit.ok());
  const Scenario scenario = casevac::testing::load_scenario("paper-5x5");
  DqnConfig config = dqn_reference_config(scenario);
  config.epochs = epochs;
  const auto cli = run_dqn_replication(scenario, config, session.replication_seed(0));
  REQUIRE(cli.ok());
  CHECK(unit->seed == session.replication_seed(0));
  CHECK(unit->success == cli->success);
  CHECK(unit->reward == cli->best_total_reward);
  CHECK(unit->steps == cli->steps);
  CHECK(unit->optimum == 294);
}

TEST_CASE("an improved DQN unit is scored by its greedy network's exact value on the game") {
  const int epochs = casevac::testing::sized(150, 30);
  Session session;
  load(session, "paper-5x5", "dqn", learner_params(Profile::kImproved, epochs));
  const auto unit = session.replicate_next();
  REQUIRE(unit.ok());
  const Scenario scenario = casevac::testing::load_scenario("paper-5x5");
  DqnConfig config = dqn_improved_config(scenario);
  config.epochs = epochs;
  const auto cli = run_dqn_replication(scenario, config, session.replication_seed(0));
  REQUIRE(cli.ok());
  CHECK(cli->epochs == epochs);  // every game played: no stop at the first win
  const ExactModel model = *ExactModel::build(scenario, default_rules(scenario));
  DqnPolicy player(scenario, config, cli->network);
  const PolicyEvaluation e = *evaluate_policy(model, *player.stationary_policy(model));
  CHECK(unit->success == (e.success_probability >= 0.99));
  CHECK(unit->reward ==
        (std::isfinite(e.expected_return) ? std::optional(e.expected_return) : std::nullopt));
  CHECK_FALSE(unit->ending.has_value());  // scored by its policy
  CHECK(unit->optimum == 294);
  CHECK(unit->record.find("\"greedy_policy\":{\"evaluation\":") != std::string::npos);
  CHECK(unit->report.find("\"exact_optimum\":294.0") != std::string::npos);
  CHECK(unit->report.find("\"observation\":\"planes\"") != std::string::npos);
  // The reference profile's unit is scored by its training games, as before.
  Session reference;
  load(reference, "paper-5x5", "dqn", learner_params(Profile::kReference, 1000));
  const auto reference_unit = reference.replicate_next();
  REQUIRE(reference_unit.ok());
  CHECK(reference_unit->record.find("greedy_policy") == std::string::npos);
  CHECK(reference_unit->report.find("observation") == std::string::npos);
}

TEST_CASE("beyond the exact limit an improved DQN unit is scored by its greedy game") {
  // Four random patrols on the 5x5 ring: 4096 joint positions make the exact model (about 450
  // MB) larger than the limit, which two DQN trainings (replay memories of 100,000) fit.
  const Scenario scenario = casevac::testing::scenario_from(R"({
    "name": "crowded", "size": 5, "start": [0, 0], "exits": [[4, 4]], "rewards": [{"cell": [2, 2]}],
    "adversaries": [
      {"start": [1, 1], "territory": {"ring": {"center": [2, 2]}}, "movement": "random"},
      {"start": [1, 3], "territory": {"ring": {"center": [2, 2]}}, "movement": "random"},
      {"start": [3, 1], "territory": {"ring": {"center": [2, 2]}}, "movement": "random"},
      {"start": [3, 3], "territory": {"ring": {"center": [2, 2]}}, "movement": "random"}]})");
  ExactOptions limit;
  limit.max_bytes = 200 << 20;
  REQUIRE(exact_size(scenario, default_rules(scenario)).bytes > limit.max_bytes);
  REQUIRE(dqn_cost(scenario, dqn_improved_config(scenario)).bytes < limit.max_bytes / 2);
  ExactOptimum optimum(scenario, default_rules(scenario), limit);
  const MethodParams params = learner_params(Profile::kImproved, 40);
  auto method = make_method(**find_method("dqn"), {scenario, params, 1, optimum});
  REQUIRE(method.ok());
  const auto unit = (*method)->run_unit(5, {});
  REQUIRE(unit.ok());
  DqnConfig config = dqn_improved_config(scenario);
  config.epochs = 40;
  const auto cli = run_dqn_replication(scenario, config, 5);
  REQUIRE(cli.ok());
  const State greedy = play_dqn_greedy(scenario, config, cli->network, 5);
  CHECK(unit->ending == ending_of(greedy.status));
  CHECK(unit->success == (greedy.status == Status::kSuccess));
  CHECK(unit->reward == greedy.score);
  CHECK(!unit->optimum);
  CHECK(!unit->policy);
  CHECK(unit->record.find("\"scored_by\":\"greedy_game\"") != std::string::npos);
  CHECK(unit->record.find("more than the limit") != std::string::npos);
}

TEST_CASE("methods that cannot play a game refuse it before they allocate, naming the limit") {
  const Scenario e64 = casevac::testing::load_scenario("evac-64");
  ExactOptions cli;  // the command line's 11.8 GiB on the build machine
  cli.max_bytes = uint64_t{12} << 30;
  ExactOptimum optimum(e64, default_rules(e64), cli);
  for (Profile p : {Profile::kReference, Profile::kPaper, Profile::kImproved}) {
    MethodParams params;
    params.profile = p;
    for (const char* name : {"tabular", "dqn"}) {
      const auto refused = make_method(**find_method(name), {e64, params, 1, optimum});
      REQUIRE_FALSE(refused.ok());
      CHECK(refused.error().code == ErrorCode::kLimitExceeded);
      CHECK(refused.error().message.find("the limit of") != std::string::npos);
    }
    const auto planner = make_method(**find_method("online"), {e64, params, 1, optimum});
    CHECK(planner.ok() == (p == Profile::kImproved));
  }
  // The improved DQN's memory on the page (1 GiB): its replay memory of 100,000 transitions of
  // 4,326 inputs does not fit, where the command line refuses its training's multiply-adds.
  const DqnConfig improved = dqn_improved_config(e64);
  CHECK(check_dqn_cost(e64, improved, uint64_t{1} << 29)
            .error()
            .message.find("GiB, more than the limit of 512.0 MiB") != std::string::npos);
  CHECK(check_dqn_cost(e64, improved, cli.max_bytes).error().message.find("multiply-adds") !=
        std::string::npos);
  const Scenario five = casevac::testing::load_scenario("paper-5x5");
  CHECK(check_dqn_cost(five, dqn_improved_config(five), cli.max_bytes).ok());
  // The reference and paper planners' first step, against the states bound and against memory.
  const OnlineConfig paper = paper_online_config(five);
  CHECK(check_online_scenario(five, paper).ok());
  const auto small = check_online_scenario(five, paper, 1000);
  REQUIRE_FALSE(small.ok());
  CHECK(small.error().message.find("more than the limit of 1000 bytes") != std::string::npos);
  // A territory of 4,000 cells: its dense transition estimate alone is 768 MB.
  std::string cells;
  for (int c = 0; c < 4000; ++c) {
    cells += std::string(c ? "," : "") + "[" + std::to_string(c / 100 + 10) + "," +
             std::to_string(c % 100) + "]";
  }
  const Scenario vast = casevac::testing::scenario_from(
      R"({"name": "vast", "size": 100, "start": [0, 0], "exits": [[99, 99]], "rewards": [],
          "adversaries": [{"start": [10, 0], "territory": {"cells": [)" +
      cells + R"(]}, "movement": "random"}]})");
  const auto matrices =
      check_online_scenario(vast, improved_online_config(vast), uint64_t{1} << 29);
  REQUIRE_FALSE(matrices.ok());
  CHECK(matrices.error().message.find(
            "online: the transition estimate of 'vast' takes 732.4 MiB") == 0);
}

TEST_CASE("beyond the exact limit a tabular unit is scored by its greedy game") {
  const Scenario scenario = casevac::testing::load_scenario("paper-5x5");
  ExactOptions small;  // the exact model just does not fit; the two Q tables (400 rows) do
  small.max_bytes = exact_size(scenario, default_rules(scenario)).bytes - 1;
  REQUIRE(small.max_bytes > 2 * 400 * 48);
  ExactOptimum optimum(scenario, default_rules(scenario), small);
  MethodParams params;
  params.profile = Profile::kImproved;  // its own 5,000 epochs learn the clockwise game
  auto method = make_method(**find_method("tabular"), {scenario, params, 1, optimum});
  REQUIRE(method.ok());
  const auto unit = (*method)->run_unit(3, {});
  REQUIRE(unit.ok());
  CHECK(unit->ending == Ending::kSuccess);
  CHECK(unit->success);
  CHECK(unit->reward == 294);  // the optimum's route, played once
  CHECK(!unit->optimum);
  CHECK(!unit->policy);
  const nlohmann::json report = nlohmann::json::parse(unit->report);
  CHECK(report["greedy_game"] ==
        nlohmann::json{{"outcome", "success"}, {"reward", 294}, {"steps", 8}});
  CHECK(report["unscored"].get<std::string>().find("more than the limit") != std::string::npos);
  CHECK(report["trial"]["greedy"].is_null());
}

TEST_CASE("a saved DQN network loads into another session and plays the same game") {
  Session trained;
  load(trained, "paper-5x5", "dqn", learner_params(Profile::kPaper, 15));
  REQUIRE(trained.train(15).ok());
  const auto json = trained.network_json();
  REQUIRE(json.ok());
  Session replay;
  load(replay, "paper-5x5", "dqn", learner_params(Profile::kPaper, 1000));
  REQUIRE(replay.load_network(*json).ok());
  CHECK(replay.epochs() == replay.epochs_done());  // training is over
  CHECK(replay.train(1)->episodes.empty());
  CHECK(*replay.network_json() == *json);
  trained.new_game();
  while (trained.state().status == Status::kOngoing) {
    REQUIRE(trained.step(std::nullopt).ok());
    REQUIRE(replay.step(std::nullopt).ok());
    CHECK(trained.state() == replay.state());
  }
  CHECK(replay.state().status != Status::kOngoing);

  // Refusals name the problem and change nothing.
  Session nine;
  load(nine, "paper-9x9", "dqn");
  const auto nine_json = nine.network_json();
  REQUIRE(nine_json.ok());
  CHECK(replay.load_network(*nine_json).error().message ==
        "network: has 81 inputs and 4 outputs; this scenario and profile need 25 and 4");
  CHECK_FALSE(replay.load_network("{\"format\": 1}").ok());
  CHECK(*replay.network_json() == *json);
  Session tabular;
  load(tabular, "paper-5x5", "tabular");
  CHECK(tabular.load_network(*json).error().message == "network: only the DQN has a network");
  CHECK(tabular.network_json().error().message == "network: only the DQN has a network");
}

TEST_CASE("share links: the core reads the page's hash and checks every field") {
  const std::vector<std::string> names{"paper-5x5", "paper-9x9", "ace"};
  const auto run = parse_share_hash(
      "#scenario=paper-5x5&method=tabular&profile=paper&adversary=random&epochs=300"
      "&seed=18446744073709551615&trained=250&t=12",
      names);
  REQUIRE(run.ok());
  REQUIRE(run->has_value());
  const SharedRun& r = **run;
  CHECK(r.run.scenario == "paper-5x5");
  CHECK(r.run.method == "tabular");
  CHECK(r.run.params.profile == Profile::kPaper);
  CHECK(r.run.adversary == "random");
  CHECK(r.run.params.epochs == 300);
  CHECK(r.run.seed == 18446744073709551615ULL);
  CHECK(r.trained == 250);
  CHECK(r.t == 12);
  CHECK(parse_share_hash("", names).ok());
  CHECK_FALSE(parse_share_hash("#", names)->has_value());
  std::string long_link = "#scenario=ace&method=optimum&x=";
  long_link.append(kMaxInputBytes, 'x');
  CHECK(parse_share_hash(long_link, names).error().message ==
        "link: 16777247 bytes, longer than the limit of 16 MiB");
  // A parameter the link leaves out is the profile's own, as on the command line.
  const auto own = parse_share_hash("scenario=paper-5x5&method=online&profile=improved", names);
  REQUIRE((own.ok() && own->has_value()));
  CHECK_FALSE((*own)->run.params.phi.has_value());
  CHECK_FALSE((*own)->run.params.observations.has_value());
  // A manual game's moves; a custom scenario in base64url
  // (this one: {"name":"c","size":2,"start":[0,0],"exits":[[1,1]],"rewards":[],"adversaries":[]}).
  const auto manual = parse_share_hash("scenario=ace&method=manual&moves=DDRRUL", names);
  REQUIRE((manual.ok() && manual->has_value()));
  CHECK((*manual)->moves == std::vector<int>{2, 2, 1, 1, 0, 3});
  CHECK((*manual)->run.params.profile == Profile::kReference);
  const auto custom = parse_share_hash(
      "scenario=custom&method=optimum&custom="
      "eyJuYW1lIjoiYyIsInNpemUiOjIsInN0YXJ0IjpbMCwwXSwiZXhpdHMiOltbMSwxXV0"
      "sInJld2FyZHMiOltdLCJhZHZlcnNhcmllcyI6W119",
      names);
  REQUIRE(custom.ok());
  CHECK((*custom)->custom_json ==
        R"({"name":"c","size":2,"start":[0,0],"exits":[[1,1]],"rewards":[],"adversaries":[]})");
  const std::pair<const char*, const char*> refused[] = {
      {"scenario=mars&method=tabular",
       "scenario: unknown scenario 'mars' (available: paper-5x5, paper-9x9, ace, custom)"},
      {"scenario=paper-5x5&method=sarsa", "method: unknown method 'sarsa' (available: "},
      {"scenario=paper-5x5&method=tabular&seed=abc",
       "seed: must be an integer 0..18446744073709551615 (got 'abc')"},
      {"scenario=paper-5x5&method=tabular&epochs=1e300",
       "epochs: must be an integer (got '1e300')"},
      {"scenario=paper-5x5&method=tabular&epochs=0", "epochs: must be 1..10000000 (got 0)"},
      {"scenario=paper-5x5&method=online&observations=-1",
       "observations: must be 0..1000000 (got -1)"},
      {"scenario=paper-5x5&method=online&phi=inf", "phi: must be a number (got 'inf')"},
      {"scenario=paper-5x5&method=online&phi=-1", "phi: must be a finite number >= 0"},
      {"scenario=paper-5x5&method=tabular&phi=1",
       "phi: applies to method online only, not to method tabular"},
      {"scenario=paper-5x5&method=optimum&profile=best", "profile: method optimum has no profiles"},
      {"scenario=paper-5x5&method=tabular&profile=best", "profile: unknown profile 'best'"},
      {"scenario=paper-5x5&method=tabular&adversary=sideways",
       "adversary: unknown movement 'sideways'"},
      {"scenario=paper-5x5&method=tabular&seed=1&seed=2", "link: field 'seed' given twice"},
      {"scenario=paper-5x5&method=tabular&colour=red", "link: unknown field 'colour'"},
      {"scenario=paper-5x5&method=manual&moves=UXD", "moves: letters U, R, D and L only (got 'X')"},
      {"scenario=paper-5x5&method=manual&moves=UD&t=3",
       "t: a link holds the game's length or its moves, not both"},
      {"scenario=paper-5x5&method=tabular&trained=yes",
       "trained: must be an integer 0..10000000 (got 'yes')"},
      {"scenario=paper-5x5&method=tabular&trained=-1",
       "trained: must be an integer 0..10000000 (got '-1')"},
      {"garbage", "link: unknown field 'garbage'"},
      {"=", "link: unknown field ''"},
      {"scenario=paper-5x5&method=tabular&seed=%zz",
       "link: a '%' that is not followed by two hex digits"},
      {"scenario=custom&method=optimum", "custom: missing (the link's scenario is custom)"},
      {"scenario=custom&method=optimum&custom=e30", "custom scenario: name: missing field"},
      {"scenario=custom&method=optimum&custom=!!", "custom: not base64url text (got '!')"},
      {"method=optimum", "scenario: missing from the link"},
      {"scenario=ace", "method: missing"},
  };
  for (const auto& link : refused) {  // (clang 14 cannot capture a structured binding)
    const char* hash = link.first;
    const char* message = link.second;
    CAPTURE(hash);
    const auto result = parse_share_hash(hash, names);
    REQUIRE_FALSE(result.ok());
    CHECK(result.error().message.find(message) == 0);
  }
}

TEST_CASE("share links: the core writes the hash it reads back, the custom scenario compact") {
  const std::vector<std::string> names{"paper-5x5"};
  SharedRun shared;
  shared.run = parse_run_fields({{"scenario", "paper-5x5"},
                                 {"method", "online"},
                                 {"profile", "improved"},
                                 {"adversary", "random"},
                                 {"observations", "25"},
                                 {"phi", "0.5"},
                                 {"seed", "7"}})
                   .value();
  shared.t = 9;
  const std::string hash = share_hash(shared);
  CHECK(hash ==
        "#scenario=paper-5x5&adversary=random&method=online&profile=improved"
        "&observations=25&phi=0.5&seed=7&t=9");
  const auto back = parse_share_hash(hash, names);
  REQUIRE((back.ok() && back->has_value()));
  CHECK(run_fields((*back)->run) == run_fields(shared.run));
  CHECK((*back)->t == 9);
  // A custom scenario goes compact, whatever its layout; text that needs it is form-encoded.
  shared.run.scenario = "custom";
  shared.custom_json =
      "{\n  \"name\": \"a b&c\",\n  \"size\": 2, \"start\": [0, 0],\n"
      "  \"exits\": [[1, 1]], \"rewards\": [], \"adversaries\": []\n}";
  shared.run.params = MethodParams();
  shared.moves = {0, 1, 2, 3};
  const auto custom = parse_share_hash(share_hash(shared), names);
  REQUIRE((custom.ok() && custom->has_value()));
  CHECK((*custom)->custom_json ==
        R"({"adversaries":[],"exits":[[1,1]],"name":"a b&c","rewards":[],"size":2,"start":[0,0]})");
  CHECK((*custom)->moves == shared.moves);
  // The epochs trained (a training cancelled part way) go into the link and come back.
  shared.moves.clear();
  shared.trained = 1234;
  const std::string trained = share_hash(shared);
  CHECK(trained.find("&trained=1234") != std::string::npos);
  CHECK((*parse_share_hash(trained, names))->trained == 1234);
  // A shipped scenario edited into a custom one (the editor lists every cell of a territory)
  // keeps its rings as rings: evac-16 without its description in 550 characters, where the same
  // JSON with every cell listed (and without spaces) takes 953 in base64.
  const Scenario evac16 = parse_scenario(scenario_text("evac-16")).value();
  ScenarioSpec edited = evac16.spec();
  edited.description.clear();
  shared.custom_json = scenario_to_json(edited);
  const std::string evac = share_hash(shared);
  CAPTURE(evac);
  const std::size_t listed = nlohmann::json::parse(shared.custom_json).dump().size() * 4 / 3;
  const std::size_t from = evac.find("custom=") + 7;
  const std::size_t field = evac.find('&', from) - from;
  CHECK(field < 600);
  CHECK(field * 5 < listed * 3);
  const auto evac_back = parse_share_hash(evac, names);
  REQUIRE((evac_back.ok() && evac_back->has_value()));
  CHECK(game_state_count(parse_scenario((*evac_back)->custom_json).value()) == 1'572'864);
}
