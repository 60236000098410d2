// Shared pieces of the casevac command line: exit codes and one-line error reports, reading
// input files within a size limit, writing result files (atomically, or streamed as they are
// produced), the exact solver's limits on this machine, and number formatting that every
// subcommand prints the same way.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

#include "casevac/game/exact.h"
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

/// The largest input file casevac reads (a scenario, a manifest): 16 MiB.
inline constexpr std::size_t kInputLimit = std::size_t{16} << 20;

/// The content of an input file of at most `limit` bytes, or an error naming the path (a
/// directory, a file that cannot be opened or is longer than the limit). Devices and FIFOs are
/// read as they are, within the limit; a FIFO without a writer reads as empty, never blocks.
Result<std::string> read_file(const std::filesystem::path& path, std::size_t limit = kInputLimit);

/// A file casevac wrote itself (manifest.json, units.jsonl): a regular file, else an error; read
/// as read_file.
Result<std::string> read_own_file(const std::filesystem::path& path, std::size_t limit);

/// A result file written as it is produced. A regular or new file is written into a temporary
/// file beside it and moved into place by commit(), so a reader sees the old content or the new,
/// never a torn file; a symbolic link is followed and its target written; a character device
/// (/dev/null) or a FIFO with a reader is written through, never replaced; a directory, a FIFO
/// nobody reads and other special files are refused (kInvalidInput, naming the path). Destroyed
/// without a commit, it leaves the path as it was (the temporary file is removed, also on
/// Ctrl-C under exit_on_interrupt).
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

/// From now on, Ctrl-C (SIGINT) removes the temporary files of unfinished result files, prints
/// `message` on stderr and ends the process with exit code 130.
void exit_on_interrupt(const char* message);

/// The exact solver's limits on this machine: half its memory (or of the control group's limit),
/// and at least the core's default.
ExactOptions exact_options();

/// A scenario file, parsed and validated; errors are prefixed with the path.
Result<Scenario> load_scenario_file(const std::filesystem::path& path);

/// `scenario` with every adversary's movement set to `adversary` ("scenario" keeps its own).
Result<Scenario> with_adversary(const Scenario& scenario, const std::string& adversary);

/// The assets directory: $CASEVAC_ASSETS if set, else the source tree's assets/.
std::string assets_dir();

/// The items of a comma list flag, in order: "a,,b" has an empty item, "" and "a," none after a.
std::vector<std::string> comma_items(const std::string& text);

/// x with `decimals` digits after the point ("-inf" for -infinity).
std::string fixed(double x, int decimals = 6);

/// The command line of this process (set by main), for manifests and reports.
std::string& invocation();

/// The build's one-line identity: version, git revision, compiler, build type.
std::string version_line();

}  // namespace casevac::cli
