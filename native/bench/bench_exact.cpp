// Exact model: build and value-iteration time of the shipped games.
#include "bench.h"
#include "casevac/game/exact.h"
#include "io/scenario_files.h"

namespace casevac::bench {

Section exact_section() {
  return {"exact", "exact model build + value iteration", [] {
            for (const char* name : {"paper-5x5", "paper-9x9", "ace"}) {
              auto scenario = cli::load_scenario_file(scenario_path(name));
              if (!scenario) continue;
              Scenario s = *scenario;
              if (s.patrol(0).is_loop()) s = *with_movement(s, Movement::kRandom);
              const double seconds = best_seconds([&] {
                auto model = ExactModel::build(s, default_rules(s));
                auto solution = solve_optimum(*model);
                (void)solution;
              });
              report("exact", std::string(name) + " random optimum", seconds * 1e3, "ms");
            }
          }};
}

}  // namespace casevac::bench
