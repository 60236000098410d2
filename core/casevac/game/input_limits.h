// The limits every reader of casevac's input holds to, stated once.
//
// Every JSON text casevac reads (a scenario, a network, a run directory's manifest.json and each
// units.jsonl line, the page's share link and uploads) is checked against two limits before it is
// parsed: its length in bytes and the depth to which its arrays and objects nest. Both are
// refused on one line naming the input and the limit, so that memory and time stay linear in the
// input's length whatever it holds (a value nested 150,000 deep would otherwise exhaust a
// parser's memory or a recursive walk's stack). The check is a linear scan of the text.
#pragma once

#include <cstddef>
#include <string_view>

#include "casevac/game/result.h"

namespace casevac {

/// The longest input text: a scenario, a manifest, a share link, a units.jsonl line (16 MiB).
inline constexpr std::size_t kMaxInputBytes = std::size_t{16} << 20;
/// The longest network file: a network of a large grid holds millions of weights (256 MiB).
inline constexpr std::size_t kMaxNetworkBytes = std::size_t{256} << 20;
/// The deepest nesting of arrays and objects in any JSON input. casevac's own files nest at
/// most 8 deep.
inline constexpr int kMaxJsonDepth = 64;

/// Ok when `text` is at most `max_bytes` long and nests arrays and objects at most kMaxJsonDepth
/// deep (brackets inside strings do not count; malformed JSON is left to the parser). Else an
/// error naming the limit (kLimitExceeded), for the caller to prefix with the input's name.
Result<Ok> check_json_limits(std::string_view text, std::size_t max_bytes = kMaxInputBytes);

}  // namespace casevac
