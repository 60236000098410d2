// Deep Q-learning: the time of one training step (the work after every environment step) beside
// a large Eigen float GEMM measured in the same run (this machine's practical roof), for the
// reference network (Q of 2 x 100 drawn states, then n epochs of 7 minibatches with Adam) and the
// improved one (Q of 2 x 64 drawn states and the target network's Q of 64, then one minibatch of
// 64 on the Huber loss); and whole reference replications, from which the Table 2 and Table 6
// run times are projected (2 threads, one replication each).
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "bench.h"
#include "casevac/learn/dqn.h"
#include "io/scenario_files.h"

namespace casevac::bench {
namespace {

constexpr double kCores = 2;  // the projections assume replications on 2 threads

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// GFLOP/s of a large single-threaded float GEMM: the roof the training step is compared with.
double gemm_roof() {
  const Eigen::Index n = 1024;
  const Eigen::MatrixXf a = Eigen::MatrixXf::Random(n, n);
  const Eigen::MatrixXf b = Eigen::MatrixXf::Random(n, n);
  Eigen::MatrixXf c(n, n);
  const double seconds = best_seconds([&] { c.noalias() = a * b; }, 5);
  return 2.0 * n * n * n / seconds / 1e9;
}

// FLOPs of one training step with `drawn` transitions: Q(s) and Q(s') from the trained network,
// Q(s') from the target network when there is one, then the fit.
double training_step_flops(const Mlp& mlp, const DqnConfig& config, int drawn) {
  const double predictions = config.target_sync_steps > 0 ? 3 : 2;
  return predictions * drawn * mlp.forward_flops() +
         config.fit_epochs * drawn * mlp.gradient_flops();
}

Scenario paper_scenario(const std::string& name, Movement movement) {
  auto scenario = cli::load_scenario_file(scenario_path(name));
  CASEVAC_ASSERT(scenario.ok());
  return *with_movement(*scenario, movement);
}

// An agent whose memory holds enough transitions of real play to train on.
DqnAgent filled_agent(const Scenario& scenario, const DqnConfig& config) {
  DqnAgent agent(scenario, config, 1);
  Rng adversary_rng = Rng::stream(1, "adversary");
  Rng method_rng = Rng::stream(1, "method");
  State start = initial_state(scenario);
  while (agent.memory().size() < std::max(config.data_size, config.train_start)) {
    start = dqn_epoch_start(
        scenario, config,
        play_episode_from(scenario, config.rules, start, agent, adversary_rng, method_rng)
            .final_state);
  }
  return agent;
}

// A profile's step time, its GFLOP/s and its share of the roof; returns seconds per step.
double profile_training_step(const std::string& name, Profile profile, int steps, double roof) {
  const Scenario scenario = paper_scenario(name, Movement::kClockwise);
  const DqnConfig config = dqn_config(profile, scenario);
  DqnAgent agent = filled_agent(scenario, config);
  const double seconds = best_seconds([&] {
                           for (int i = 0; i < steps; ++i) agent.train();
                         }) /
                         steps;
  const double gflops =
      training_step_flops(agent.network(), config, config.data_size) / seconds / 1e9;
  const std::string label = name + " " + std::string(profile_name(profile)) + " training step";
  report("dqn", label, seconds * 1e3, "ms");
  report("dqn", label, gflops, "GFLOP/s");
  report("dqn", label + " share of the roof", 100 * gflops / roof, "%");
  return seconds;
}

// The reference step, and its prediction of 2 x 100 states batched and one at a time.
double training_step(const std::string& name, int steps, double roof) {
  const double seconds = profile_training_step(name, Profile::kReference, steps, roof);
  const Scenario scenario = paper_scenario(name, Movement::kClockwise);
  DqnAgent agent = filled_agent(scenario, dqn_reference_config(scenario));

  Mlp::Workspace work;
  const Eigen::MatrixXf states = Eigen::MatrixXf::Random(scenario.grid().cell_count(), 200);
  const double batched = best_seconds([&] {
                           for (int i = 0; i < steps; ++i)
                             (void)agent.network().forward(states, work);
                         }) /
                         steps;
  const double one_by_one = best_seconds([&] {  // as the authors' code predicts (D10)
                              for (int i = 0; i < steps; ++i) {
                                for (Eigen::Index c = 0; c < states.cols(); ++c) {
                                  (void)agent.network().forward(states.col(c), work);
                                }
                              }
                            }) /
                            steps;
  report("dqn", name + " Q of 2 x 100 states, one batch (part of the step)", batched * 1e6, "us");
  report("dqn", name + " Q of 2 x 100 states, one at a time", one_by_one * 1e6, "us");
  return seconds;
}

struct Replications {
  double seconds = 0;  // wall time of all of them, one after another
  int64_t steps = 0;
  int epochs = 0;
};

Replications replications(const Scenario& scenario, const DqnConfig& config, int count) {
  Replications total;
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < count; ++i) {
    const auto r = run_dqn_replication(scenario, config, derive_seed(7, std::to_string(i)));
    CASEVAC_ASSERT(r.ok());
    total.steps += r->steps;
    total.epochs += r->epochs;
  }
  total.seconds = seconds_since(start);
  return total;
}

// Table 2: 3 columns x 50 replications of the 5x5 reference profile.
void table2_projection() {
  const int count = 10;
  double projected = 0;
  for (Movement movement : kMovements) {
    const Scenario scenario = paper_scenario("paper-5x5", movement);
    const Replications r = replications(scenario, dqn_reference_config(scenario), count);
    const std::string label = "paper-5x5 " + std::string(movement_name(movement));
    report("dqn", label + " reference replication", r.seconds / count * 1e3, "ms");
    report("dqn", label + " steps per replication", static_cast<double>(r.steps) / count, "steps");
    projected += r.seconds / count * 50 / kCores;
  }
  report("dqn", "Table 2 projected (150 replications, 2 threads)", projected, "s");
}

// Table 6: 9x9, 3 columns x 50 replications of up to 1000 epochs, nearly all of which fail and
// so play every epoch. Projected from the first epochs of a few replications.
void table6_projection(double step_seconds, double roof) {
  const Scenario scenario = paper_scenario("paper-9x9", Movement::kClockwise);
  DqnConfig config = dqn_reference_config(scenario);
  config.epochs = 10;
  const Replications r = replications(scenario, config, 2);
  const double steps_per_epoch = static_cast<double>(r.steps) / r.epochs;
  const double seconds_per_step = r.seconds / static_cast<double>(r.steps);
  report("dqn", "paper-9x9 clockwise steps per epoch (first 10 epochs)", steps_per_epoch, "steps");
  report("dqn", "paper-9x9 clockwise time per environment step", seconds_per_step * 1e3, "ms");
  const double steps = 150 * 1000 * steps_per_epoch;
  report("dqn", "Table 6 projected (150 x 1000 epochs, 2 threads)",
         steps * seconds_per_step / kCores / 3600, "h");
  Rng init_rng(1);
  const Mlp mlp = make_dqn_network(scenario, config, init_rng);
  const double bound = steps * training_step_flops(mlp, config, config.data_size) / (roof * 1e9);
  report("dqn", "Table 6 FLOP-bound time (2 threads at the roof)", bound / kCores / 3600, "h");
  report("dqn", "Table 6 projected / FLOP-bound", seconds_per_step / (bound / steps), "x");
  report("dqn", "paper-9x9 training step / FLOP-bound step", step_seconds / (bound / steps), "x");
}

}  // namespace

Section dqn_section() {
  return {"dqn", "DQN training step, GEMM roof, reference replications", [] {
            const double roof = gemm_roof();
            report("dqn", "float GEMM 1024^3 (the roof)", roof, "GFLOP/s");
            training_step("paper-5x5", 400, roof);
            const double step9 = training_step("paper-9x9", 40, roof);
            profile_training_step("paper-5x5", Profile::kImproved, 4000, roof);
            profile_training_step("paper-9x9", Profile::kImproved, 2000, roof);
            table2_projection();
            table6_projection(step9, roof);
          }};
}

}  // namespace casevac::bench
