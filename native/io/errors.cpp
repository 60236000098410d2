#include "io/errors.h"

#include <iostream>
#include <string>

namespace casevac::cli {

int exit_code(const Error& error) {
  switch (error.code) {
    case ErrorCode::kInvalidInput:
    case ErrorCode::kLimitExceeded:
      return kExitBadInput;
    default:
      return kExitInternal;
  }
}

int report_error(std::string_view command, const Error& error) {
  const std::string prefix = command.empty() ? "casevac" : "casevac " + std::string(command);
  std::cerr << one_line(prefix + ": " + error.message) << "\n";
  return exit_code(error);
}

}  // namespace casevac::cli
