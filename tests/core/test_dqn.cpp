// Deep Q-learning (spec section 4): the profiles' switches, the observation, the frozen action
// set, the epoch protocol, replications, learning, and native / WebAssembly agreement.
#include <cmath>
#include <iomanip>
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
}

TEST_CASE("epsilon: 0.8 with no win (D2), Zafrany's decay to 0.08; the paper's constant 0.2") {
  const Scenario s = load_scenario("paper-5x5");
  const DqnConfig reference = dqn_reference_config(s);
  CHECK(dqn_epsilon(reference, 0) == doctest::Approx(0.8));
  CHECK(dqn_epsilon(reference, 1) == doctest::Approx(0.08 + 0.72 / 1.1));
  CHECK(dqn_epsilon(reference, 9) == doctest::Approx(0.08 + 0.72 / 1.3));
  CHECK(dqn_epsilon(reference, 10) == doctest::Approx(0.08));
  CHECK(dqn_epsilon(dqn_paper_config(s), 0) == 0.2);
  CHECK(dqn_epsilon(dqn_paper_config(s), 50) == 0.2);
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
  Rng adversary = Rng::stream(2026, "adversary");
  Rng unused(0);
  State state = initial_state(s);
  for (int t = 0; t < 60; ++t) {
    state = play_step(s, config.rules, state, agent, adversary, unused).result.next;
    if (state.status != Status::kOngoing) state = dqn_epoch_start(s, config, state);
  }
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
          doctest::skip(casevac::testing::kSanitizerBuild)) {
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
