// The page's share links: parse_share_hash, the core part of the URL hash's reading.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "casevac/session/share.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  using namespace casevac;
  static const std::vector<std::string> kScenarios{"paper-5x5", "paper-9x9", "ace"};
  const auto run =
      parse_share_hash(std::string_view(reinterpret_cast<const char*>(data), size), kScenarios);
  if (!run) CASEVAC_ASSERT(run.error().message.find('\n') == std::string::npos);
  return 0;
}
