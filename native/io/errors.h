// How the command line ends: its exit codes and its one-line error reports on stderr.
#pragma once

#include <string_view>

#include "casevac/game/result.h"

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

}  // namespace casevac::cli
