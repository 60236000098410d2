// The game rules: one step of the UAV and the adversaries.
//
// A step: the UAV moves to a neighbouring cell (it may not stay or leave the grid), then every
// adversary moves within its territory. Then, in this order:
//   capture   the UAV ends the step on an adversary's cell (swaps are not captures; the UAV may
//             enter an adversary's current cell if it moves away): capture reward, game over;
//   reward    first entry into a reward cell: its value (instead of the step reward);
//   exit      entering an exit with every reward collected: exit reward, game won; before all
//             rewards, the `Rules::early_exit` variant applies (default: an ordinary step);
//   step      otherwise the step reward.
// The game is `terminated` when won, captured or lost; `truncated` when a step cap cuts it off.
//
// The adversary model is explicit: `for_each_adversary_outcome` lists the exact joint
// distribution of the adversaries' next cells. The simulator (`step`) samples from it and the
// exact model (`next_state_distribution`, value iteration, policy evaluation, the planner's
// forecast) enumerates it, so they cannot disagree.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <utility>
#include <vector>

#include "casevac/game/check.h"
#include "casevac/game/rng.h"
#include "casevac/game/scenario.h"

namespace casevac {

enum class Status : uint8_t {
  kOngoing,
  kSuccess,    ///< exited with every reward (or an early exit that counts as success)
  kCaptured,   ///< ended a step on an adversary's cell
  kFailed,     ///< lost without capture (early exit as loss, score cutoff)
  kTruncated,  ///< cut off by the step cap
};

/// "ongoing", "success", "captured", "failed" or "truncated".
std::string_view status_name(Status status);

/// How a game a unit played ended: the game's ends (its terminal statuses), and the planner's
/// two ways out of a game it cannot go on with. One spelling for every method and front end.
enum class Ending : uint8_t {
  kSuccess,  ///< exited with every reward (or early where a rule counts that a success)
  kCaptured,
  kFailed,       ///< lost without a capture (an early exit as a loss, a score cutoff)
  kTruncated,    ///< cut off by a step cap
  kInfeasible,   ///< the planner's model of a step had no solution (O4)
  kSolverError,  ///< the solver failed, or stopped without a plan
};

/// "success", "captured", "failed", "truncated", "infeasible" or "solver_error" (a terminal
/// status's name is its ending's).
std::string_view ending_name(Ending ending);

/// The ending of a game that reached terminal (or truncated) status `status`.
Ending ending_of(Status status);

/// What entering an exit before every reward is collected does.
enum class EarlyExit : uint8_t {
  kContinue,      ///< an ordinary step; the game goes on (the paper's rule)
  kEndAsLoss,     ///< the game ends as a loss (DQN random files, spec D5)
  kEndAsSuccess,  ///< the game ends as a success (online-optimization code, spec O10)
};

/// Rule variants; the defaults are the paper's game. Methods' profiles set the switches their
/// reference code needs.
struct Rules {
  EarlyExit early_exit = EarlyExit::kContinue;
  /// An early exit that ends the game pays the exit reward instead of the step reward (D5).
  bool early_exit_pays_exit = false;
  /// Games are truncated after this many steps.
  std::optional<int> step_cap;
  /// The game is lost as soon as the score drops below this value (DQN `min_reward`, spec 4.1).
  std::optional<int> lose_below_score;
  /// Random adversaries on loops share one coin per step: all clockwise or all counterclockwise
  /// (tabular code, spec E3).
  bool shared_random_coin = false;
  friend bool operator==(const Rules&, const Rules&) = default;
};

/// The paper's rules with the scenario's own step cap.
Rules default_rules(const Scenario& scenario);

/// Checks that `rules` can be applied to `scenario`.
Result<Ok> check_rules(const Scenario& scenario, const Rules& rules);

/// Adversary cells; entries past Scenario::adversary_count() are -1.
using AdversaryCells = std::array<int16_t, kMaxAdversaries>;
/// Every entry -1: no adversary.
inline constexpr AdversaryCells kNoAdversaries = [] {
  AdversaryCells cells{};
  cells.fill(-1);
  return cells;
}();

/// A game's state. The adversary cells come last: a step reads and writes the other fields and
/// the first few adversaries, 24 bytes together.
struct State {
  int16_t agent = 0;
  Status status = Status::kOngoing;
  uint32_t collected = 0;  ///< bit r set when reward r was collected
  int32_t t = 0;           ///< steps taken
  int32_t score = 0;       ///< undiscounted total reward so far
  AdversaryCells adversaries = kNoAdversaries;
  friend bool operator==(const State&, const State&) = default;
};

/// `to = from` for two states of one game (adversaries past `adversary_count` are -1 in both),
/// one field at a time. For a state a step has just built: a whole-struct copy is compiled to
/// 16-byte loads over the step's fresh narrow stores, which the CPU cannot forward, and that
/// stall cost the episode loop a fifth of a tabular trial's time (measured).
inline void assign_fields(State& to, const State& from, int adversary_count);

/// A hash of every field of a state (FNV-1a; the same natively and in WebAssembly). The
/// adversary slots hashed are the first kHashedAdversarySlots, used or not (-1), as when a state
/// held four, and any later one that holds an adversary: a game's hashes do not depend on
/// kMaxAdversaries.
uint64_t hash_state(const State& state, uint64_t seed = 0xcbf29ce484222325ULL);
inline constexpr int kHashedAdversarySlots = 4;

/// The start of a game: UAV and adversaries on their start cells, nothing collected.
State initial_state(const Scenario& scenario);

/// Bit a set when action a keeps the UAV on the grid.
inline uint8_t legal_action_mask(const Scenario& scenario, const State& state) {
  return scenario.legal_actions(state.agent);
}

inline constexpr uint8_t kEventCollected = 1;  ///< a reward was collected
inline constexpr uint8_t kEventCaptured = 2;
inline constexpr uint8_t kEventExited = 4;     ///< entered an exit that ended the game
inline constexpr uint8_t kEventEarlyExit = 8;  ///< entered an exit with rewards left

struct StepResult {
  State next;
  int reward = 0;
  bool terminated = false;
  bool truncated = false;
  uint8_t events = 0;
};

struct Outcome {
  double probability = 1.0;
  StepResult result;
};

/// One adversary's possible next cells from `cell` under its own movement (probabilities sum
/// to 1), ignoring the shared coin.
inline const AdversaryMoves& adversary_moves(const Patrol& patrol, int cell) {
  return patrol.moves(cell);
}

/// True when the step's adversary outcome is one shared coin (spec E3).
inline bool shares_random_coin(const Scenario& scenario, const Rules& rules) {
  return rules.shared_random_coin && scenario.is_stochastic();
}

/// The adversaries' next cells from `now` when random loop patrols share one coin (spec E3):
/// coin 0 turns every random adversary clockwise, coin 1 counterclockwise (the tabular code's
/// order); the others follow their own direction.
AdversaryCells shared_coin_outcome(const Scenario& scenario, const AdversaryCells& now, int coin);

/// Calls visit(next_cells, probability) for every joint outcome of the adversaries' next move
/// from `now`, in a fixed order. Probabilities sum to 1.
template <class Visit>
void for_each_adversary_outcome(const Scenario& scenario, const Rules& rules,
                                const AdversaryCells& now, Visit&& visit);

/// The exact distribution of the step's outcomes (the state must be ongoing, the action legal).
std::vector<Outcome> next_state_distribution(const Scenario& scenario, const Rules& rules,
                                             const State& state, Action action);

/// One simulated step, sampling the adversaries from `adversary_rng` (one draw per step when any
/// adversary is random, none otherwise). The state must be ongoing, the action legal.
StepResult step(const Scenario& scenario, const Rules& rules, const State& state, Action action,
                Rng& adversary_rng);

/// The step's result once the UAV has entered `agent_cell` and the adversaries `adversaries`.
/// (Inline with `step`: a learner's loop runs it hundreds of millions of times per trial.)
StepResult resolve_step(const Scenario& scenario, const Rules& rules, const State& state,
                        int agent_cell, const AdversaryCells& adversaries);

// ---------------------------------------------------------------------------------------------

namespace detail {

// The step's hot path is a template over the adversary slots it handles, Slots: the game's
// adversaries fit in the first Slots entries of AdversaryCells and the others stay -1. A game
// with up to kFewAdversaries runs with Slots = 4: its cells fit one 8-byte register, the loops
// over them unroll, and a copy is one 8-byte move, as when a state held four slots; with the
// 16-slot arrays throughout, a deterministic tabular trial ran at half its steps per second
// (measured), its adversary arrays written two bytes at a time and copied 16 bytes at a time,
// which the CPU cannot forward.
inline constexpr int kFewAdversaries = 4;
template <int Slots>
using SlotCells = std::array<int16_t, Slots>;

template <int Slots>
SlotCells<Slots> first_slots(const AdversaryCells& cells) {
  SlotCells<Slots> out;
  std::copy_n(cells.begin(), Slots, out.begin());
  return out;
}

template <int Slots>
SlotCells<Slots> coin_cells(const Scenario& scenario, const SlotCells<Slots>& now, int coin) {
  const int count = std::min(scenario.adversary_count(), Slots);  // a bound the optimiser can see
  SlotCells<Slots> next = now;  // the entries past the count stay -1
  for (int k = 0; k < count; ++k) {
    const Patrol& patrol = scenario.patrol(k);
    const int fixed_turn = patrol.movement() == Movement::kClockwise ? 0 : 1;
    const int turn = patrol.movement() == Movement::kRandom ? coin : fixed_turn;
    next[k] = static_cast<int16_t>(patrol.loop_next(turn, now[k]));
  }
  return next;
}

template <int Slots, class Visit>
[[gnu::always_inline]] inline void for_each_outcome(const Scenario& scenario, const Rules& rules,
                                                    const SlotCells<Slots>& now, Visit&& visit) {
  const int count = std::min(scenario.adversary_count(), Slots);  // a bound for the optimiser
  if (shares_random_coin(scenario, rules)) {
    for (int coin = 0; coin < 2; ++coin) {
      visit(static_cast<const SlotCells<Slots>&>(coin_cells<Slots>(scenario, now, coin)), 0.5);
    }
    return;
  }
  SlotCells<Slots> next = first_slots<Slots>(kNoAdversaries);
  std::array<const AdversaryMoves*, Slots> moves{};
  for (int k = 0; k < count; ++k) moves[k] = &adversary_moves(scenario.patrol(k), now[k]);
  std::array<int, Slots> choice{};  // mixed-radix counter, adversary 0 fastest
  while (true) {
    double probability = 1.0;
    for (int k = 0; k < count; ++k) {
      next[k] = moves[k]->cells[choice[k]];
      probability *= moves[k]->probabilities[choice[k]];
    }
    visit(static_cast<const SlotCells<Slots>&>(next), probability);
    int k = 0;
    while (k < count && ++choice[k] == moves[k]->count) choice[k++] = 0;
    if (k == count) return;
  }
}

template <int Slots>
[[gnu::always_inline]] inline StepResult resolve(const Scenario& scenario, const Rules& rules,
                                                 const State& state, int agent_cell,
                                                 const SlotCells<Slots>& adversaries) {
  const RewardScheme& scheme = scenario.scheme();
  StepResult result;
  State& next = result.next;  // its adversaries: every slot -1
  next.agent = static_cast<int16_t>(agent_cell);
  std::copy(adversaries.begin(), adversaries.end(), next.adversaries.begin());
  next.collected = state.collected;
  next.t = state.t + 1;
  next.score = state.score;
  next.status = state.status;
  const int reward_index = scenario.reward_at(agent_cell);
  bool met = false;
  for (int k = 0; k < std::min(scenario.adversary_count(), Slots); ++k) {
    met = met || adversaries[k] == agent_cell;
  }
  if (met) {
    result.reward = scheme.capture;
    next.status = Status::kCaptured;
    result.events |= kEventCaptured;
  } else if (reward_index >= 0 && !(state.collected & (1u << reward_index))) {
    result.reward = scenario.reward_value(reward_index);
    next.collected |= 1u << reward_index;
    result.events |= kEventCollected;
  } else if (scenario.is_exit(agent_cell) && state.collected == scenario.all_rewards()) {
    result.reward = scheme.exit;
    next.status = Status::kSuccess;
    result.events |= kEventExited;
  } else if (scenario.is_exit(agent_cell)) {
    result.events |= kEventEarlyExit;
    result.reward = scheme.step;
    if (rules.early_exit != EarlyExit::kContinue) {
      next.status = rules.early_exit == EarlyExit::kEndAsLoss ? Status::kFailed : Status::kSuccess;
      result.events |= kEventExited;
      if (rules.early_exit_pays_exit) result.reward = scheme.exit;
    }
  } else {
    result.reward = scheme.step;
  }
  // A score saturates instead of wrapping: with scheme values within kMaxRewardMagnitude it
  // takes over 2,000 steps of the largest step cost to reach 2^31.
  if (__builtin_add_overflow(state.score, result.reward, &next.score)) {
    next.score = result.reward < 0 ? std::numeric_limits<int32_t>::min()
                                   : std::numeric_limits<int32_t>::max();
  }
  if (next.status == Status::kOngoing && rules.lose_below_score &&
      next.score < *rules.lose_below_score) {
    next.status = Status::kFailed;
  }
  result.terminated = next.status != Status::kOngoing;
  if (!result.terminated && rules.step_cap && next.t >= *rules.step_cap) {
    next.status = Status::kTruncated;
    result.truncated = true;
  }
  return result;
}

template <int Slots>
[[gnu::always_inline]] inline StepResult sampled_step(const Scenario& scenario, const Rules& rules,
                                                      const State& state, int agent_cell,
                                                      Rng& adversary_rng) {
  const SlotCells<Slots> now = first_slots<Slots>(state.adversaries);
  const double u = scenario.is_stochastic() ? adversary_rng.uniform01() : 0.0;
  if (shares_random_coin(scenario, rules)) {
    // The coin's two outcomes have probability 0.5 each, coin 0 first: the sampling below, direct.
    const int coin = u < 0.5 ? 0 : 1;
    return resolve<Slots>(scenario, rules, state, agent_cell,
                          coin_cells<Slots>(scenario, now, coin));
  }
  double cumulative = 0.0;
  bool chosen = false;
  SlotCells<Slots> sampled;
  for_each_outcome<Slots>(scenario, rules, now,
                          [&](const SlotCells<Slots>& next, double probability) {
                            if (chosen) return;
                            sampled = next;  // the last outcome absorbs rounding
                            cumulative += probability;
                            chosen = u < cumulative;
                          });
  return resolve<Slots>(scenario, rules, state, agent_cell, sampled);
}

/// sampled_step over every slot, out of line: the few-adversary path stays small where it is
/// inlined.
StepResult many_adversaries_step(const Scenario& scenario, const Rules& rules, const State& state,
                                 int agent_cell, Rng& adversary_rng);

}  // namespace detail

inline void assign_fields(State& to, const State& from, int adversary_count) {
  static_assert(sizeof(State) == 16 + 2 * kMaxAdversaries,
                "assign_fields copies every field of State");
  to.agent = from.agent;
  if (adversary_count <= detail::kFewAdversaries) {
    std::copy_n(from.adversaries.begin(), detail::kFewAdversaries, to.adversaries.begin());
  } else {
    to.adversaries = from.adversaries;
  }
  to.collected = from.collected;
  to.t = from.t;
  to.score = from.score;
  to.status = from.status;
}

inline AdversaryCells shared_coin_outcome(const Scenario& scenario, const AdversaryCells& now,
                                          int coin) {
  return detail::coin_cells<kMaxAdversaries>(scenario, now, coin);
}

template <class Visit>
void for_each_adversary_outcome(const Scenario& scenario, const Rules& rules,
                                const AdversaryCells& now, Visit&& visit) {
  detail::for_each_outcome<kMaxAdversaries>(scenario, rules, now, std::forward<Visit>(visit));
}

inline StepResult resolve_step(const Scenario& scenario, const Rules& rules, const State& state,
                               int agent_cell, const AdversaryCells& adversaries) {
  return detail::resolve<kMaxAdversaries>(scenario, rules, state, agent_cell, adversaries);
}

[[gnu::always_inline]] inline StepResult step(const Scenario& scenario, const Rules& rules,
                                              const State& state, Action action,
                                              Rng& adversary_rng) {
  CASEVAC_ASSERT(state.status == Status::kOngoing);
  const int agent_cell = scenario.move(state.agent, action);
  CASEVAC_ASSERT(agent_cell >= 0);
  if (scenario.adversary_count() > detail::kFewAdversaries) {
    return detail::many_adversaries_step(scenario, rules, state, agent_cell, adversary_rng);
  }
  return detail::sampled_step<detail::kFewAdversaries>(scenario, rules, state, agent_cell,
                                                       adversary_rng);
}

}  // namespace casevac
