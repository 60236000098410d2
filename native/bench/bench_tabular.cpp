// Tabular Q-learning: environment steps per second and the time of whole trials.
#include "bench.h"
#include "casevac/learn/tabular.h"
#include "io/scenario_files.h"

namespace casevac::bench {
namespace {

struct TrialSetup {
  Scenario scenario;
  TabularConfig config;
  ExactModel model;
  double optimum;
};

TrialSetup setup(const char* name, Movement movement, int epochs,
                 Profile profile = Profile::kReference) {
  Scenario s = *with_movement(*cli::load_scenario_file(scenario_path(name)), movement);
  TabularConfig config = tabular_config(profile, s, epochs);
  Rules rules = tabular_rules(s, config);
  rules.step_cap.reset();  // scored on the game without the training's step cap, as the session
  ExactModel model = *ExactModel::build(s, rules);
  const double optimum = solve_optimum(model)->expected_return;
  return {s, config, std::move(model), optimum};
}

void measure(const char* label, const TrialSetup& t, int trials) {
  long long steps = 0;
  const double seconds = best_seconds(
      [&] {
        steps = 0;
        for (int i = 0; i < trials; ++i) {
          steps += run_tabular_trial(t.scenario, t.config, 100 + i, t.model, t.optimum)->steps;
        }
      },
      1);
  report("tabular", std::string(label) + " trial time", seconds / trials * 1e3, "ms");
  report("tabular", std::string(label) + " steps per trial", double(steps) / trials, "steps");
  report("tabular", std::string(label) + " throughput", static_cast<double>(steps) / seconds / 1e6,
         "Msteps/s");
}

// The improved profile at its default budget: a whole trial, and its training alone (the
// budget the profile states is for training; the trial adds the exact scoring).
void measure_improved(const char* label, const char* name, Movement movement, int trials) {
  Scenario s = *with_movement(*cli::load_scenario_file(scenario_path(name)), movement);
  const TrialSetup t = setup(name, movement, improved_tabular_epochs(s), Profile::kImproved);
  measure(label, t, trials);
  const double seconds = best_seconds(
      [&] {
        for (int i = 0; i < trials; ++i) {
          TabularTraining training(t.scenario, t.config, 100 + i);
          while (!training.finished()) training.run_epoch();
        }
      },
      1);
  report("tabular", std::string(label) + " training time", seconds / trials * 1e3, "ms");
}

}  // namespace

Section tabular_section() {
  return {
      "tabular",
      "reference and improved profile trials (training + exact scoring of the greedy policy)", [] {
        measure("5x5 clockwise 1000 epochs", setup("paper-5x5", Movement::kClockwise, 1000), 20);
        measure("5x5 random 1000 epochs", setup("paper-5x5", Movement::kRandom, 1000), 5);
        measure("9x9 clockwise 5000 epochs", setup("paper-9x9", Movement::kClockwise, 5000), 2);
        measure("9x9 random 2500 epochs", setup("paper-9x9", Movement::kRandom, 2500), 2);
        measure_improved("improved 5x5 random 5000 epochs", "paper-5x5", Movement::kRandom, 5);
        measure_improved("improved 9x9 counterclockwise 20000 epochs", "paper-9x9",
                         Movement::kCounterclockwise, 2);
        measure_improved("improved 9x9 random 20000 epochs", "paper-9x9", Movement::kRandom, 2);
        measure_improved("improved ace 20000 epochs", "ace", Movement::kRandom, 2);
      }};
}

}  // namespace casevac::bench
