// Scenario files: the JSON parser and the validator. A file the validator accepts must read back
// from its own JSON as the same scenario, and its exact model must be sized without overflow.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "casevac/game/exact.h"
#include "casevac/game/scenario.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  using namespace casevac;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto scenario = parse_scenario(text);
  if (!scenario) {
    CASEVAC_ASSERT(!scenario.error().message.empty());
    CASEVAC_ASSERT(scenario.error().message.find('\n') == std::string::npos);
    return 0;
  }
  const std::string json = scenario_to_json(scenario->spec());
  const auto again = parse_scenario(json);
  CASEVAC_ASSERT(again.ok());
  CASEVAC_ASSERT(scenario_to_json(again->spec()) == json);
  const ExactSize model = exact_size(*scenario, default_rules(*scenario));
  CASEVAC_ASSERT(model.states >= static_cast<uint64_t>(scenario->grid().cell_count()));
  return 0;
}
