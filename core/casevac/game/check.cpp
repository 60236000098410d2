#include "casevac/game/check.h"

#include <cstdio>
#include <cstdlib>

namespace casevac {
namespace {

void default_handler(const char* expression, const char* file, int line) {
  std::fprintf(stderr, "casevac: internal check failed: %s (%s:%d)\n", expression, file, line);
}

AssertHandler g_handler = &default_handler;

}  // namespace

AssertHandler set_assert_handler(AssertHandler handler) {
  AssertHandler previous = g_handler;
  g_handler = handler != nullptr ? handler : &default_handler;
  return previous;
}

void assertion_failed(const char* expression, const char* file, int line) {
  g_handler(expression, file, line);
  std::abort();
}

}  // namespace casevac
