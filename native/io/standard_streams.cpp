#include "io/standard_streams.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <string>

#include <fcntl.h>
#include <unistd.h>

namespace casevac::cli {

namespace {

bool standard_output_closed = false;

}  // namespace

void guard_standard_streams() {
  for (int fd = 0; fd <= 2; ++fd) {
    if (::fcntl(fd, F_GETFD) != -1 || errno != EBADF) continue;
    // open() takes the lowest free number: this one, as every lower one is open by now.
    if (::open("/dev/null", fd == 0 ? O_RDONLY : O_WRONLY) != fd) continue;
    if (fd == STDOUT_FILENO) standard_output_closed = true;
  }
  if (standard_output_closed) std::cout.setstate(std::ios::badbit);
}

Result<Ok> finish_standard_output() {
  if (standard_output_closed) {
    return Error{ErrorCode::kInternal, "standard output is closed: the command's output was lost"};
  }
  std::cout.flush();
  const bool failed = !std::cout || std::fflush(stdout) != 0 || std::ferror(stdout) != 0;
  if (failed) {
    return Error{ErrorCode::kInternal, std::string("cannot write to standard output (") +
                                           std::strerror(errno) +
                                           "): the command's output was lost"};
  }
  return Ok{};
}

}  // namespace casevac::cli
