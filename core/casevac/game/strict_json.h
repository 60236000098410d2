// Reading JSON input strictly: within the input limits (input_limits.h), with every key that an
// object gives twice named instead of silently keeping the last. The scenario reader refuses a
// repeated key; the run directory's readers warn about one (a corruption, never silent).
//
// This header exposes nlohmann-json, which the core otherwise keeps private: it is for the
// core's own readers and the front ends that read casevac's files (native/).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "casevac/game/input_limits.h"
#include "casevac/game/result.h"

namespace casevac {

struct StrictJson {
  nlohmann::json value;
  /// "PATH: appears twice (duplicate key)" for each key an object gives again (the DOM keeps
  /// the last value), in text order; PATH as "a.b[2].c", keys shortened.
  std::vector<std::string> duplicates;
};

/// The DOM of `text`, or an error for the caller to prefix with the input's name: over the
/// limits (as check_json_limits says), or "malformed JSON: ..." with the parser's line and
/// column.
Result<StrictJson> parse_strict_json(std::string_view text, std::size_t max_bytes = kMaxInputBytes);

/// A field's path: `key` after `path` ("a" + "b" = "a.b"), the key shortened (an unknown key
/// can hold any text).
std::string json_member(const std::string& path, std::string_view key);

/// An array element's path: "a[3]".
std::string json_element(const std::string& path, std::size_t index);

}  // namespace casevac
