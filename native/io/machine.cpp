#include "io/machine.h"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <fstream>
#include <optional>

#include <unistd.h>

#include "build_info.h"

namespace casevac::cli {

namespace {

// The first number in `path` (a /sys or /proc file), if any.
std::optional<uint64_t> number_in(const char* path) {
  std::ifstream in(path);
  uint64_t value = 0;
  if (in >> value) return value;
  return std::nullopt;
}

}  // namespace

ExactOptions exact_options() {
  uint64_t memory = static_cast<uint64_t>(::sysconf(_SC_PHYS_PAGES)) *
                    static_cast<uint64_t>(::sysconf(_SC_PAGESIZE));
  for (const char* limit :
       {"/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"}) {
    if (const auto cgroup = number_in(limit); cgroup && *cgroup > 0)
      memory = std::min(memory, *cgroup);
  }
  ExactOptions options;
  options.max_bytes = std::max(options.max_bytes, memory / 2);
  return options;
}

std::string& invocation() {
  static std::string command_line;
  return command_line;
}

std::string version_line() {
  return std::string("casevac ") + CASEVAC_VERSION + " (git " + CASEVAC_GIT_REVISION + ", " +
         CASEVAC_COMPILER + ", " + CASEVAC_BUILD_TYPE + ")";
}

double steady_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace casevac::cli
