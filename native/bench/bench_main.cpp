// casevac-bench [SECTION...]: runs the named sections (default: all) and prints their lines.
#include <algorithm>
#include <cstdio>
#include <iostream>

#include "bench.h"
#include "io/machine.h"

namespace casevac::bench {

void report(const std::string& section, const std::string& name, double value,
            const std::string& unit) {
  std::printf("%s: %s = %.6g %s\n", section.c_str(), name.c_str(), value, unit.c_str());
  std::fflush(stdout);
}

std::string scenario_path(const std::string& name) {
  return std::string(CASEVAC_ASSETS_DIR) + "/scenarios/" + name + ".json";
}

}  // namespace casevac::bench

int main(int argc, char** argv) {
  using namespace casevac::bench;
  const std::vector<Section> sections = {exact_section(), tabular_section(), online_section(),
                                         scale_section(), dqn_section()};
  std::vector<std::string> wanted(argv + 1, argv + argc);
  std::cout << casevac::cli::version_line() << "\n";
  for (const std::string& name : wanted) {
    bool known = false;
    for (const Section& s : sections) known = known || s.name == name;
    if (!known) {
      std::cerr << "casevac-bench: unknown section '" << name << "' (sections:";
      for (const Section& s : sections) std::cerr << " " << s.name;
      std::cerr << ")\n";
      return 2;
    }
  }
  for (const Section& s : sections) {
    if (!wanted.empty() && std::find(wanted.begin(), wanted.end(), s.name) == wanted.end())
      continue;
    std::cout << "# " << s.name << ": " << s.description << "\n";
    s.run();
  }
  return 0;
}
