// Scenarios as the command line finds them: files read and validated (errors prefixed with the
// path), the --adversary keyword applied, and the shipped assets directory.
#pragma once

#include <filesystem>
#include <string>

#include "casevac/game/scenario.h"

namespace casevac::cli {

/// A scenario file, parsed and validated; errors are prefixed with the path.
Result<Scenario> load_scenario_file(const std::filesystem::path& path);

/// `scenario` with every adversary's movement set to `adversary` ("scenario" keeps its own).
Result<Scenario> with_adversary(const Scenario& scenario, const std::string& adversary);

/// The assets directory: $CASEVAC_ASSETS if set and not empty, else the source tree's assets/.
std::string assets_dir();

}  // namespace casevac::cli
