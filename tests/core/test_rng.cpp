#include <array>
#include <cstdlib>
#include <map>
#include <vector>

#include <doctest/doctest.h>

#include "casevac/game/rng.h"

using casevac::partial_shuffle;
using casevac::Rng;

TEST_CASE("xoshiro256** seeded by splitmix64 matches the reference outputs") {
  // Computed with an independent Python implementation of both algorithms.
  Rng zero(0);
  CHECK(zero.next_u64() == 0x99ec5f36cb75f2b4ULL);
  CHECK(zero.next_u64() == 0xbf6e1f784956452aULL);
  CHECK(zero.next_u64() == 0x1a5f849d4933e6e0ULL);
  Rng answer(42);
  CHECK(answer.next_u64() == 0x15780b2e0c2ec716ULL);
  CHECK(answer.next_u64() == 0x6104d9866d113a7eULL);
  CHECK(answer.next_u64() == 0xae17533239e499a1ULL);
}

TEST_CASE("derived seeds are stable and depend on the name") {
  CHECK(casevac::derive_seed(7, "adversary") == 0xb31b91d220d11309ULL);
  CHECK(casevac::derive_seed(7, "") == 0x080a3010660b7f53ULL);
  CHECK(casevac::derive_seed(7, "adversary") != casevac::derive_seed(8, "adversary"));
  CHECK(casevac::derive_seed(7, "adversary") != casevac::derive_seed(7, "exploration"));
}

TEST_CASE("streams of different consumers are independent of each other's draws") {
  Rng a = Rng::stream(1, "adversary");
  Rng b = Rng::stream(1, "exploration");
  const uint64_t first = a.next_u64();
  for (int i = 0; i < 1000; ++i) b.next_u64();
  Rng again = Rng::stream(1, "adversary");
  CHECK(again.next_u64() == first);
}

TEST_CASE("uniform_int stays in range and is close to uniform") {
  Rng rng(3);
  std::array<int, 7> counts{};
  const int draws = 70000;
  for (int i = 0; i < draws; ++i) {
    const uint64_t x = rng.uniform_int(7);
    REQUIRE(x < 7);
    ++counts[static_cast<std::size_t>(x)];
  }
  for (int c : counts) CHECK(std::abs(c - draws / 7) < 400);  // about 4.3 standard deviations
  CHECK(rng.uniform_int(1) == 0);
}

TEST_CASE("uniform01 lies in [0, 1) with mean 1/2") {
  Rng rng(5);
  double sum = 0;
  for (int i = 0; i < 100000; ++i) {
    const double u = rng.uniform01();
    REQUIRE(u >= 0.0);
    REQUIRE(u < 1.0);
    sum += u;
  }
  CHECK(sum / 100000 == doctest::Approx(0.5).epsilon(0.005));
}

TEST_CASE("partial_shuffle: every arrangement equally likely, nothing lost") {
  Rng rng(8);
  std::map<std::vector<int>, int> seen;
  for (int trial = 0; trial < 6000; ++trial) {
    std::vector<int> values{0, 1, 2};
    partial_shuffle(values, values.size(), rng);
    ++seen[values];
  }
  CHECK(seen.size() == 6);
  for (const auto& [order, count] : seen) CHECK(std::abs(count - 1000) < 150);  // 5 sigma
  std::vector<int> values{5, 6, 7, 8};
  partial_shuffle(values, 0, rng);
  CHECK(values == std::vector<int>{5, 6, 7, 8});
}
