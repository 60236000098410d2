#include "casevac/game/input_limits.h"

#include <string>

namespace casevac {

namespace {

std::string mebibytes(std::size_t bytes) {
  return std::to_string(bytes >> 20) + " MiB";
}

}  // namespace

Result<Ok> check_json_limits(std::string_view text, std::size_t max_bytes) {
  if (text.size() > max_bytes) {
    return Error{
        ErrorCode::kLimitExceeded,
        std::to_string(text.size()) + " bytes, longer than the limit of " + mebibytes(max_bytes)};
  }
  int depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') {
        ++i;  // the escaped character, a quote or a backslash among them
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxJsonDepth) {
        return Error{ErrorCode::kLimitExceeded,
                     "arrays and objects nested deeper than the limit of " +
                         std::to_string(kMaxJsonDepth) + " levels (at byte " + std::to_string(i) +
                         ")"};
      }
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return Ok{};
}

}  // namespace casevac
