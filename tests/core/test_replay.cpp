// The DQN's replay memory (spec 4.3): FIFO of the most recent transitions, uniform sampling
// without replacement.
#include <algorithm>
#include <set>

#include "casevac/learn/replay.h"
#include "support.h"

using namespace casevac;

namespace {

// Remembers transition k with observation (k, k), action k % 4, reward k, game over when k odd.
void remember(ReplayMemory& memory, int k) {
  const Eigen::VectorXf observation = Eigen::VectorXf::Constant(2, static_cast<float>(k));
  const Eigen::VectorXf next = Eigen::VectorXf::Constant(2, static_cast<float>(k + 1));
  memory.remember(observation, k % 4, static_cast<float>(k), next, k % 2 == 1);
}

}  // namespace

TEST_CASE("the replay memory keeps the most recent transitions, oldest first") {
  ReplayMemory memory(3, 2);
  CHECK(memory.size() == 0);
  remember(memory, 0);
  remember(memory, 1);
  CHECK(memory.size() == 2);
  CHECK(memory.reward(0) == 0.0f);
  for (int k = 2; k < 5; ++k) remember(memory, k);
  CHECK(memory.size() == 3);
  CHECK(memory.capacity() == 3);
  for (int i = 0; i < 3; ++i) {  // transitions 2, 3, 4
    CHECK(memory.reward(i) == static_cast<float>(i + 2));
    CHECK(memory.action(i) == (i + 2) % 4);
    CHECK(memory.game_over(i) == ((i + 2) % 2 == 1));
    CHECK(memory.observation(i)[1] == static_cast<float>(i + 2));
    CHECK(memory.next_observation(i)[0] == static_cast<float>(i + 3));
  }
}

TEST_CASE("replay sampling draws distinct transitions, every one equally often") {
  ReplayMemory memory(10, 2);
  for (int k = 0; k < 10; ++k) remember(memory, k);
  Rng rng(42);
  std::vector<int> drawn;
  std::vector<int> counts(10, 0);
  bool distinct = true;
  for (int trial = 0; trial < 10000; ++trial) {
    memory.sample(3, rng, drawn);
    REQUIRE(drawn.size() == 3);
    distinct = distinct && std::set<int>(drawn.begin(), drawn.end()).size() == 3;
    for (int i : drawn) {
      REQUIRE((i >= 0 && i < 10));
      ++counts[i];
    }
  }
  CHECK(distinct);  // without replacement
  // Each index is drawn with probability 3/10: 3000 +- 5 standard deviations (sqrt(2100) ~ 46).
  for (int count : counts) CHECK(std::abs(count - 3000) < 230);
  memory.sample(10, rng, drawn);  // the whole memory: a permutation
  std::sort(drawn.begin(), drawn.end());
  for (int i = 0; i < 10; ++i) CHECK(drawn[i] == i);
}

TEST_CASE("replay sampling of a partly filled memory stays within what was stored") {
  ReplayMemory memory(500, 2);
  for (int k = 0; k < 7; ++k) remember(memory, k);
  Rng rng(1);
  std::vector<int> drawn;
  memory.sample(7, rng, drawn);
  std::set<int> seen(drawn.begin(), drawn.end());
  CHECK(seen == std::set<int>{0, 1, 2, 3, 4, 5, 6});
}
