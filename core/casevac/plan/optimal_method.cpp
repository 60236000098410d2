#include "casevac/plan/optimal_method.h"

namespace casevac {

Action OptimalMethod::act(const State& state, Rng& /*rng*/) {
  return solution_->policy.at(model_->index_of(state), state.t, model_->state_count());
}

}  // namespace casevac
