#include "cli/flags.h"

#include <regex>
#include <string>

namespace casevac::cli {
namespace {

CLI::Validator matching(const std::regex& pattern, const char* expected, const char* name) {
  return CLI::Validator(
      [&pattern, expected](const std::string& text) {
        return std::regex_match(text, pattern)
                   ? std::string()
                   : "must be " + std::string(expected) + " (got '" + text + "')";
      },
      "", name);
}

}  // namespace

CLI::Validator decimal_integer() {
  static const std::regex pattern("-?[0-9]+");
  return matching(pattern, "an integer in decimal digits", "DECIMAL_INTEGER");
}

CLI::Validator decimal_number() {
  static const std::regex pattern("-?[0-9]+(\\.[0-9]+)?([eE][-+]?[0-9]+)?");
  return matching(pattern, "a decimal number", "DECIMAL_NUMBER");
}

CLI::Validator non_empty_path() {
  return CLI::Validator(
      [](const std::string& text) { return text.empty() ? "the path is empty" : std::string(); },
      "", "NON_EMPTY");
}

CLI::Validator non_empty_value() {
  return CLI::Validator(
      [](const std::string& text) { return text.empty() ? "must not be empty" : std::string(); },
      "", "NON_EMPTY_VALUE");
}

}  // namespace casevac::cli
