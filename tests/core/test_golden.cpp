// Golden trace hash (Box2D-style determinism test): random play on fixed scenarios and seeds must
// hash to the same constant natively and in WebAssembly under node. A change of this constant is
// a change of the game's behaviour or of the random streams: never update it casually.
#include "casevac/game/method.h"
#include "support.h"

using namespace casevac;

namespace {

uint64_t trace_hash(const Scenario& s, uint64_t seed, int games) {
  uint64_t hash = 0;
  casevac::testing::play_random_games(s, seed, games, 300,
                                      [&](const State&, Action a, const StepResult& r) {
                                        hash = hash_state(r.next, hash ^ static_cast<uint64_t>(a));
                                      });
  return hash;
}

}  // namespace

TEST_CASE("golden trace hash") {
  const uint64_t nine =
      trace_hash(casevac::testing::load_scenario("paper-9x9", Movement::kRandom), 2026, 200);
  const uint64_t ace = trace_hash(casevac::testing::load_scenario("ace"), 2026, 100);
  CHECK(nine == 0xf0da14243401adc6ULL);
  CHECK(ace == 0x93df3345fc01b81aULL);
}
