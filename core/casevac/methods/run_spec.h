// One run request: the scenario, the adversary movement, the method with its profile and
// parameters, and the seed. Every front end describes a run with it (`casevac run`, a column of
// `replicate` and `compare`, the page, the tests): it is read from named fields (the CLI's
// flags, a share link's, a JSON object's), written back as fields and as a `casevac run` line,
// and prepared into a runnable method in one place, where its parameters are checked once
// (check_params). The fields:
//   scenario   how the front end names it: a file (CLI), a shipped name or "custom" (page)
//   adversary  "scenario" (each adversary's own movement), clockwise, counterclockwise, random
//   method     a registry name;  profile  one of the method's (default: its first)
//   seed       0 .. 2^64-1 (default 1)
//   <param>    the parameter table's names (registry.h), only those the method reads
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "casevac/methods/registry.h"

namespace casevac {

struct RunSpec {
  std::string scenario;
  std::string adversary = "scenario";
  std::string method;
  MethodParams params;  ///< the profile, and the parameters given (unset: the profile's own)
  uint64_t seed = 1;
};

/// A request's named fields, as text, in order.
using RunFields = std::vector<std::pair<std::string, std::string>>;

/// The request of `fields`. Every field is checked but the parameters' ranges (check_params,
/// when the run is prepared): a known method, one of its profiles, an adversary keyword, a seed,
/// each parameter's spelling, and only parameters the method reads ("phi: applies to method
/// online only, not to method tabular"). An unknown field or one given twice is an error; errors
/// name the field.
Result<RunSpec> parse_run_fields(const RunFields& fields);

/// The fields of `spec` in the order above: scenario, adversary, method, the profile (for a
/// method that has profiles), the parameters that are set, seed.
RunFields run_fields(const RunSpec& spec);

/// The `casevac run` line that plays `spec`'s unit, `scenario_file` for its scenario (quoted
/// for a POSIX shell where needed).
std::string command_line(const RunSpec& spec, std::string_view scenario_file);

/// The request as a JSON object of its fields (every value a string), and back.
std::string run_spec_json(const RunSpec& spec);
Result<RunSpec> parse_run_spec_json(std::string_view json);

/// A game as runs play it: a scenario with the request's adversary movement, and its exact
/// optimum under the default rules, built on first use and shared by every method prepared on
/// it (the columns of a comparison block solve their game once).
class PreparedGame {
 public:
  PreparedGame(Scenario scenario, const ExactOptions& options);
  PreparedGame(const PreparedGame&) = delete;
  PreparedGame& operator=(const PreparedGame&) = delete;
  const Scenario& scenario() const { return scenario_; }
  ExactOptimum& optimum() { return optimum_; }

 private:
  const Scenario scenario_;
  ExactOptimum optimum_;
};

/// `base` played under the adversary keyword, within the exact solver's `options`.
Result<std::shared_ptr<PreparedGame>> prepare_game(const Scenario& base, std::string_view adversary,
                                                   const ExactOptions& options);

/// A request made runnable: its method on its game. The method refers to the game, which it
/// keeps alive.
struct PreparedRun {
  std::shared_ptr<PreparedGame> game;
  const MethodEntry* entry = nullptr;
  std::unique_ptr<MethodAdaptor> method;
};

/// What `casevac run --json` prints of a unit of `run` (the front end adds where the scenario
/// came from and the seconds): the scenario's name, method, profile (null for a method without
/// profiles), the adversaries' movement label, the seed as text, and the unit's report fields.
std::string run_report_json(const RunSpec& spec, const PreparedRun& run, const UnitOutcome& unit);

/// The method of `spec` on `game` (`spec.scenario` and `spec.adversary` are the game's): the
/// parameters checked once (check_params), then the registry's factory, with `spec.seed` as the
/// trial's seed.
Result<PreparedRun> prepare_run(const RunSpec& spec, std::shared_ptr<PreparedGame> game);

}  // namespace casevac
