#include "casevac/learn/replay.h"

#include <numeric>

#include "casevac/game/check.h"

namespace casevac {

ReplayMemory::ReplayMemory(int capacity, int observation_size)
    : capacity_(capacity),
      observations_(observation_size, capacity),
      next_observations_(observation_size, capacity),
      actions_(capacity),
      rewards_(capacity),
      game_over_(capacity),
      next_actions_(capacity) {
  CASEVAC_ASSERT(capacity >= 1 && observation_size >= 1);
}

int ReplayMemory::slot(int i) const {
  CASEVAC_ASSERT(i >= 0 && i < size_);
  return (first_ + i) % capacity_;
}

void ReplayMemory::remember(const Eigen::Ref<const Eigen::VectorXf>& observation, int action,
                            float reward, const Eigen::Ref<const Eigen::VectorXf>& next_observation,
                            bool game_over, uint32_t next_actions) {
  int target;
  if (size_ < capacity_) {
    target = (first_ + size_++) % capacity_;
  } else {
    target = first_;  // overwrite the oldest
    first_ = (first_ + 1) % capacity_;
  }
  observations_.col(target) = observation;
  next_observations_.col(target) = next_observation;
  actions_[target] = action;
  rewards_[target] = reward;
  game_over_[target] = game_over ? 1 : 0;
  next_actions_[target] = next_actions;
}

void ReplayMemory::sample(int count, Rng& rng, std::vector<int>& out) const {
  CASEVAC_ASSERT(count >= 0 && count <= size_);
  out.resize(static_cast<size_t>(size_));
  std::iota(out.begin(), out.end(), 0);
  partial_shuffle(out, static_cast<size_t>(count), rng);
  out.resize(static_cast<size_t>(count));
}

}  // namespace casevac
