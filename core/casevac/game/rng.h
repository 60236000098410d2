// Deterministic random numbers, identical natively and in WebAssembly.
//
// The engine is xoshiro256** (Blackman and Vigna), seeded through splitmix64. The distributions
// are our own, because std:: distributions differ between libstdc++ and libc++. Every consumer of
// randomness (adversary moves, exploration, replay sampling, weight initialisation...) draws from
// its own stream, derived from one root seed and the consumer's name, so changing how one consumer
// draws never shifts another: two methods given the same seed face the same adversary moves.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string_view>

#include "casevac/game/check.h"
#include "casevac/game/result.h"

namespace casevac {

/// A 64-bit seed derived from `root` and a name (e.g. "adversary", "trial/3"); stable forever.
uint64_t derive_seed(uint64_t root, std::string_view name);

/// A seed as the CLI and the page take it: decimal digits only (no sign, space or other text),
/// 0 .. 2^64 - 1. The error names `field`, e.g. "seed: must be an integer 0..18446744073709551615
/// (got '-1')".
Result<uint64_t> parse_seed(std::string_view text, std::string_view field = "seed");

class Rng {
 public:
  /// An engine whose state is expanded from `seed` with splitmix64.
  explicit Rng(uint64_t seed = 0);

  /// The stream of consumer `name` under root seed `root`.
  static Rng stream(uint64_t root, std::string_view name) { return Rng(derive_seed(root, name)); }

  /// The next raw 64-bit output.
  uint64_t next_u64() {
    const uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  /// Uniform integer in [0, n), unbiased (Lemire's multiply-and-reject); n must be > 0.
  /// (Inline: the tabular learner draws among tied actions on most steps.)
  uint64_t uniform_int(uint64_t n) {
    CASEVAC_ASSERT(n > 0);
    Uint128 product = static_cast<Uint128>(next_u64()) * n;
    if (static_cast<uint64_t>(product) < n) product = reject_low(product, n);  // rare
    return static_cast<uint64_t>(product >> 64);
  }

  /// Uniform double in [0, 1) with 53 random bits.
  double uniform01() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }

  /// True with probability p.
  bool bernoulli(double p) { return uniform01() < p; }

 private:
  __extension__ typedef unsigned __int128 Uint128;  // GCC and Clang, natively and in wasm32

  static uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  /// The rejection loop of uniform_int, once the first product's low word fell below n.
  Uint128 reject_low(Uint128 product, uint64_t n);

  std::array<uint64_t, 4> s_{};
};

/// Moves a uniformly random selection of `count` (<= values.size()) of `values` to the front, in
/// random order (a partial Fisher-Yates shuffle; count = size shuffles everything).
void partial_shuffle(std::span<int> values, size_t count, Rng& rng);

}  // namespace casevac
