#include "io/files.h"

#include <array>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <utility>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "io/errors.h"

namespace casevac::cli {

namespace fs = std::filesystem;

namespace {

Error system_error(const fs::path& path, const char* what) {
  return invalid_input(path.string() + ": " + what + " (" + std::strerror(errno) + ")");
}

}  // namespace

Result<std::string> read_file(const fs::path& path, std::size_t limit) {
  // Non-blocking open: a FIFO without a writer opens at once (and then reads as empty).
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return system_error(path, "cannot open file");
  struct stat info {};
  if (::fstat(fd, &info) != 0 || S_ISDIR(info.st_mode)) {
    ::close(fd);
    return invalid_input(path.string() + ": is a directory, not a file");
  }
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
  std::string content;
  char buffer[1 << 16];
  for (;;) {
    const ssize_t got = ::read(fd, buffer, sizeof buffer);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) {
      ::close(fd);
      return system_error(path, "read error");
    }
    if (got == 0) break;
    if (content.size() + static_cast<std::size_t>(got) > limit) {
      ::close(fd);
      return invalid_input(path.string() + ": longer than the limit of " +
                           std::to_string(limit >> 20) + " MiB for this file");
    }
    content.append(buffer, static_cast<std::size_t>(got));
  }
  ::close(fd);
  return content;
}

Result<std::string> read_own_file(const fs::path& path, std::size_t limit) {
  std::error_code ec;
  const fs::file_status status = fs::symlink_status(path, ec);
  if (status.type() != fs::file_type::regular) {
    return invalid_input(path.string() + ": not a regular file (casevac writes it as one)");
  }
  return read_file(path, limit);
}

namespace {

// The temporary files of unfinished result files, for the interrupt handler (C strings that it
// can unlink without allocating).
std::array<std::atomic<char*>, 8>& pending_temporaries() {
  static std::array<std::atomic<char*>, 8> slots{};
  return slots;
}

void remember_temporary(const fs::path& temporary) {
  for (auto& slot : pending_temporaries()) {
    char* expected = nullptr;
    char* copy = ::strdup(temporary.c_str());
    if (slot.compare_exchange_strong(expected, copy)) return;
    std::free(copy);
  }
}

void forget_temporary(const fs::path& temporary) {
  for (auto& slot : pending_temporaries()) {
    char* held = slot.load();
    if (held != nullptr && temporary == held && slot.compare_exchange_strong(held, nullptr)) {
      std::free(held);
      return;
    }
  }
}

const char* interrupt_message = "";

void on_interrupt(int /*signal*/) {
  for (auto& slot : pending_temporaries()) {
    if (const char* temporary = slot.load()) ::unlink(temporary);
  }
  const ssize_t ignored = ::write(STDERR_FILENO, interrupt_message, std::strlen(interrupt_message));
  (void)ignored;
  ::_exit(kExitInterrupted);
}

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

// A character device (/dev/null, a terminal) or a FIFO, opened as it is; a FIFO nobody reads is
// refused rather than waited for.
Result<int> open_through(const fs::path& target, const fs::path& shown) {
  const int fd = ::open(target.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    if (errno == ENXIO) return invalid_input(shown.string() + ": a FIFO that nobody reads");
    return system_error(shown, "cannot open for writing");
  }
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
  return fd;
}

// The temporary files beside `target` that a casevac process left when it was killed: named
// TARGET.tmp.PID.N, with no process PID running any more.
void remove_stale_temporaries(const fs::path& target) {
  const std::string prefix = target.filename().string() + ".tmp.";
  std::error_code ec;
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    const std::string rest = name.substr(prefix.size());
    const std::size_t dot = rest.find('.');
    if (dot == 0 || dot == std::string::npos || rest.find_first_not_of("0123456789") != dot ||
        dot > 9) {
      continue;
    }
    const pid_t pid = static_cast<pid_t>(std::stol(rest.substr(0, dot)));
    if (pid != ::getpid() && ::kill(pid, 0) != 0 && errno == ESRCH) {
      std::error_code ignored;
      fs::remove(entry.path(), ignored);
    }
  }
}

// A new temporary file beside `target`, remembered for the interrupt handler before it is made
// (a signal between the two would leave it behind).
Result<int> open_temporary(const fs::path& target, const fs::path& shown, fs::path& temporary) {
  static std::atomic<unsigned> counter{0};
  for (int attempt = 0; attempt < 100; ++attempt) {
    temporary =
        target.string() + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
    remember_temporary(temporary);
    const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0) return fd;
    const int error = errno;
    forget_temporary(temporary);
    errno = error;
    if (error != EEXIST) break;
  }
  temporary.clear();
  return system_error(shown, "cannot write file");
}

}  // namespace

Result<ResultFile> ResultFile::open(const fs::path& path) {
  ResultFile file;
  file.shown_ = path;
  CASEVAC_TRY(file.target_, follow_links(path));
  std::error_code ec;
  const fs::file_status status = fs::status(file.target_, ec);
  switch (status.type()) {
    case fs::file_type::not_found:
    case fs::file_type::regular: {
      remove_stale_temporaries(file.target_);
      CASEVAC_TRY(file.fd_, open_temporary(file.target_, path, file.temporary_));
      return file;
    }
    case fs::file_type::character:
    case fs::file_type::fifo: {
      CASEVAC_TRY(file.fd_, open_through(file.target_, path));
      return file;
    }
    case fs::file_type::directory:
      return invalid_input(path.string() + ": is a directory, not a file");
    default:
      if (ec) return invalid_input(path.string() + ": cannot write file (" + ec.message() + ")");
      return invalid_input(path.string() +
                           ": not a regular file, character device or FIFO: refused");
  }
}

ResultFile::ResultFile(ResultFile&& other) noexcept {
  *this = std::move(other);
}

ResultFile& ResultFile::operator=(ResultFile&& other) noexcept {
  if (this != &other) {
    discard();
    shown_ = std::move(other.shown_);
    target_ = std::move(other.target_);
    temporary_ = std::move(other.temporary_);
    fd_ = std::exchange(other.fd_, -1);
    buffer_ = std::move(other.buffer_);
    other.temporary_.clear();
  }
  return *this;
}

ResultFile::~ResultFile() {
  discard();
}

void ResultFile::discard() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (!temporary_.empty()) {
    std::error_code ec;
    fs::remove(temporary_, ec);
    forget_temporary(temporary_);
    temporary_.clear();
  }
}

Result<Ok> ResultFile::write(std::string_view text) {
  CASEVAC_ASSERT(fd_ >= 0);
  buffer_ += text;
  return buffer_.size() < (std::size_t{1} << 16) ? Result<Ok>(Ok{}) : flush();
}

Result<Ok> ResultFile::flush() {
  std::string_view text = buffer_;
  while (!text.empty()) {
    const ssize_t written = ::write(fd_, text.data(), text.size());
    if (written < 0 && errno == EINTR) continue;
    if (written <= 0) return system_error(shown_, "write error");
    text.remove_prefix(static_cast<std::size_t>(written));
  }
  buffer_.clear();
  return Ok{};
}

Result<Ok> ResultFile::commit() {
  CASEVAC_ASSERT(fd_ >= 0);
  CASEVAC_CHECK_OK(flush());
  if (temporary_.empty()) {  // written through
    ::close(std::exchange(fd_, -1));
    return Ok{};
  }
  if (::fsync(fd_) != 0) return system_error(shown_, "write error (fsync)");
  ::close(std::exchange(fd_, -1));
  std::error_code ec;
  fs::rename(temporary_, target_, ec);
  if (ec) return invalid_input(shown_.string() + ": cannot move the finished file into place");
  forget_temporary(temporary_);
  temporary_.clear();
  return Ok{};
}

Result<Ok> write_file_atomically(const fs::path& path, std::string_view content) {
  CASEVAC_TRY(ResultFile file, ResultFile::open(path));
  CASEVAC_CHECK_OK(file.write(content));
  return file.commit();
}

void exit_on_interrupt(const char* message) {
  interrupt_message = message;
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
}

namespace {

// Two paths name the same file: an existing file by its identity (links, hard links, relative
// paths), a file still to be written by its absolute path with links resolved.
bool same_file(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  if (fs::exists(a, ec) && fs::exists(b, ec)) return fs::equivalent(a, b, ec);
  const auto resolved = [](const fs::path& path) {
    std::error_code ignored;
    const auto followed = follow_links(path);
    return fs::weakly_canonical(fs::absolute(followed ? *followed : path, ignored), ignored);
  };
  return resolved(a) == resolved(b);
}

// A device or a FIFO (/dev/null, /dev/stdout) may take several outputs: nothing is replaced.
bool is_written_through(const fs::path& path) {
  std::error_code ec;
  const fs::file_type type = fs::status(path, ec).type();
  return type == fs::file_type::character || type == fs::file_type::fifo;
}

}  // namespace

Result<Ok> check_distinct_paths(const std::vector<NamedPath>& inputs,
                                const std::vector<NamedPath>& outputs) {
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const NamedPath& output = outputs[i];
    if (output.path.empty()) return invalid_input(output.flag + ": the path is empty");
    if (is_written_through(output.path)) continue;
    for (const NamedPath& input : inputs) {
      if (same_file(output.path, input.path)) {
        return invalid_input(output.flag + " " + output.path + ": is the " + input.flag +
                             " file this command reads; write it elsewhere");
      }
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (same_file(output.path, outputs[j].path)) {
        return invalid_input(output.flag + " " + output.path + ": is also the " + outputs[j].flag +
                             " output; give each output its own path");
      }
    }
  }
  return Ok{};
}

}  // namespace casevac::cli
