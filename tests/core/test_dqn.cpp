// Deep Q-learning (spec section 4): the profiles' switches, the observation, the frozen action
// set, the epoch protocol, replications, learning, and native / WebAssembly agreement.
#include <cmath>
#include <iomanip>
#include <limits>
#include <thread>

#include "casevac/learn/dqn.h"
#include "support.h"

using namespace casevac;
using casevac::testing::load_scenario;

namespace {

constexpr uint8_t kRightDown =
    (1 << static_cast<int>(Action::kRight)) | (1 << static_cast<int>(Action::kDown));

bool legal(const Scenario& s, const State& state, Action a) {
  return (legal_action_mask(s, state) >> static_cast<int>(a)) & 1;
}

// Plays `steps` steps of `agent` (every move random, as the golden tests configure it) with
// adversary stream 2026, restarting each finished epoch as the trainer does.
void play_golden_steps(const Scenario& s, const DqnConfig& config, DqnAgent& agent, int steps) {
  Rng adversary = Rng::stream(2026, "adversary");
  Rng unused(0);
  State state = initial_state(s);
  for (int t = 0; t < steps; ++t) {
    state = play_step(s, config.rules, state, agent, adversary, unused).result.next;
    if (state.status != Status::kOngoing) state = dqn_epoch_start(s, config, state);
  }
}

// Plays `games` epochs of `agent` with the config's epoch protocol, calling on_step after each
// step with the state before it and the executed action.
template <class OnStep>
void play_epochs(const Scenario& s, DqnAgent& agent, int games, uint64_t seed, OnStep on_step) {
  Rng adversary = Rng::stream(seed, "adversary");
  Rng unused = Rng::stream(seed, "method");
  State start = initial_state(s);
  for (int g = 0; g < games; ++g) {
    const State end = play_episode_from(s, agent.config().rules, start, agent, adversary, unused,
                                        [&](const State& before, Action a, const StepResult&) {
                                          on_step(before, a);
                                        })
                          .final_state;
    start = dqn_epoch_start(s, agent.config(), end);
  }
}

}  // namespace

TEST_CASE("the reference and paper profiles: Keras's network, Zafrany's training, sized by n") {
  const Scenario five = load_scenario("paper-5x5");
  const Scenario nine = load_scenario("paper-9x9");
  for (Profile profile : {Profile::kReference, Profile::kPaper}) {
    const DqnConfig c5 = dqn_config(profile, five);
    const DqnConfig c9 = dqn_config(profile, nine);
    CHECK(c5.hidden_layers == 2);
    CHECK(c5.hidden_width == 25);
    CHECK(c9.hidden_width == 81);
    CHECK(c5.fit_epochs == 5);
    CHECK(c9.fit_epochs == 9);
    CHECK(c5.leaky_alpha == 0.24f);
    CHECK(c5.adam.learning_rate == 1e-3);
    CHECK(c5.adam.epsilon == 1e-7);
    CHECK(c5.memory_capacity == 500);
    CHECK(c5.data_size == 100);
    CHECK(c5.batch_size == 16);
    CHECK(c5.discount == 0.97);
    CHECK(c5.epochs == 1000);
    CHECK(c5.stop_at_first_win);
    CHECK(c5.rules.lose_below_score == -100);
    CHECK(check_dqn_config(five, c5).ok());
    CHECK(check_dqn_config(nine, c9).ok());
  }
  const DqnConfig reference = dqn_reference_config(five);
  const DqnConfig paper = dqn_paper_config(five);
  CHECK(reference.action_set == ActionSet::kFrozenAtStart);  // D1
  CHECK(paper.action_set == ActionSet::kLegal);
  CHECK(reference.exploration == Exploration::kWinDecay);  // D2
  CHECK(paper.exploration == Exploration::kConstant);
  CHECK(paper.epsilon == 0.2);
  CHECK(reference.carry_over_adversaries);  // D3
  CHECK_FALSE(paper.carry_over_adversaries);
  CHECK(reference.draw_collected_rewards);  // D4
  CHECK_FALSE(paper.draw_collected_rewards);
  CHECK_FALSE(reference.capture_fails_replication);  // D6
  CHECK(paper.capture_fails_replication);
  CHECK(reference.bootstrap_over_all_actions);
  CHECK_FALSE(paper.bootstrap_over_all_actions);
}

TEST_CASE("D5: the random-adversary files end an early exit as a loss paying the exit reward") {
  const Scenario cw = load_scenario("paper-5x5");
  const Scenario random = load_scenario("paper-5x5", Movement::kRandom);
  CHECK(dqn_reference_config(cw).rules.early_exit == EarlyExit::kContinue);
  CHECK(dqn_reference_config(random).rules.early_exit == EarlyExit::kEndAsLoss);
  CHECK(dqn_reference_config(random).rules.early_exit_pays_exit);
  CHECK(dqn_paper_config(random).rules.early_exit == EarlyExit::kContinue);
  // Through the game: the UAV reaches (4, 4) with the reward left.
  const DqnConfig config = dqn_reference_config(random);
  State state = initial_state(random);
  state.agent = static_cast<int16_t>(random.grid().index({3, 4}));
  Rng rng(1);
  const StepResult result = step(random, config.rules, state, Action::kDown, rng);
  CHECK(result.reward == 100);
  CHECK(result.next.status == Status::kFailed);
  CHECK(result.terminated);
}

TEST_CASE("check_dqn_config names the bad field") {
  const Scenario s = load_scenario("paper-5x5");
  auto message = [&](auto change) {
    DqnConfig config = dqn_reference_config(s);
    change(config);
    const auto checked = check_dqn_config(s, config);
    REQUIRE_FALSE(checked.ok());
    REQUIRE(!run_dqn_replication(s, config, 1).ok());
    return checked.error().message;
  };
  CHECK(message([](DqnConfig& c) { c.epochs = 0; }) == "dqn.epochs: must be at least 1");
  CHECK(message([](DqnConfig& c) { c.epsilon = 1.5; }) == "dqn.epsilon: must be in [0, 1]");
  CHECK(message([](DqnConfig& c) { c.leaky_alpha = 1; }) == "dqn.leaky_alpha: must be in [0, 1)");
  CHECK(message([](DqnConfig& c) { c.batch_size = 0; }) == "dqn.batch_size: must be at least 1");
  CHECK(message([](DqnConfig& c) { c.hidden_width = 0; }).rfind("dqn.hidden_width", 0) == 0);
  CHECK(message([](DqnConfig& c) { c.rules.step_cap = 0; }).rfind("rules.step_cap", 0) == 0);
  CHECK(message([](DqnConfig& c) { c.double_dqn = true; }) ==
        "dqn.double_dqn: needs a target network (target_sync_steps > 0)");
  CHECK(message([](DqnConfig& c) { c.value_scale = 0; }) ==
        "dqn.value_scale: must be a positive number");
  CHECK(message([](DqnConfig& c) { c.epsilon_anneal_steps = -1; }) ==
        "dqn.epsilon_anneal_steps: must be >= 0");
  CHECK(message([](DqnConfig& c) { c.unit_score = UnitScore::kGreedyPolicy; }) ==
        "dqn.unit_score: a greedy policy is scored only over the legal actions");
}

TEST_CASE("epsilon: 0.8 with no win (D2), Zafrany's decay to 0.08; the paper's constant 0.2") {
  const Scenario s = load_scenario("paper-5x5");
  const DqnConfig reference = dqn_reference_config(s);
  CHECK(dqn_epsilon(reference, 0, 0) == doctest::Approx(0.8));
  CHECK(dqn_epsilon(reference, 0, 5000) == doctest::Approx(0.8));  // steps do not count
  CHECK(dqn_epsilon(reference, 1, 0) == doctest::Approx(0.08 + 0.72 / 1.1));
  CHECK(dqn_epsilon(reference, 9, 0) == doctest::Approx(0.08 + 0.72 / 1.3));
  CHECK(dqn_epsilon(reference, 10, 0) == doctest::Approx(0.08));
  CHECK(dqn_epsilon(dqn_paper_config(s), 0, 0) == 0.2);
  CHECK(dqn_epsilon(dqn_paper_config(s), 50, 100) == 0.2);
}

TEST_CASE("the observation: 1.0 cells, 0.65 on rewards, 0.55 on the UAV (spec 4.1, D4)") {
  const Scenario s = load_scenario("paper-9x9");
  const DqnConfig reference = dqn_reference_config(s);
  const DqnConfig paper = dqn_paper_config(s);
  Eigen::VectorXf seen(81);
  State state = initial_state(s);
  encode_observation(s, reference, state, seen);
  CHECK(seen[0] == 0.55f);
  CHECK(seen[1 * 9 + 7] == 0.65f);
  CHECK(seen[7 * 9 + 1] == 0.65f);
  CHECK(seen[0 * 9 + 6] == 1.0f);  // the adversary is not drawn
  CHECK((seen.array() == 1.0f).count() == 78);

  state.agent = static_cast<int16_t>(s.grid().index({1, 7}));  // on the first reward, collected
  state.collected = 1;
  encode_observation(s, reference, state, seen);
  CHECK(seen[1 * 9 + 7] == 0.55f);
  state.agent = 40;
  encode_observation(s, reference, state, seen);
  CHECK(seen[1 * 9 + 7] == 0.65f);  // reference: stays drawn
  encode_observation(s, paper, state, seen);
  CHECK(seen[1 * 9 + 7] == 1.0f);  // paper: only the remaining rewards
  CHECK(seen[7 * 9 + 1] == 0.65f);
  CHECK(seen[40] == 0.55f);
}

TEST_CASE("the reference action set is frozen at {right, down}; illegal choices move at random") {
  const Scenario s = load_scenario("paper-5x5");
  const DqnConfig config = dqn_reference_config(s);
  DqnAgent agent(s, config, 3);
  int steps = 0;
  int substitutions = 0;
  uint8_t executed_kinds = 0;
  bool chosen_frozen = true;
  bool executed_legal = true;
  bool legal_choices_kept = true;
  play_epochs(s, agent, 6, 3, [&](const State& before, Action executed) {
    ++steps;
    const Action chosen = agent.chosen_action();
    chosen_frozen = chosen_frozen && ((kRightDown >> static_cast<int>(chosen)) & 1);
    executed_legal = executed_legal && legal(s, before, executed);
    if (legal(s, before, chosen)) {
      legal_choices_kept = legal_choices_kept && executed == chosen;
    } else {
      ++substitutions;
    }
    executed_kinds |= static_cast<uint8_t>(1 << static_cast<int>(executed));
  });
  CHECK(steps > 50);
  CHECK(chosen_frozen);
  CHECK(executed_legal);
  CHECK(legal_choices_kept);
  CHECK(substitutions > 0);
  CHECK(executed_kinds == 0b1111);  // up and left happen, as substitutes only
  bool stored_frozen = true;        // the memory holds the chosen actions (D1)
  for (int i = 0; i < agent.memory().size(); ++i) {
    stored_frozen = stored_frozen && ((kRightDown >> agent.memory().action(i)) & 1);
  }
  CHECK(stored_frozen);
}

TEST_CASE("the paper profile chooses among the true legal actions") {
  const Scenario s = load_scenario("paper-5x5");
  DqnConfig config = dqn_paper_config(s);
  config.exploration = Exploration::kConstant;
  config.epsilon = 1;  // every move random: all four must appear, never an illegal one
  DqnAgent agent(s, config, 4);
  uint8_t chosen_kinds = 0;
  bool always_legal = true;
  play_epochs(s, agent, 2, 4, [&](const State& before, Action executed) {
    chosen_kinds |= static_cast<uint8_t>(1 << static_cast<int>(agent.chosen_action()));
    always_legal = always_legal && executed == agent.chosen_action() && legal(s, before, executed);
  });
  CHECK(chosen_kinds == 0b1111);
  CHECK(always_legal);
}

TEST_CASE("D3: adversaries carry over between epochs in the reference; reset in the paper") {
  const Scenario s = load_scenario("paper-5x5", Movement::kRandom);
  for (Profile profile : {Profile::kReference, Profile::kPaper}) {
    DqnConfig config = dqn_config(profile, s);
    config.epochs = 4;
    config.stop_at_first_win = false;
    config.capture_fails_replication = false;
    std::vector<State> starts;
    std::vector<State> ends;
    const auto played = run_dqn_replication(s, config, 5, [&](int, const State& a, const State& b) {
      starts.push_back(a);
      ends.push_back(b);
    });
    REQUIRE(played.ok());
    REQUIRE(starts.size() == 4);
    CHECK(starts[0] == initial_state(s));
    bool moved = false;
    for (size_t e = 1; e < starts.size(); ++e) {
      State expected = initial_state(s);
      if (profile == Profile::kReference) expected.adversaries = ends[e - 1].adversaries;
      CHECK(starts[e] == expected);
      moved = moved || ends[e - 1].adversaries != initial_state(s).adversaries;
    }
    CHECK(moved);  // the carry-over was exercised
  }
}

TEST_CASE("reference 5x5 replications win in a few epochs, near the optimum (spec 4.9)") {
  const Scenario s = load_scenario("paper-5x5");
  const DqnConfig config = dqn_reference_config(s);
  for (uint64_t seed = 0; seed < 4; ++seed) {
    auto r = run_dqn_replication(s, config, seed);
    REQUIRE(r.ok());
    CHECK(r->success);
    CHECK(r->wins == 1);  // it stops at the first win
    CHECK(r->best_total_reward <= 294);
    CHECK(r->best_total_reward >= 250);
    CHECK(r->best_total_reward % 2 == 0);  // parity: winning 5x5 returns are 294, 292, ...
    CHECK(r->epochs < 30);
    CHECK(r->training_steps == r->steps);  // one training step after every environment step
    CHECK(r->network.parameters().size() == 1404);
  }
}

// Spec 4.9's network-free re-simulation on our game: every move a uniform choice of {right, down},
// an illegal one replaced by a random legal move (D1), adversaries carried over (D3), the reference
// rules (the -100 cutoff, D5); a replication stops at its first win within 1000 games.
namespace {

class RightOrDown final : public Method {
 public:
  explicit RightOrDown(const Scenario& s) : s_(&s) {}
  Action act(const State& state, Rng& rng) override {
    const Action choice = random_action(kRightDown, rng);
    const uint8_t legal = legal_action_mask(*s_, state);
    return has_action(legal, choice) ? choice : random_action(legal, rng);
  }

 private:
  const Scenario* s_;
};

int resimulated_successes(const Scenario& s, int replications) {
  const DqnConfig config = dqn_reference_config(s);
  int successes = 0;
  for (int r = 0; r < replications; ++r) {
    Rng adversary = Rng::stream(static_cast<uint64_t>(r), "adversary");
    Rng moves = Rng::stream(static_cast<uint64_t>(r), "method");
    RightOrDown method(s);
    State start = initial_state(s);
    for (int game = 0; game < config.epochs; ++game) {
      const State end =
          play_episode_from(s, config.rules, start, method, adversary, moves).final_state;
      if (end.status == Status::kSuccess) {
        ++successes;
        break;
      }
      start = dqn_epoch_start(s, config, end);
    }
  }
  return successes;
}

}  // namespace

TEST_CASE("spec 4.9: random right-or-down walks reproduce the published DQN success counts" *
          doctest::skip(casevac::testing::kSanitizerBuild)) {
  // Spec 4.9 found 50/50 on 5x5 clockwise; on 9x9, 3 and 5 of 50 clockwise (the paper: 7) and
  // 0 of 50 random. Measured here: 9x9 clockwise 18 of these 400 (seeds 0-399); with seeds
  // 1-1000, clockwise 49, counterclockwise 42 and random 0 of 1000. The bounds (2% to 16%) hold
  // the spec's 8 of 100 and the paper's 7 of 50.
  CHECK(resimulated_successes(load_scenario("paper-5x5"), 50) == 50);
  const int clockwise = resimulated_successes(load_scenario("paper-9x9"), 400);
  MESSAGE("9x9 clockwise: " << clockwise << " of 400");
  CHECK(clockwise >= 8);
  CHECK(clockwise <= 64);
  CHECK(resimulated_successes(load_scenario("paper-9x9", Movement::kRandom), 100) == 0);
}

TEST_CASE("a capture fails a paper replication at once (D6); the reference plays on") {
  const Scenario s = load_scenario("paper-5x5");
  for (Profile profile : {Profile::kPaper, Profile::kReference}) {
    int captured_replications = 0;
    bool capture_ends = true;
    for (uint64_t seed = 0; seed < 3; ++seed) {
      std::vector<Status> statuses;
      const auto r = run_dqn_replication(
          s, dqn_config(profile, s), seed,
          [&](int, const State&, const State& end) { statuses.push_back(end.status); });
      REQUIRE(r.ok());
      if (r->captures == 0) continue;
      ++captured_replications;
      if (profile == Profile::kPaper) {
        capture_ends =
            capture_ends && statuses.back() == Status::kCaptured && !r->success && r->captures == 1;
      } else {
        capture_ends = capture_ends && statuses.back() == Status::kSuccess && r->success;
      }
    }
    CHECK(captured_replications > 0);
    CHECK(capture_ends);
  }
}

TEST_CASE("a replication depends only on its seed, on any thread") {
  const Scenario s = load_scenario("paper-5x5", Movement::kRandom);
  const DqnConfig config = dqn_reference_config(s);
  const DqnReplication a = *run_dqn_replication(s, config, 11);
  const DqnReplication b = *run_dqn_replication(s, config, 11);
  CHECK(a.steps == b.steps);
  CHECK(a.best_total_reward == b.best_total_reward);
  CHECK(a.network.parameters() == b.network.parameters());
#ifndef __EMSCRIPTEN__  // the node build has no threads
  DqnReplication c;
  DqnReplication d;
  std::thread first([&] { c = *run_dqn_replication(s, config, 11); });
  std::thread second([&] { d = *run_dqn_replication(s, config, 12); });
  first.join();
  second.join();
  CHECK(c.network.parameters() == a.network.parameters());
  CHECK(d.network.parameters() == run_dqn_replication(s, config, 12)->network.parameters());
#endif
}

TEST_CASE("a saved network replays the same greedy game") {
  const Scenario s = load_scenario("paper-5x5");
  const DqnConfig config = dqn_reference_config(s);
  const DqnReplication trained = *run_dqn_replication(s, config, 2);
  const auto loaded = load_mlp(save_mlp(trained.network));
  REQUIRE(loaded.ok());
  auto play = [&](const Mlp& network) {
    DqnPolicy policy(s, config, network);
    Rng adversary(1);
    Rng substitute(2);
    return play_episode(s, config.rules, policy, adversary, substitute).final_state;
  };
  CHECK(play(trained.network) == play(*loaded));
}

TEST_CASE("golden: a short training run gives the same Q-values natively and in WebAssembly") {
  // Every move random (epsilon 1), so the game does not depend on the network and the network
  // depends continuously on rounding: 60 training steps (2100 Adam updates) of the reference
  // trainer. Eigen's accumulation order differs with the SIMD width (SSE2 natively, scalar in
  // WebAssembly, AVX-512 with -march=native), so the builds agree to a tolerance, not bit for bit:
  // 1e-3 x max(|Q|, 1). Measured spread between those three builds: at most 1.1e-4 (on the value
  // near 0.38) and below 1e-5 relative on the others. Golden values from the portable build.
  const Scenario s = load_scenario("paper-5x5");
  DqnConfig config = dqn_reference_config(s);
  config.exploration = Exploration::kConstant;
  config.epsilon = 1;
  DqnAgent agent(s, config, 2026);
  play_golden_steps(s, config, agent, 60);
  Eigen::VectorXf observation(25);
  encode_observation(s, config, initial_state(s), observation);
  Mlp::Workspace work;
  const Eigen::Vector4f q = agent.network().forward(observation, work);
  const Eigen::Vector4f golden(0.317618906f, 39.3507042f, -37.512661f, -0.144319952f);
  for (int a = 0; a < 4; ++a) {
    CHECK_MESSAGE(std::abs(q[a] - golden[a]) <= 1e-3f * std::max(std::abs(golden[a]), 1.0f),
                  "Q[" << a << "] = " << std::setprecision(9) << q[a]);
  }
}

TEST_CASE("the paper profile learns the clockwise 5x5 game once a capture costs -100, not -1000" *
          doctest::skip(casevac::testing::kSlowLearningBuild)) {
  // With the paper's -1000 for a capture the paper profile does not learn the clockwise 5x5 game:
  // it learns to wander until the -100 score cutoff ends the game, far cheaper than a capture
  // (measured, seeds 1-5, 1000 epochs, captures ending only the game: 0-3 wins in the last 100
  // training games, one greedy win in 200 checks, one every 25 games). The paper saw the same with
  // tabular Q-learning ("cycling between adjacent squares ... to avoid the huge penalty"). Drawing
  // the adversary in the input does not change that (measured, seeds 1-5). With the capture at
  // -100, every other setting the paper's, it learns, although its input still hides the adversary:
  // seeds 1-8 win 0-18 of the first 100 training games and 50-81 of the last 100 (at epsilon 0.2
  // some random moves still walk into the adversary). A capture must end only the game here: the
  // paper's protocol fails the replication at the first capture, before anything can be learned.
  ScenarioSpec spec = load_scenario("paper-5x5").spec();
  spec.scheme.capture = -100;
  const Scenario s = *make_scenario(spec);
  DqnConfig config = dqn_paper_config(s);
  config.capture_fails_replication = false;
  config.stop_at_first_win = false;
  int first = 0;  // wins in epochs 0-99, seeds 1 and 2 pooled
  int last = 0;   // wins in epochs 900-999
  for (uint64_t seed = 1; seed <= 2; ++seed) {
    REQUIRE(run_dqn_replication(s, config, seed, [&](int epoch, const State&, const State& end) {
              if (end.status != Status::kSuccess) return;
              if (epoch < 100) ++first;
              if (epoch >= 900) ++last;
            }).ok());
  }
  MESSAGE("wins in epochs 0-99: " << first << " of 200; in epochs 900-999: " << last << " of 200");
  CHECK(first <= 40);
  CHECK(last >= 100);
}

// ---- The improved profile ---------------------------------------------------------------------

namespace {

// The exact value of `network`'s greedy policy on the game without the trainer's step cap.
PolicyEvaluation greedy_evaluation(const Scenario& s, const DqnConfig& config, const Mlp& network) {
  const ExactModel model = *ExactModel::build(s, default_rules(s));
  DqnPolicy player(s, config, network);
  const auto policy = player.stationary_policy(model);
  REQUIRE(policy.has_value());
  return *evaluate_policy(model, *policy);
}

Eigen::VectorXf observed(const Scenario& s, const DqnConfig& config, const State& state) {
  Eigen::VectorXf input(dqn_input_size(s, config));
  encode_observation(s, config, state, input);
  return input;
}

}  // namespace

TEST_CASE(
    "the improved profile: the whole state, masked moves, stable targets, the game as it is") {
  for (const char* name : {"paper-5x5", "paper-9x9", "ace"}) {
    CAPTURE(name);
    const Scenario s = load_scenario(name);
    const DqnConfig c = dqn_improved_config(s);
    CHECK(check_dqn_config(s, c).ok());
    CHECK(c.observation == Observation::kPlanes);
    CHECK(c.action_set == ActionSet::kLegal);
    CHECK_FALSE(c.bootstrap_over_all_actions);
    CHECK(c.target_sync_steps > 0);
    CHECK(c.double_dqn);
    CHECK(c.loss == Loss::kHuber);
    CHECK(c.memory_capacity >= 10'000);
    CHECK(c.memory_capacity <= 100'000);
    CHECK(c.exploration == Exploration::kLinear);
    CHECK_FALSE(c.stop_at_first_win);
    CHECK_FALSE(c.capture_fails_replication);
    CHECK_FALSE(c.carry_over_adversaries);
    CHECK_FALSE(c.rules.lose_below_score.has_value());  // truncation instead of the cutoff
    CHECK(c.rules.step_cap.has_value());
    CHECK(c.unit_score == UnitScore::kGreedyPolicy);
    // The scheme's rewards as they are: the profile changes the rules, never the scenario.
    CHECK(c.rules.early_exit == EarlyExit::kContinue);
    CHECK(dqn_config(Profile::kImproved, s).hidden_width == c.hidden_width);
  }
}

namespace {

// The optimal policy of the game discounted by `discount` (value iteration on the exact model;
// ties to the lowest action id).
std::vector<Action> discounted_optimal_policy(const ExactModel& model, double discount) {
  std::vector<double> values(model.state_count(), 0.0);
  std::vector<Action> policy(model.state_count(), Action::kUp);
  for (double change = 1; change > 1e-9;) {
    change = 0;
    for (int s = 0; s < model.state_count(); ++s) {
      double best = -std::numeric_limits<double>::infinity();
      for (Action a : kActions) {
        if (!model.legal(s, a)) continue;
        double q = 0;
        for (const auto& t : model.transitions(s, a)) {
          q += t.probability * (t.reward + (t.next >= 0 ? discount * values[t.next] : 0));
        }
        if (q > best) {
          best = q;
          policy[s] = a;
        }
      }
      change = std::max(change, std::abs(best - values[s]));
      values[s] = best;
    }
  }
  return policy;
}

}  // namespace

TEST_CASE("the improved profile's discount keeps the optimal policy of the shipped games") {
  // The game is scored undiscounted; the learner discounts (0.95), which makes a longer path
  // visibly worse. It must not change which policy is best: the discounted game's optimal
  // policy, evaluated undiscounted, reaches the exact optimum's expected return on every game.
  for (const char* name : {"paper-5x5", "paper-9x9", "ace"}) {
    for (Movement movement : {Movement::kClockwise, Movement::kRandom}) {
      if (std::string(name) == "ace" && movement == Movement::kClockwise) continue;  // a band
      CAPTURE(name);
      CAPTURE(movement_name(movement));
      const Scenario s = load_scenario(name, movement);
      const ExactModel model = *ExactModel::build(s, default_rules(s));
      const double optimum = solve_optimum(model)->expected_return;
      const auto policy = discounted_optimal_policy(model, dqn_improved_config(s).discount);
      const PolicyEvaluation e = *evaluate_policy(model, policy);
      CHECK(e.expected_return == doctest::Approx(optimum).epsilon(1e-6));
      CHECK(e.success_probability == doctest::Approx(1));
    }
  }
}

TEST_CASE("epsilon annealed linearly over environment steps, then constant") {
  DqnConfig c;
  c.exploration = Exploration::kLinear;
  c.epsilon_start = 1;
  c.epsilon = 0.1;
  c.epsilon_anneal_steps = 1000;
  CHECK(dqn_epsilon(c, 0, 0) == 1);
  CHECK(dqn_epsilon(c, 5, 500) == doctest::Approx(0.55));  // wins do not count
  CHECK(dqn_epsilon(c, 0, 999) == doctest::Approx(0.1009));
  CHECK(dqn_epsilon(c, 0, 1000) == 0.1);
  CHECK(dqn_epsilon(c, 0, 50'000) == 0.1);
}

TEST_CASE("the learning rate: constant (Keras's), or annealed linearly over training steps") {
  DqnConfig c;
  CHECK(dqn_learning_rate(c, 0) == 1e-3);
  CHECK(dqn_learning_rate(c, 1'000'000) == 1e-3);
  c.learning_rate_anneal_steps = 100;
  c.learning_rate_end = 1e-4;
  CHECK(dqn_learning_rate(c, 0) == 1e-3);
  CHECK(dqn_learning_rate(c, 50) == doctest::Approx(5.5e-4));
  CHECK(dqn_learning_rate(c, 100) == 1e-4);
  CHECK(dqn_learning_rate(c, 5000) == 1e-4);
  c.learning_rate_end = 0;
  CHECK(check_dqn_config(load_scenario("paper-5x5"), c).error().message ==
        "dqn.learning_rate_end: must be > 0");
}

TEST_CASE("the planes: the UAV's cell, each adversary in its territory, the uncollected rewards") {
  const Scenario s = load_scenario("paper-9x9");
  const DqnConfig c = dqn_improved_config(s);
  REQUIRE(dqn_input_size(s, c) == 81 + 8 + 8 + 2);
  State state = initial_state(s);
  Eigen::VectorXf input = observed(s, c, state);
  CHECK(input.sum() == 1 + 2 + 2);  // one-hot: the UAV, two adversaries, two uncollected rewards
  CHECK(input[0] == 1);             // the UAV on (0, 0)
  const int a0 = s.patrol(0).position(s.grid().index({0, 6}));
  const int a1 = s.patrol(1).position(s.grid().index({6, 0}));
  CHECK(input[81 + a0] == 1);
  CHECK(input[81 + 8 + a1] == 1);
  CHECK(input[97] == 1);
  CHECK(input[98] == 1);
  state.agent = static_cast<int16_t>(s.grid().index({4, 4}));
  state.adversaries[0] = static_cast<int16_t>(s.grid().index({2, 8}));
  state.collected = 0b10;  // the second reward is collected
  input = observed(s, c, state);
  CHECK(input.sum() == 4);
  CHECK(input[40] == 1);
  CHECK(input[81 + s.patrol(0).position(state.adversaries[0])] == 1);
  CHECK(input[97] == 1);
  CHECK(input[98] == 0);
}

TEST_CASE(
    "masking in acting: the greedy move is the best legal one, wherever an illegal one looks "
    "best") {
  const Scenario s = load_scenario("paper-5x5", Movement::kRandom);
  DqnConfig c = dqn_improved_config(s);
  c.exploration = Exploration::kConstant;
  c.epsilon = 0;
  const ExactModel model = *ExactModel::build(s, default_rules(s));
  int illegal_looked_best = 0;
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    DqnAgent agent(s, c, seed);  // untrained: its Q-values are arbitrary
    Mlp::Workspace work;
    Rng unused(0);
    for (int i = 0; i < model.state_count(); ++i) {
      const State state = model.state_at(i);
      const Eigen::Vector4f q = agent.network().forward(observed(s, c, state), work);
      const uint8_t legal = legal_action_mask(s, state);
      Eigen::Index best_any = 0;
      q.maxCoeff(&best_any);
      illegal_looked_best += !has_action(legal, static_cast<Action>(best_any));
      Action best_legal = Action::kUp;
      float best = -std::numeric_limits<float>::infinity();
      for (Action a : kActions) {
        if (has_action(legal, a) && q[static_cast<int>(a)] > best) {
          best = q[static_cast<int>(a)];
          best_legal = a;
        }
      }
      const Action executed = agent.act(state, unused);
      REQUIRE(executed == agent.chosen_action());  // nothing substituted
      REQUIRE(executed == best_legal);
    }
  }
  CHECK(illegal_looked_best > 0);  // the mask was exercised
}

TEST_CASE("the target: masked max, Double DQN's decoupled choice, nothing after the game's end") {
  constexpr uint32_t kRightDownMask = kRightDown;
  const Eigen::Vector4f online(100, 3, 1, 50);  // Q(s') of the network being trained
  const Eigen::Vector4f target(10, 1, 2, 8);    // Q(s') of the target network
  DqnConfig c;
  c.discount = 0.5;
  // The reference's max runs over all four outputs.
  CHECK(dqn_target(c, -1, false, ~0u, target, target) == -1 + 0.5f * 10);
  // Masked: the largest target value among right and down (up and left are illegal).
  CHECK(dqn_target(c, -1, false, kRightDownMask, online, target) == -1 + 0.5f * 2);
  // Double DQN: the online network picks right (3 > 1), the target network values it (1), not
  // the target's own max (2) nor the online value (3).
  c.double_dqn = true;
  CHECK(dqn_target(c, -1, false, kRightDownMask, online, target) == -1 + 0.5f * 1);
  // Ties go to the lowest action id: right before down.
  CHECK(dqn_target(c, -1, false, kRightDownMask, Eigen::Vector4f(0, 4, 4, 0), target) ==
        -1 + 0.5f * 1);
  // A transition that ended the game is not bootstrapped.
  CHECK(dqn_target(c, -10, true, kRightDownMask, online, target) == -10);
}

TEST_CASE("the target network: a copy of the trained one, taken every C training steps") {
  const Scenario s = load_scenario("paper-5x5");
  DqnConfig c = dqn_improved_config(s);
  c.train_start = 10;
  c.target_sync_steps = 7;
  DqnAgent agent(s, c, 9);
  Eigen::VectorXf synced = agent.network().parameters();  // the copy taken at construction
  CHECK(agent.target_network().parameters() == synced);
  Rng adversary(3);
  Rng unused(0);
  State state = initial_state(s);
  int checked_stale = 0;
  while (agent.training_steps() < 30) {
    state = play_step(s, c.rules, state, agent, adversary, unused).result.next;
    if (state.status != Status::kOngoing) state = initial_state(s);
    if (agent.training_steps() > 0 && agent.training_steps() % 7 == 0) {
      synced = agent.network().parameters();
    }
    REQUIRE(agent.target_network().parameters() == synced);
    if (agent.training_steps() % 7 != 0) {
      checked_stale += agent.network().parameters() != synced;  // trained since the copy
    }
  }
  CHECK(agent.steps() == agent.training_steps() + 9);  // train_start: no training before 10
  CHECK(checked_stale > 20);
}

TEST_CASE("improved: a fixed-seed DQN learns the clockwise 5x5 game exactly" *
          doctest::skip(casevac::testing::kSanitizerBuild)) {
  // The profile, seed 1, trained for 1000 of its 3000 games (a third of the time): the trained
  // network's greedy policy, scored exactly on the game, wins with probability 1, natively and
  // in WebAssembly (whose float sums differ). Measured natively, seeds 1-6, a check every 100
  // games: the greedy policy wins at every check from game 500 on but one (seed 5, game 1300).
  const Scenario s = load_scenario("paper-5x5");
  DqnConfig c = dqn_improved_config(s);
  c.epochs = 1000;
  const DqnReplication r = *run_dqn_replication(s, c, 1);
  CHECK(r.epochs == 1000);
  const PolicyEvaluation e = greedy_evaluation(s, c, r.network);
  MESSAGE("expected return " << e.expected_return << ", success probability "
                             << e.success_probability);
  CHECK(e.success_probability == 1);
  CHECK(e.expected_return >= 0.99 * 294);
}

TEST_CASE(
    "golden: a short improved training run gives the same Q-values natively and in WebAssembly") {
  // As the reference golden above, for the improved trainer: every move random, 1,099 steps, so
  // 600 training steps from the 500th (one target-network sync), each one minibatch
  // of 64 with Double-DQN targets on the Huber loss and an annealed learning rate. Golden values
  // from the portable native build; the WebAssembly build sums in another order.
  const Scenario s = load_scenario("paper-5x5", Movement::kRandom);
  DqnConfig config = dqn_improved_config(s);
  config.exploration = Exploration::kConstant;
  config.epsilon = 1;
  DqnAgent agent(s, config, 2026);
  play_golden_steps(s, config, agent, 1099);
  REQUIRE(agent.training_steps() == 600);
  Mlp::Workspace work;
  const Eigen::Vector4f q = agent.network().forward(observed(s, config, initial_state(s)), work);
  const Eigen::Vector4f golden(-0.145670295f, 0.0394608304f, 0.0943595171f, -0.332051039f);
  for (int a = 0; a < 4; ++a) {  // in the network's unit, value_scale points
    CHECK_MESSAGE(std::abs(q[a] - golden[a]) <= 1e-4f,
                  "Q[" << a << "] = " << std::setprecision(9) << q[a]);
  }
}
