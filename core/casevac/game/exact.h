// The exact model: the whole game as a finite Markov decision process, its optimum, and the exact
// value of any policy. It certifies every other method's result.
//
// A model state is (UAV cell, every adversary's cell, collected mask); its index is
//   (mask * J + joint adversary position) * cells + UAV cell,
// with J the product of the territory sizes. Finished games are not states: a transition into
// one is terminal (next = -1) and carries its status. The transitions are built once, from
// `next_state_distribution` (the function the simulator samples from).
//
// Values are the expected undiscounted total reward of a game, as the paper scores it. Without a
// step cap they come from Gauss-Seidel value iteration (the game is a stochastic shortest-path
// problem: every step costs, so endless play is worth -infinity and value iteration converges);
// with a step cap, time is part of the state and values come from backward induction over t.
//
// Size: states = cells x (product of the territory sizes) x 2^rewards, and each state has one
// transition per legal move and joint adversary outcome (1 per deterministic adversary, up to 4
// per random one, 2 for all of them under the shared coin). `exact_size` counts both, and the
// memory they take, before anything is allocated; `build` refuses a model whose memory exceeds
// ExactOptions::max_bytes (kLimitExceeded, naming the counts and the limit).
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "casevac/game/game.h"

namespace casevac {

/// The number of game states the exact model enumerates: collected masks x joint adversary
/// positions x cells (saturating at the largest uint64_t, as exact_size counts).
uint64_t game_state_count(const Scenario& scenario);

/// The model index of an ongoing game state (UAV on `agent`, adversaries on `adversaries`,
/// rewards `collected`): (collected * J + joint adversary position) * cells + agent.
int game_state_index(const Scenario& scenario, uint32_t collected, int agent,
                     const AdversaryCells& adversaries);

/// The memory estimate of an exact model: bytes per state (the transition offsets, values, the
/// solver's and the policy evaluation's work arrays), per transition (the table and the
/// evaluation's predecessor lists) and per state and step of a step cap (the time-dependent
/// policy).
inline constexpr uint64_t kExactBytesPerState = 128;
inline constexpr uint64_t kExactBytesPerTransition = 32;
inline constexpr uint64_t kExactBytesPerTimedState = 1;
/// The default memory limit, 1 GiB: what any machine and the page's WebAssembly memory can hold
/// (the command line raises it to half the machine's memory).
inline constexpr uint64_t kDefaultExactBytes = uint64_t{1} << 30;

/// Bounds on the exact computations.
struct ExactOptions {
  uint64_t max_bytes = kDefaultExactBytes;  ///< memory limit of a model (kLimitExceeded beyond)
  double tolerance = 1e-11;                 ///< value iteration stops when no value moves more
  int max_sweeps = 200'000;                 ///< kNotConverged beyond
};

/// The size of a game's exact model, counted without building it. Every count saturates at
/// UINT64_MAX instead of overflowing.
struct ExactSize {
  uint64_t states = 0;       ///< cells x product of the territory sizes x 2^rewards
  uint64_t transitions = 0;  ///< (state, legal move, adversary outcome) triples
  uint64_t horizon = 0;      ///< the step cap (0: none)
  uint64_t bytes = 0;        ///< the memory estimate (the kExactBytes* constants)
};

/// The size of the exact model of `scenario` under `rules`.
ExactSize exact_size(const Scenario& scenario, const Rules& rules);

/// Counts that saturate at kSaturated instead of overflowing (every size estimate before an
/// allocation counts with them).
inline constexpr uint64_t kSaturated = std::numeric_limits<uint64_t>::max();
uint64_t saturating_times(uint64_t a, uint64_t b);
uint64_t saturating_plus(uint64_t a, uint64_t b);
/// A saturating count as text: its digits, or "more than 18446744073709551615".
std::string count_text(uint64_t count);

/// A memory size as text: "512 bytes", "3.5 MiB", "1.0 GiB" ("more than 16 EiB" when saturated).
std::string memory_text(uint64_t bytes);

class ExactModel {
 public:
  struct Transition {
    int32_t next;  ///< next model state, or -1 when the game ends
    int32_t reward;
    double probability;
    Status status;   ///< of the next state
    uint8_t events;  ///< StepResult::events of the step (kEventCollected...)
  };

  /// Enumerates every state and transition. Fails for rules the model cannot represent (a score
  /// cutoff makes the score part of the state) or beyond the size limits.
  static Result<ExactModel> build(const Scenario& scenario, const Rules& rules,
                                  const ExactOptions& options = {});

  const Scenario& scenario() const { return scenario_; }
  const Rules& rules() const { return rules_; }
  int state_count() const { return state_count_; }
  /// The game's first state.
  int start() const { return start_; }
  /// The step cap, when the game has one (then values depend on t).
  std::optional<int> horizon() const { return rules_.step_cap; }

  /// The model state of an ongoing game state (t and score are not part of it).
  int index_of(const State& state) const;
  /// The game state of a model state, with t = 0 and score 0.
  State state_at(int index) const;

  bool legal(int state, Action action) const {
    return has_action(scenario_.legal_actions(state % cells_), action);
  }
  /// Outcomes of `action` in `state` (empty when the action is illegal).
  std::span<const Transition> transitions(int state, Action action) const {
    const std::size_t slot =
        static_cast<std::size_t>(state) * kActionCount + static_cast<int>(action);
    return {transitions_.data() + offsets_[slot], transitions_.data() + offsets_[slot + 1]};
  }
  std::size_t transition_count() const { return transitions_.size(); }

 private:
  ExactModel() = default;

  Scenario scenario_;
  Rules rules_;
  int cells_ = 0;
  int joint_positions_ = 0;
  int state_count_ = 0;
  int start_ = 0;
  std::vector<std::size_t> offsets_;
  std::vector<Transition> transitions_;
};

/// A policy over model states: `actions[s]` (or, with a horizon, `actions[t * states + s]`).
struct ExactPolicy {
  std::vector<Action> actions;
  bool time_dependent = false;
  Action at(int state, int t, int state_count) const {
    return time_dependent ? actions[static_cast<std::size_t>(t) * state_count + state]
                          : actions[state];
  }
};

struct ExactSolution {
  double expected_return = 0;      ///< optimal expected total reward from the start
  double success_probability = 0;  ///< of the optimal policy
  ExactPolicy policy;              ///< optimal; ties go to the lowest action id
  std::vector<double> values;      ///< optimal value of every state (at t = 0)
  int sweeps = 0;                  ///< value-iteration sweeps (or horizon steps)
};

/// The optimal expected return, its policy and that policy's success probability.
Result<ExactSolution> solve_optimum(const ExactModel& model, const ExactOptions& options = {});

/// A stationary policy is successful when it wins with probability at least this: Tables 1 and
/// 5's criterion (spec 3.4), and every scored unit's.
inline constexpr double kSuccessfulPolicy = 0.99;

struct PolicyEvaluation {
  /// Expected total reward from the start; -infinity when the game can go on forever.
  double expected_return = 0;
  double success_probability = 0;
  /// Probability that at least one reward is collected.
  double reward_probability = 0;
  /// Probability that the game ends (always 1 with a step cap, counting truncation as an end).
  double termination_probability = 0;
  bool always_terminates = false;  ///< the game ends with probability 1 from the start
};

/// Exact value of a stationary policy (one action per model state; each must be legal). Only
/// the states the policy can reach from the start are evaluated.
Result<PolicyEvaluation> evaluate_policy(const ExactModel& model, std::span<const Action> policy,
                                         const ExactOptions& options = {});

}  // namespace casevac
