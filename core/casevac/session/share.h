// The page's share link: the URL hash that holds a run, written and read by the core, so that
// a hostile or broken link meets the same rules as a scenario file or a `casevac run` flag, and
// the fuzz target reads links exactly as the page does.
//
// The hash is form-encoded (URLSearchParams) text: the run request's fields (run_spec.h, the
// parameters by their table names, only those set: an unset one is the profile's own), then
//    [&custom=BASE64URL]   the scenario's JSON, when the scenario is "custom", in its compact
//                          form (scenario_to_compact_json: defaults left out, rings as rings)
//    [&trained=N]          the learner trained N epochs before the shown game (a training the
//                          user cancelled stops short of the budget; the link replays as many)
//    [&t=T | &moves=URDL]  the shown game's length, or a manual game's moves
// e.g. #scenario=paper-5x5&adversary=random&method=tabular&profile=improved&seed=3&trained=5000.
// Every field is checked (a known scenario and method, the method's profile, parameters the
// method reads in the registry's ranges, a seed 0..2^64-1, a custom scenario the validator
// accepts); unknown and repeated fields are errors. The first error names its field. Only an
// empty hash is no link at all: any other text that is not a run ("#garbage") is an error.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "casevac/methods/run_spec.h"

namespace casevac {

/// The run a share link describes.
struct SharedRun {
  RunSpec run;              ///< its scenario: a shipped scenario's name, or "custom"
  std::string custom_json;  ///< the custom scenario (valid), when the scenario is "custom"
  int trained = 0;          ///< training epochs played before the shown game
  int t = 0;                ///< steps of the shown game to replay (without moves)
  std::vector<int> moves;   ///< a manual game's actions (0-3: up, right, down, left)
};

/// The largest shown game a link replays, in steps or moves.
inline constexpr int kMaxSharedSteps = 1'000'000;

/// The run of `hash` (with or without its leading '#'), or nullopt for an empty hash (no fields).
/// `scenarios` are the shipped scenarios' names.
Result<std::optional<SharedRun>> parse_share_hash(std::string_view hash,
                                                  std::span<const std::string> scenarios);

/// The hash of `shared`, with its leading '#', as parse_share_hash reads it back.
std::string share_hash(const SharedRun& shared);

/// A shared run as a JSON object, for the page: {run: {field: text}, custom_json, trained, t,
/// moves}; and back (the run's fields read by parse_run_fields, nothing else checked).
std::string shared_run_json(const SharedRun& shared);
Result<SharedRun> parse_shared_run_json(std::string_view json);

}  // namespace casevac
