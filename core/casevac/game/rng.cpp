#include "casevac/game/rng.h"

#include <charconv>
#include <cstdint>
#include <string>
#include <utility>

#include "casevac/game/check.h"

namespace casevac {
namespace {

uint64_t splitmix64(uint64_t& x) {
  uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

uint64_t rotl(uint64_t x, int k) {
  return (x << k) | (x >> (64 - k));
}

}  // namespace

uint64_t derive_seed(uint64_t root, std::string_view name) {
  uint64_t h = 0xcbf29ce484222325ULL;  // FNV-1a over the name
  for (char c : name) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;
  }
  uint64_t x = root ^ rotl(h, 17);
  splitmix64(x);
  return splitmix64(x);
}

Rng::Rng(uint64_t seed) {
  for (uint64_t& word : s_) word = splitmix64(seed);
}

Rng::Uint128 Rng::reject_low(Uint128 product, uint64_t n) {
  // A division only on this rare path.
  const uint64_t threshold = (0 - n) % n;  // 2^64 mod n
  while (static_cast<uint64_t>(product) < threshold) {
    product = static_cast<Uint128>(next_u64()) * n;
  }
  return product;
}

void partial_shuffle(std::span<int> values, size_t count, Rng& rng) {
  CASEVAC_ASSERT(count <= values.size());
  for (size_t i = 0; i < count; ++i) {
    std::swap(values[i], values[i + static_cast<size_t>(rng.uniform_int(values.size() - i))]);
  }
}

Result<uint64_t> parse_seed(std::string_view text, std::string_view field) {
  uint64_t seed = 0;
  const char* end = text.data() + text.size();
  const bool digits =
      !text.empty() && text.find_first_not_of("0123456789") == std::string_view::npos;
  const auto [stop, ec] = std::from_chars(text.data(), end, seed);
  if (!digits || ec != std::errc() || stop != end) {
    return invalid_input(std::string(field) + ": must be an integer 0.." +
                         std::to_string(UINT64_MAX) + " (got " + in_quotes(text) + ")");
  }
  return seed;
}

}  // namespace casevac
