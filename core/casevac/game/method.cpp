#include "casevac/game/method.h"

namespace casevac {

Action RandomMethod::act(const State& state, Rng& rng) {
  return random_action(legal_action_mask(*scenario_, state), rng);
}

}  // namespace casevac
