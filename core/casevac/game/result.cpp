#include "casevac/game/result.h"

#include <cstdio>

namespace casevac {

std::string one_line(std::string_view text) {
  std::string out;
  for (const char character : text) {
    const unsigned char c = static_cast<unsigned char>(character);
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c < 0x20 || c == 0x7f) {
      char escaped[8];
      std::snprintf(escaped, sizeof escaped, "\\x%02x", c);
      out += escaped;
    } else {
      out += character;
    }
  }
  return out;
}

std::string shortened(std::string_view text) {
  constexpr std::size_t kLongest = 80;
  return one_line(text.substr(0, kLongest)) + (text.size() > kLongest ? "..." : "");
}

std::string in_quotes(std::string_view text) {
  return "'" + shortened(text) + "'";
}

}  // namespace casevac
