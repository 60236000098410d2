#include "replicate/engine/run_directory.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <iostream>
#include <utility>

namespace casevac::cli {
namespace {

namespace fs = std::filesystem;

// True for the files a run directory holds: casevac's own, and the temporary files of a write
// cut short (`leftover`).
bool is_run_file(const std::string& name, bool& leftover) {
  for (const char* own : {"manifest.json", "units.jsonl", "report.md", "report.html"}) {
    leftover = name.rfind(std::string(own) + ".tmp.", 0) == 0;
    if (name == own || leftover) return true;
  }
  leftover = name.find(".svg.tmp.") != std::string::npos;
  return leftover || (name.size() > 4 && name.compare(name.size() - 4, 4, ".svg") == 0);
}

}  // namespace

Result<DirectoryLock> DirectoryLock::acquire(const fs::path& dir, const std::string& shown,
                                             Mode mode) {
  DirectoryLock lock;
  lock.fd_ = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (lock.fd_ < 0) return invalid_input(shown + ": cannot open the directory");
  const int operation = mode == Mode::kShared ? LOCK_SH : LOCK_EX;
  if (::flock(lock.fd_, operation | LOCK_NB) != 0 && errno == EWOULDBLOCK) {
    return invalid_input(shown +
                         ": another casevac run is writing to this directory; wait for it to "
                         "end or use another directory");
  }
  return lock;
}

DirectoryLock::DirectoryLock(DirectoryLock&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}

DirectoryLock& DirectoryLock::operator=(DirectoryLock&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(other.fd_, -1);
  }
  return *this;
}

DirectoryLock::~DirectoryLock() {
  if (fd_ >= 0) ::close(fd_);
}

void remove_leftovers(const fs::path& dir) {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    bool leftover = false;
    std::error_code ignored;
    if (is_run_file(entry.path().filename().string(), leftover) && leftover) {
      fs::remove(entry.path(), ignored);
    }
  }
}

Result<Ok> check_run_files(const fs::path& dir, const std::string& shown) {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    bool leftover = false;
    const std::string name = entry.path().filename().string();
    if (!is_run_file(name, leftover)) {
      return invalid_input(shown + ": holds " + in_quotes(name) +
                           ", which casevac did not write; use another directory");
    }
  }
  if (ec) return invalid_input(shown + ": cannot list the directory");
  return Ok{};
}

bool is_empty_directory(const fs::path& dir) {
  std::error_code ec;
  return fs::is_empty(dir, ec) && !ec;
}

Result<Ok> corruption(const std::string& found, bool strict, const std::string& consequence) {
  if (strict) return invalid_input(found + " (--strict)");
  std::cerr << one_line("casevac: warning: " + found +
                        (consequence.empty() ? "" : "; " + consequence))
            << "\n";
  return Ok{};
}

}  // namespace casevac::cli
