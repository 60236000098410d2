// Programmer-error checks.
//
// CASEVAC_ASSERT(condition) guards invariants that only a bug can break (never bad user input,
// which is a Result). A failed check calls the installed handler, which must not return; the
// default prints the expression and location to stderr and aborts. Checks stay on in release
// builds: they are cheap and a wrong answer is worse than a crash.
#pragma once

namespace casevac {

using AssertHandler = void (*)(const char* expression, const char* file, int line);

/// Installs `handler` (nullptr restores the default) and returns the previous one.
AssertHandler set_assert_handler(AssertHandler handler);

/// Reports a failed check through the installed handler; never returns.
[[noreturn]] void assertion_failed(const char* expression, const char* file, int line);

}  // namespace casevac

#define CASEVAC_ASSERT(condition) \
  ((condition) ? void(0) : ::casevac::assertion_failed(#condition, __FILE__, __LINE__))
