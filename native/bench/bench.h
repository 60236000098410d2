// casevac-bench: speed measurements (never asserted by tests). Each section measures one part and
// prints lines "section: name = value unit"; quote results as ratios measured in one run.
#pragma once

#include <chrono>
#include <functional>
#include <string>
#include <vector>

namespace casevac::bench {

struct Section {
  std::string name;
  std::string description;
  std::function<void()> run;
};

/// Wall-clock seconds of `work()`, the best of `repeats` runs.
inline double best_seconds(const std::function<void()>& work, int repeats = 3) {
  double best = 1e300;
  for (int i = 0; i < repeats; ++i) {
    const auto start = std::chrono::steady_clock::now();
    work();
    const double s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    best = s < best ? s : best;
  }
  return best;
}

/// Prints "section: name = value unit".
void report(const std::string& section, const std::string& name, double value,
            const std::string& unit);

/// The scenario file assets/scenarios/NAME.json of the source tree.
std::string scenario_path(const std::string& name);

Section exact_section();
Section dqn_section();
Section online_section();
Section scale_section();
Section tabular_section();

}  // namespace casevac::bench
