// A run directory's units.jsonl, read against a plan of Tables 1-4 (quick sizes, three units per
// column: the tabular, DQN and online tables, whose records Tables 5-8 share) and the comparison
// on the 5x5 game (every method), as `report` and a resume read it; the records it keeps are
// summarised as the report does, so a field the reader let through and a summary needs would
// crash here. (The 9x9 tables' columns solve the 9x9 game
// exactly when the plan is made, which takes minutes in this unoptimised sanitizer build.)
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>

#include "io/scenario_files.h"
#include "replicate/engine/plan.h"
#include "replicate/engine/units_file.h"
#include "replicate/report/report.h"

namespace {

std::optional<casevac::cli::ReplicationPlan>& plan() {
  static std::optional<casevac::cli::ReplicationPlan> the_plan;
  return the_plan;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  using namespace casevac;
  cli::ReplicateSettings settings;
  settings.quick = true;
  settings.trials = 3;
  settings.replications = 3;
  settings.compare.methods = {"tabular", "dqn", "online", "optimum"};
  settings.compare.games = 3;
  auto five = cli::load_scenario_file(cli::assets_dir() + "/scenarios/paper-5x5.json");
  CASEVAC_ASSERT(five.ok());
  settings.compare.scenarios.push_back(nlohmann::json::parse(scenario_to_json(five->spec())));
  auto made = cli::make_plan({1, 2, 3, 4, cli::kCompareTable}, {Profile::kReference}, settings);
  CASEVAC_ASSERT(made.ok());
  plan() = std::move(made).value();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  using namespace casevac;
  const cli::ReplicationPlan& the_plan = *plan();
  const cli::UnitsText units =
      cli::parse_units(std::string_view(reinterpret_cast<const char*>(data), size), the_plan,
                       /*checks_required=*/false);
  if (!units.records.empty()) CASEVAC_ASSERT(cli::summarize_plan(the_plan, units.records).ok());
  return 0;
}
