#include "io/scenario_files.h"

#include <cstdlib>

#include "io/files.h"

namespace casevac::cli {

Result<Scenario> load_scenario_file(const std::filesystem::path& path) {
  CASEVAC_TRY(const std::string text, read_file(path));
  auto scenario = parse_scenario(text);
  if (!scenario) return invalid_input(path.string() + ": " + scenario.error().message);
  return scenario;
}

Result<Scenario> with_adversary(const Scenario& scenario, const std::string& adversary) {
  auto movement = parse_adversary(adversary);
  if (!movement) return invalid_input("--" + movement.error().message);
  return casevac::with_adversary(scenario, *movement);
}

std::string assets_dir() {
  const char* overridden = std::getenv("CASEVAC_ASSETS");
  return overridden != nullptr && *overridden != '\0' ? overridden : CASEVAC_ASSETS_DIR;
}

}  // namespace casevac::cli
