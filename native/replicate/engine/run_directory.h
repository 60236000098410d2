// A run directory (the --out of replicate, compare and merge): which files casevac keeps there,
// the lock that lets one writer in at a time (readers such as `report` share it), the leftovers
// of a run that was killed and their removal, and the warnings that name each corruption found
// while reading one. A kill at any moment leaves a directory that the same command resumes or
// starts afresh: every file is written whole into a temporary file and renamed, units.jsonl is
// appended a whole line at a time, and the temporary files a kill leaves are removed by the
// next writer.
#pragma once

#include <filesystem>
#include <string>

#include "casevac/game/result.h"

namespace casevac::cli {

class DirectoryLock {
 public:
  enum class Mode { kShared, kExclusive };

  /// Locks `dir`: shared for a reader, exclusive for a writer. An error (naming `shown`) when a
  /// writer holds it, or for an exclusive lock anyone. Where the file system cannot lock (some
  /// network file systems), the lock is a no-op.
  static Result<DirectoryLock> acquire(const std::filesystem::path& dir, const std::string& shown,
                                       Mode mode);

  DirectoryLock(DirectoryLock&& other) noexcept;
  DirectoryLock& operator=(DirectoryLock&& other) noexcept;
  DirectoryLock(const DirectoryLock&) = delete;
  DirectoryLock& operator=(const DirectoryLock&) = delete;
  ~DirectoryLock();

 private:
  DirectoryLock() = default;
  int fd_ = -1;
};

/// Removes the temporary files that writes cut short left in `dir` (NAME.tmp.PID.N of
/// casevac's files). The caller holds the exclusive lock, so no write is under way.
void remove_leftovers(const std::filesystem::path& dir);

/// Ok when every entry of `dir` is one of casevac's files (manifest.json, units.jsonl,
/// report.md, report.html, the charts' .svg files), else an error naming `shown` and the entry.
Result<Ok> check_run_files(const std::filesystem::path& dir, const std::string& shown);

/// True when `dir` holds no entry.
bool is_empty_directory(const std::filesystem::path& dir);

/// A corruption found while reading a run directory, `found` naming the file, the line where
/// there is one, and the field or the problem ("DIR/units.jsonl line 3: unknown field 'x'"):
/// with `strict` the command's error ("FOUND (--strict)"), else a warning on stderr
/// ("casevac: warning: FOUND; CONSEQUENCE", the consequence where there is one) and Ok.
Result<Ok> corruption(const std::string& found, bool strict, const std::string& consequence = "");

}  // namespace casevac::cli
