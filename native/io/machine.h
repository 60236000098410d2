// What this process runs on and as: the exact solver's memory limit on this machine, the build's
// identity and the command line (for manifests and reports).
#pragma once

#include <string>

#include "casevac/game/exact.h"

namespace casevac::cli {

/// The exact solver's limits on this machine: half its memory (or of the control group's limit),
/// and at least the core's default.
ExactOptions exact_options();

/// The command line of this process (set by main), for manifests and reports.
std::string& invocation();

/// The build's one-line identity: version, git revision, compiler, build type.
std::string version_line();

/// Seconds on the steady clock (the clock a unit's hooks time the planner's decisions with).
double steady_seconds();

}  // namespace casevac::cli
