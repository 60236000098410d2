// The exact optimum as a method: plays the optimal policy of an ExactModel's solution.
#pragma once

#include "casevac/game/exact.h"
#include "casevac/game/method.h"

namespace casevac {

class OptimalMethod final : public Method {
 public:
  /// Both must outlive the method.
  OptimalMethod(const ExactModel& model, const ExactSolution& solution)
      : model_(&model), solution_(&solution) {}

  Action act(const State& state, Rng& rng) override;

 private:
  const ExactModel* model_;
  const ExactSolution* solution_;
};

}  // namespace casevac
