// A run directory's manifest.json, as `report`, `merge` and a resume read it: its text (limits,
// repeated keys, unknown fields, the identity digest), then the request it describes.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "replicate/engine/manifest.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  using namespace casevac;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto manifest = cli::parse_manifest(text, "manifest.json", /*strict=*/true);
  if (!manifest) {
    CASEVAC_ASSERT(manifest.error().message.find('\n') == std::string::npos);
    return 0;
  }
  const auto request = cli::request_from_manifest(manifest->manifest);
  if (!request) CASEVAC_ASSERT(request.error().message.find('\n') == std::string::npos);
  return 0;
}
