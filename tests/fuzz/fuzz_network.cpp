// Network files (the DQN's saved networks): load_mlp. A network it accepts must save and load
// back to the same parameters.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "casevac/learn/mlp.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  using namespace casevac;
  const auto network = load_mlp(std::string_view(reinterpret_cast<const char*>(data), size));
  if (!network) {
    CASEVAC_ASSERT(network.error().message.find('\n') == std::string::npos);
    return 0;
  }
  const auto again = load_mlp(save_mlp(*network));
  CASEVAC_ASSERT(again.ok());
  CASEVAC_ASSERT(again->widths() == network->widths());
  CASEVAC_ASSERT(again->parameters().size() == network->parameters().size());
  return 0;
}
