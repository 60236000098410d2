// Shared pieces of the casevac command line: exit codes, reading scenario files, writing result
// files atomically, and number formatting that every subcommand prints the same way.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "casevac/game/scenario.h"

namespace casevac::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitInternal = 1;
inline constexpr int kExitBadInput = 2;

/// The file's whole content, or an error naming the path.
Result<std::string> read_file(const std::filesystem::path& path);

/// Writes a result file. A regular or new file is replaced atomically (a temporary file beside
/// it, renamed into place); a symbolic link is followed and its target written; a character
/// device (/dev/null) or a FIFO with a reader is written through, never replaced; a directory,
/// a FIFO nobody reads and other special files are refused (kInvalidInput, naming the path).
Result<Ok> write_file_atomically(const std::filesystem::path& path, std::string_view content);

/// A scenario file, parsed and validated; errors are prefixed with the path.
Result<Scenario> load_scenario_file(const std::filesystem::path& path);

/// `scenario` with every adversary's movement set to `adversary` ("scenario" keeps its own).
Result<Scenario> with_adversary(const Scenario& scenario, const std::string& adversary);

/// The assets directory: $CASEVAC_ASSETS if set, else the source tree's assets/.
std::string assets_dir();

/// x with `decimals` digits after the point ("-inf" for -infinity).
std::string fixed(double x, int decimals = 6);

/// The command line of this process (set by main), for manifests and reports.
std::string& invocation();

/// The build's one-line identity: version, git revision, compiler, build type.
std::string version_line();

}  // namespace casevac::cli
