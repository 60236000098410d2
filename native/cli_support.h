// Shared pieces of the casevac command line: exit codes and one-line error reports, reading
// input files within a size limit, writing result files (atomically, or streamed as they are
// produced) that never replace an input of the same command, the exact solver's limits on this
// machine, and number formatting that every subcommand prints the same way.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "casevac/game/exact.h"
#include "casevac/game/input_limits.h"
#include "casevac/game/scenario.h"

namespace casevac::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitInternal = 1;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitInterrupted = 130;

/// The exit code of an error: 2 for bad input and for input beyond a documented limit, else 1.
int exit_code(const Error& error);

/// Prints "casevac COMMAND: MESSAGE" ("casevac: MESSAGE" for no command) on stderr, on one line
/// (control characters escaped), and returns exit_code(error).
int report_error(std::string_view command, const Error& error);

/// The content of an input file of at most `limit` bytes, or an error naming the path (a
/// directory, a file that cannot be opened or is longer than the limit). Devices and FIFOs are
/// read as they are, within the limit; a FIFO without a writer reads as empty, never blocks.
Result<std::string> read_file(const std::filesystem::path& path,
                              std::size_t limit = kMaxInputBytes);

/// A file casevac wrote itself (manifest.json, units.jsonl): a regular file, else an error; read
/// as read_file.
Result<std::string> read_own_file(const std::filesystem::path& path, std::size_t limit);

/// A result file written as it is produced. A regular or new file is written into a temporary
/// file beside it and moved into place by commit(), so a reader sees the old content or the new,
/// never a torn file; a symbolic link is followed and its target written; a character device
/// (/dev/null) or a FIFO with a reader is written through, never replaced; a directory, a FIFO
/// nobody reads and other special files are refused (kInvalidInput, naming the path). Destroyed
/// without a commit, it leaves the path as it was (the temporary file is removed, also on
/// Ctrl-C or SIGTERM under exit_on_interrupt). The temporary files that a killed casevac left
/// beside the path (`PATH.tmp.PID.N` of a process that no longer runs) are removed on open.
class ResultFile {
 public:
  static Result<ResultFile> open(const std::filesystem::path& path);
  ResultFile(ResultFile&& other) noexcept;
  ResultFile& operator=(ResultFile&& other) noexcept;
  ResultFile(const ResultFile&) = delete;
  ResultFile& operator=(const ResultFile&) = delete;
  ~ResultFile();

  /// Appends `text` (buffered: written in pieces of 64 KiB and at the commit).
  Result<Ok> write(std::string_view text);
  /// Finishes the file (moves it into place); nothing can be written after it.
  Result<Ok> commit();

 private:
  ResultFile() = default;
  Result<Ok> flush();
  void discard();

  std::filesystem::path shown_;      // the path as given, for messages
  std::filesystem::path target_;     // the path after symbolic links
  std::filesystem::path temporary_;  // empty when written through
  int fd_ = -1;
  std::string buffer_;
};

/// Writes a whole result file through ResultFile.
Result<Ok> write_file_atomically(const std::filesystem::path& path, std::string_view content);

/// From now on, Ctrl-C (SIGINT) and SIGTERM remove the temporary files of unfinished result
/// files, print `message` on stderr and end the process with exit code 130.
void exit_on_interrupt(const char* message);

/// A path a command reads or writes, with the flag that named it ("--scenario", "--trace").
struct NamedPath {
  std::string flag;
  std::string path;
};

/// Ok when no output is one of the inputs or another output (the same file, by any name: links
/// and relative paths are resolved). Checked before anything is written, so that `--trace` can
/// never replace the `--scenario` it reads, nor two outputs overwrite each other. An empty
/// output path is refused too.
Result<Ok> check_distinct_paths(const std::vector<NamedPath>& inputs,
                                const std::vector<NamedPath>& outputs);

/// Standard input, output and error that the caller closed are opened on /dev/null, so that no
/// file the command opens lands on their numbers; a closed standard output is remembered.
void guard_standard_streams();

/// Flushes standard output: Ok, or an error naming why the command's output was lost (closed,
/// a full disk, a broken pipe).
Result<Ok> finish_standard_output();

/// The exact solver's limits on this machine: half its memory (or of the control group's limit),
/// and at least the core's default.
ExactOptions exact_options();

/// A scenario file, parsed and validated; errors are prefixed with the path.
Result<Scenario> load_scenario_file(const std::filesystem::path& path);

/// `scenario` with every adversary's movement set to `adversary` ("scenario" keeps its own).
Result<Scenario> with_adversary(const Scenario& scenario, const std::string& adversary);

/// The assets directory: $CASEVAC_ASSETS if set and not empty, else the source tree's assets/.
std::string assets_dir();

/// The items of a comma list flag, in order: "a,,b" has an empty item, "" and "a," none after a.
std::vector<std::string> comma_items(const std::string& text);

/// x with `decimals` digits after the point ("-inf" for -infinity).
std::string fixed(double x, int decimals = 6);

/// The command line of this process (set by main), for manifests and reports.
std::string& invocation();

/// The build's one-line identity: version, git revision, compiler, build type.
std::string version_line();

/// Seconds on the steady clock (the clock a unit's hooks time the planner's decisions with).
double steady_seconds();

}  // namespace casevac::cli
