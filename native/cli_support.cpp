#include "cli_support.h"

#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <system_error>

#include <fcntl.h>
#include <unistd.h>

#include "build_info.h"

namespace casevac::cli {

Result<std::string> read_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    return invalid_input(path.string() + ": is a directory, not a file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return invalid_input(path.string() + ": cannot open file");
  std::ostringstream content;
  content << in.rdbuf();
  if (in.bad()) return invalid_input(path.string() + ": read error");
  return content.str();
}

namespace {

namespace fs = std::filesystem;

// `path` with every symbolic link along its last component followed (a dangling link gives the
// path it points to): a result file written through a link lands in the link's target.
Result<fs::path> follow_links(const fs::path& path) {
  fs::path resolved = path;
  for (int hops = 0; hops < 40; ++hops) {
    std::error_code ec;
    if (!fs::is_symlink(fs::symlink_status(resolved, ec))) return resolved;
    const fs::path target = fs::read_symlink(resolved, ec);
    if (ec) return invalid_input(path.string() + ": cannot read the symbolic link");
    resolved = target.is_absolute() ? target : resolved.parent_path() / target;
  }
  return invalid_input(path.string() + ": too many levels of symbolic links");
}

Result<Ok> write_all(int fd, std::string_view content, const fs::path& path) {
  while (!content.empty()) {
    const ssize_t written = ::write(fd, content.data(), content.size());
    if (written < 0 && errno == EINTR) continue;
    if (written <= 0) return invalid_input(path.string() + ": write error (" + std::strerror(errno) + ")");
    content.remove_prefix(static_cast<std::size_t>(written));
  }
  return Ok{};
}

// A character device (/dev/null, a terminal) or a FIFO: opened as it is and written, never
// replaced. A FIFO nobody reads is refused rather than waited for.
Result<Ok> write_through(const fs::path& path, const fs::path& shown, std::string_view content) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    return invalid_input(shown.string() + (errno == ENXIO ? ": a FIFO that nobody reads"
                                                          : ": cannot open for writing (" +
                                                                std::string(std::strerror(errno)) + ")"));
  }
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
  auto written = write_all(fd, content, shown);
  ::close(fd);
  return written;
}

// A regular file or a new one: a temporary file beside it, synced, then renamed over it, so a
// reader sees the old content or the new, never a torn file.
Result<Ok> replace_atomically(const fs::path& path, const fs::path& shown, std::string_view content) {
  static std::atomic<unsigned> counter{0};
  fs::path temporary;
  int fd = -1;
  for (int attempt = 0; fd < 0 && attempt < 100; ++attempt) {
    temporary = path.string() + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
    fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0 && errno != EEXIST) break;
  }
  if (fd < 0) return invalid_input(shown.string() + ": cannot write file (" + std::strerror(errno) + ")");
  auto written = write_all(fd, content, shown);
  if (written && ::fsync(fd) != 0) written = invalid_input(shown.string() + ": write error (fsync)");
  ::close(fd);
  std::error_code ec;
  if (written) {
    fs::rename(temporary, path, ec);
    if (ec) written = invalid_input(shown.string() + ": cannot move the finished file into place");
  }
  if (!written) fs::remove(temporary, ec);
  return written;
}

}  // namespace

Result<Ok> write_file_atomically(const fs::path& path, std::string_view content) {
  CASEVAC_TRY(const fs::path target, follow_links(path));
  std::error_code ec;
  const fs::file_status status = fs::status(target, ec);
  switch (status.type()) {
    case fs::file_type::not_found:
    case fs::file_type::regular: return replace_atomically(target, path, content);
    case fs::file_type::character:
    case fs::file_type::fifo: return write_through(target, path, content);
    case fs::file_type::directory: return invalid_input(path.string() + ": is a directory, not a file");
    default:
      if (ec) return invalid_input(path.string() + ": cannot write file (" + ec.message() + ")");
      return invalid_input(path.string() + ": not a regular file, character device or FIFO: refused");
  }
}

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

std::string fixed(double x, int decimals) {
  if (std::isinf(x)) return x < 0 ? "-inf" : "inf";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, x);
  return buffer;
}

std::string& invocation() {
  static std::string command_line;
  return command_line;
}

std::string version_line() {
  return std::string("casevac ") + CASEVAC_VERSION + " (git " + CASEVAC_GIT_REVISION + ", " +
         CASEVAC_COMPILER + ", " + CASEVAC_BUILD_TYPE + ")";
}

}  // namespace casevac::cli
