// How the command line reads flag values: strictly, the same way for every flag. CLI11 on its
// own reads numbers leniently (" 5", "0x10" and "+5" as numbers, "" as the default); these
// validators refuse everything but the plain spelling, naming the flag (exit 2).
#pragma once

#include <CLI/CLI.hpp>

namespace casevac::cli {

/// An integer as decimal digits with an optional leading minus sign ("5", "-1"), nothing else.
CLI::Validator decimal_integer();

/// A finite decimal number ("0.5", "-2", "1e5", "1.5E-3"): digits with an optional sign, point
/// and exponent; no spaces, hexadecimal, "inf" or "nan".
CLI::Validator decimal_number();

/// A path that is not empty (an empty path would silently mean "no file").
CLI::Validator non_empty_path();

/// A value that is not empty (an empty list would silently mean the default).
CLI::Validator non_empty_value();

}  // namespace casevac::cli
