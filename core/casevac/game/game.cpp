#include "casevac/game/game.h"

#include <array>

namespace casevac {
namespace {

constexpr std::array<std::string_view, 5> kStatusNames{"ongoing", "success", "captured", "failed",
                                                       "truncated"};

}  // namespace

std::string_view status_name(Status status) {
  return kStatusNames[static_cast<int>(status)];
}

std::string_view ending_name(Ending ending) {
  static constexpr std::array<std::string_view, 6> kNames{
      "success", "captured", "failed", "truncated", "infeasible", "solver_error"};
  return kNames[static_cast<int>(ending)];
}

Ending ending_of(Status status) {
  CASEVAC_ASSERT(status != Status::kOngoing);
  switch (status) {
    case Status::kSuccess:
      return Ending::kSuccess;
    case Status::kCaptured:
      return Ending::kCaptured;
    case Status::kFailed:
      return Ending::kFailed;
    default:
      return Ending::kTruncated;
  }
}

Rules default_rules(const Scenario& scenario) {
  Rules rules;
  rules.step_cap = scenario.step_cap();
  return rules;
}

Result<Ok> check_rules(const Scenario& scenario, const Rules& rules) {
  if (rules.step_cap && *rules.step_cap < 1) {
    return invalid_input("rules.step_cap: must be at least 1 (got " +
                         std::to_string(*rules.step_cap) + ")");
  }
  if (rules.shared_random_coin) {
    for (int k = 0; k < scenario.adversary_count(); ++k) {
      if (!scenario.patrol(k).is_loop()) {
        return invalid_input("rules.shared_random_coin: adversaries[" + std::to_string(k) +
                             "] does not patrol a simple loop, so it has no clockwise and "
                             "counterclockwise move to share a coin for");
      }
    }
  }
  return Ok{};
}

uint64_t hash_state(const State& state, uint64_t seed) {
  uint64_t h = seed;
  auto mix = [&h](uint64_t value, int bytes) {
    for (int i = 0; i < bytes; ++i) {
      h ^= (value >> (8 * i)) & 0xff;
      h *= 0x100000001b3ULL;
    }
  };
  mix(static_cast<uint16_t>(state.agent), 2);
  for (int k = 0; k < kMaxAdversaries; ++k) {
    const int16_t cell = state.adversaries[k];
    if (k < kHashedAdversarySlots || cell >= 0) mix(static_cast<uint16_t>(cell), 2);
  }
  mix(state.collected, 4);
  mix(static_cast<uint32_t>(state.t), 4);
  mix(static_cast<uint32_t>(state.score), 4);
  mix(static_cast<uint8_t>(state.status), 1);
  return h;
}

StepResult detail::many_adversaries_step(const Scenario& scenario, const Rules& rules,
                                         const State& state, int agent_cell, Rng& adversary_rng) {
  return sampled_step<kMaxAdversaries>(scenario, rules, state, agent_cell, adversary_rng);
}

State initial_state(const Scenario& scenario) {
  State state;
  state.agent = static_cast<int16_t>(scenario.start());
  for (int k = 0; k < scenario.adversary_count(); ++k) {
    state.adversaries[k] = static_cast<int16_t>(scenario.patrol(k).start());
  }
  return state;
}

std::vector<Outcome> next_state_distribution(const Scenario& scenario, const Rules& rules,
                                             const State& state, Action action) {
  CASEVAC_ASSERT(state.status == Status::kOngoing);
  const int agent_cell = scenario.move(state.agent, action);
  CASEVAC_ASSERT(agent_cell >= 0);
  std::vector<Outcome> outcomes;
  for_each_adversary_outcome(
      scenario, rules, state.adversaries, [&](const AdversaryCells& next, double probability) {
        outcomes.push_back({probability, resolve_step(scenario, rules, state, agent_cell, next)});
      });
  return outcomes;
}

}  // namespace casevac
