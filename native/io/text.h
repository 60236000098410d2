// Text the command line reads and prints the same way in every subcommand: comma lists of flag
// values and fixed-point numbers.
#pragma once

#include <string>
#include <vector>

namespace casevac::cli {

/// The items of a comma list flag, in order: "a,,b" has an empty item, "" and "a," none after a.
std::vector<std::string> comma_items(const std::string& text);

/// x with `decimals` digits after the point ("-inf" for -infinity).
std::string fixed(double x, int decimals = 6);

}  // namespace casevac::cli
