// The page's share link: the URL hash that holds a run, read and checked by the core, so that a
// hostile or broken link meets the same rules as a scenario file or a `casevac run` flag, and
// the fuzz target reads links exactly as the page does.
//
// The hash is form-encoded (URLSearchParams) text:
//   #scenario=NAME&method=M&profile=P&adversary=A&epochs=N&k=K&phi=X&seed=S
//    (epochs=default: the profile's own budget, registry.h default_epochs; a link without epochs
//    means 1000, as links made before the page had that choice did; one without a profile means
//    the method's first, reference)
//    [&custom=BASE64URL]   the scenario's JSON, when NAME is "custom"
//    [&trained=1]          the learner was trained before the shown game
//    [&t=T | &moves=URDL]  the shown game's length, or a manual game's moves
// Every field is checked (a known scenario and method, the method's profile, numbers in the
// registry's ranges, a seed 0..2^64-1, a custom scenario the validator accepts); unknown and
// repeated fields are errors. The first error names its field.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "casevac/game/result.h"

namespace casevac {

/// The run a share link describes.
struct SharedRun {
  std::string scenario;     ///< a shipped scenario's name, or "custom"
  std::string custom_json;  ///< the custom scenario (valid), when scenario is "custom"
  std::string method;
  std::string profile;
  std::string adversary;  ///< "scenario" or a movement
  std::optional<int> epochs = 1000;  ///< none: the profile's own budget ("default")
  int observations = 8;
  std::optional<double> phi = 100000;  ///< none: the profile's own ("default")
  std::string seed = "1";  ///< decimal, 0 .. 2^64-1
  bool trained = false;
  int t = 0;               ///< steps of the shown game to replay (without moves)
  std::vector<int> moves;  ///< a manual game's actions (0-3: up, right, down, left)
};

/// The largest shown game a link replays, in steps or moves.
inline constexpr int kMaxSharedSteps = 1'000'000;

/// The run of `hash` (with or without its leading '#'), or nullopt when it names no scenario
/// and no method (an empty hash). `scenarios` are the shipped scenarios' names.
Result<std::optional<SharedRun>> parse_share_hash(std::string_view hash,
                                                  std::span<const std::string> scenarios);

}  // namespace casevac
