#include "io/text.h"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace casevac::cli {

std::vector<std::string> comma_items(const std::string& text) {
  std::vector<std::string> items;
  std::stringstream stream(text);
  std::string item;
  while (std::getline(stream, item, ',')) items.push_back(item);
  return items;
}

std::string fixed(double x, int decimals) {
  if (std::isinf(x)) return x < 0 ? "-inf" : "inf";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, x);
  return buffer;
}

}  // namespace casevac::cli
