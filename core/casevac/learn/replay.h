// The DQN's replay memory (Zafrany's `Experience`, spec 4.3): a FIFO of the most recent
// transitions (observation, action, reward, next observation, game over, and the actions the
// target's max may use in the next state), the oldest dropped when a new one arrives at
// capacity. Training draws distinct transitions uniformly at random (without replacement).
// Actions are the network's output indices; nothing here knows the game.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "casevac/game/rng.h"

namespace casevac {

class ReplayMemory {
 public:
  ReplayMemory() = default;
  /// An empty memory of `capacity` (>= 1) transitions of observations of `observation_size`.
  ReplayMemory(int capacity, int observation_size);

  int capacity() const { return capacity_; }
  int size() const { return size_; }
  int observation_size() const { return static_cast<int>(observations_.rows()); }

  /// Appends a transition, dropping the oldest one when the memory is full. Bit a of
  /// `next_actions` is set when output a counts in the next state's max (default: all).
  void remember(const Eigen::Ref<const Eigen::VectorXf>& observation, int action, float reward,
                const Eigen::Ref<const Eigen::VectorXf>& next_observation, bool game_over,
                uint32_t next_actions = ~0u);

  /// Sets `out` to `count` (<= size()) distinct indices of transitions, every such subset
  /// equally likely, in random order. Reuses out's storage.
  void sample(int count, Rng& rng, std::vector<int>& out) const;

  /// Transition i, 0 being the oldest still held.
  auto observation(int i) const { return observations_.col(slot(i)); }
  auto next_observation(int i) const { return next_observations_.col(slot(i)); }
  int action(int i) const { return actions_[slot(i)]; }
  float reward(int i) const { return rewards_[slot(i)]; }
  bool game_over(int i) const { return game_over_[slot(i)] != 0; }
  uint32_t next_actions(int i) const { return next_actions_[slot(i)]; }

 private:
  int slot(int i) const;

  int capacity_ = 0;
  int size_ = 0;
  int first_ = 0;  ///< the slot of the oldest transition
  Eigen::MatrixXf observations_;
  Eigen::MatrixXf next_observations_;
  std::vector<int> actions_;
  std::vector<float> rewards_;
  std::vector<char> game_over_;
  std::vector<uint32_t> next_actions_;
};

}  // namespace casevac
