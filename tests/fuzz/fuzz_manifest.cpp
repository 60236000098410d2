// A run directory's manifest.json, as `report`, `merge` and a resume read it.
#include <cstddef>
#include <cstdint>

#include <nlohmann/json.hpp>

#include "replicate/manifest.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  using namespace casevac;
  const auto manifest = nlohmann::json::parse(data, data + size, nullptr, false);
  if (manifest.is_discarded() || !manifest.is_object()) return 0;
  const auto request = cli::request_from_manifest(manifest);
  if (!request) CASEVAC_ASSERT(request.error().message.find('\n') == std::string::npos);
  return 0;
}
