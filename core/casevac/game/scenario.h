// Scenarios: the grid, the UAV's start, exits, rewards (casualties) and patrolling adversaries.
//
// A `ScenarioSpec` is plain data, as read from or written to a scenario file (JSON, schema in
// README.md). `make_scenario` validates it once and derives the tables every method uses; a
// `Scenario` is immutable after that. Every validation error names the field and the problem,
// e.g. "adversaries[0].territory: cells are not connected: (1, 1) cannot reach (3, 3)".
//
// An adversary patrols a territory (a set of cells it never leaves). Movement per step:
//   clockwise / counterclockwise  the next cell of the territory's cycle (the territory must be a
//                                 simple loop), "clockwise" as seen with row 0 at the top;
//   random                        a uniform choice among the territory cells adjacent to the
//                                 current one (never staying): on a ring, each neighbour with 1/2.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "casevac/game/grid.h"
#include "casevac/game/result.h"
#include "casevac/game/route.h"

namespace casevac {

inline constexpr int kMinSize = 2;
inline constexpr int kMaxSize = 128;
inline constexpr int kMaxRewards = 32;  ///< a collected mask is 32 bits
inline constexpr int kMaxAdversaries = 16;
/// The largest magnitude of a scheme value or a reward's value: every sum a game or a method
/// forms of them (a score, a plan's objective, an expected return) stays far inside 32-bit
/// integers and is exact in doubles.
inline constexpr int kMaxRewardMagnitude = 1'000'000;

enum class Movement : uint8_t { kClockwise, kCounterclockwise, kRandom };
/// Every movement, in the enum's order.
inline constexpr std::array<Movement, 3> kMovements{Movement::kClockwise,
                                                    Movement::kCounterclockwise, Movement::kRandom};

/// "clockwise", "counterclockwise" or "random".
std::string_view movement_name(Movement movement);

/// The movement named `name`, if any.
std::optional<Movement> parse_movement(std::string_view name);

/// Rewards of one game step (the paper's defaults). A step pays exactly one of these.
struct RewardScheme {
  int step = -1;        ///< an ordinary move
  int reward = 200;     ///< default value of a reward (casualty) cell, paid on first entry
  int capture = -1000;  ///< ending the step on an adversary's cell
  int exit = 100;       ///< entering an exit after every reward was collected
};

struct RewardSpec {
  Cell cell;
  int value = 200;
};

struct AdversarySpec {
  Cell start;
  std::vector<Cell> territory;  ///< the patrol territory, start included
  Movement movement = Movement::kRandom;
};

struct ScenarioSpec {
  std::string name;
  std::string description;
  int size = 5;  ///< the grid is size x size
  Cell start;
  std::vector<Cell> exits;
  std::vector<RewardSpec> rewards;
  std::vector<AdversarySpec> adversaries;
  RewardScheme scheme;
  std::optional<int> step_cap;  ///< games are truncated after this many steps
};

/// One adversary's possible next cells and their probabilities (summing to 1).
struct AdversaryMoves {
  std::array<int16_t, 4> cells{};
  std::array<double, 4> probabilities{};
  int count = 0;
};

/// One adversary's patrol with its derived move tables (cells are grid indices).
class Patrol {
 public:
  Movement movement() const { return movement_; }
  int start() const { return start_; }
  /// Territory cells in ascending index order.
  const std::vector<int>& territory() const { return territory_; }
  /// Position of `cell` in territory(), or -1 outside the territory.
  int position(int cell) const { return position_[cell]; }
  /// True when the territory is a simple cycle (so clockwise/counterclockwise are defined).
  bool is_loop() const { return !loop_next_.empty(); }
  /// The next cell of a loop patrol turning clockwise (turn 0) or counterclockwise (turn 1): one
  /// table, so that a coin picks the direction without a branch.
  int loop_next(int turn, int cell) const { return loop_next_[cell][turn]; }
  int clockwise_next(int cell) const { return loop_next(0, cell); }
  int counterclockwise_next(int cell) const { return loop_next(1, cell); }
  /// Territory cells adjacent to `cell`, ascending.
  std::span<const int> neighbours(int cell) const { return neighbours_[cell]; }
  /// The exact distribution of the next cell from territory cell `cell` under the patrol's own
  /// movement: the one adversary model every simulation and forecast uses.
  const AdversaryMoves& moves(int cell) const { return moves_[cell]; }

 private:
  friend class ScenarioBuilder;
  Movement movement_ = Movement::kRandom;
  int start_ = 0;
  std::vector<int> territory_;
  std::vector<int> position_;
  std::vector<std::array<int, 2>> loop_next_;  // per cell: clockwise, counterclockwise successor
  std::vector<std::vector<int>> neighbours_;
  std::vector<AdversaryMoves> moves_;
};

class Scenario {
 public:
  const ScenarioSpec& spec() const { return spec_; }
  const std::string& name() const { return spec_.name; }
  const Grid& grid() const { return grid_; }
  int size() const { return grid_.size(); }
  int start() const { return start_; }
  const std::vector<int>& exits() const { return exits_; }
  bool is_exit(int cell) const { return is_exit_[cell] != 0; }
  int reward_count() const { return static_cast<int>(reward_cells_.size()); }
  int reward_cell(int reward) const { return reward_cells_[reward]; }
  /// Every reward's cell, in the file's order.
  const std::vector<int>& reward_cells() const { return reward_cells_; }
  int reward_value(int reward) const { return spec_.rewards[reward].value; }
  /// Index of the reward on `cell`, or -1.
  int reward_at(int cell) const { return reward_at_[cell]; }
  /// The collected-mask with every reward's bit set.
  uint32_t all_rewards() const {
    return static_cast<uint32_t>((uint64_t{1} << reward_count()) - 1);  // 32 rewards: every bit
  }
  int adversary_count() const { return adversary_count_; }
  const Patrol& patrol(int adversary) const { return patrols_[adversary]; }
  const RewardScheme& scheme() const { return spec_.scheme; }
  std::optional<int> step_cap() const { return spec_.step_cap; }
  /// True when some adversary moves at random.
  bool is_stochastic() const { return stochastic_; }
  /// The cell `action` leads to from `cell`, or -1 off the grid (a table lookup).
  int move(int cell, Action action) const {
    return moves_[static_cast<std::size_t>(cell) * kActionCount + static_cast<int>(action)];
  }
  /// The actions that stay on the grid from `cell` (a table lookup).
  uint8_t legal_actions(int cell) const { return legal_[cell]; }

 private:
  friend class ScenarioBuilder;
  ScenarioSpec spec_;
  Grid grid_;
  int start_ = 0;
  std::vector<int> exits_;
  std::vector<uint8_t> is_exit_;  // bytes, not vector<bool>: read on every step
  std::vector<int> reward_cells_;
  std::vector<int> reward_at_;
  std::vector<Patrol> patrols_;
  bool stochastic_ = false;
  int adversary_count_ = 0;  // patrols_.size(), read on every step
  std::vector<int> moves_;
  std::vector<uint8_t> legal_;
};

/// Ok when `size` is a supported grid size (kMinSize..kMaxSize), else the "size" field's error.
Result<Ok> check_grid_size(int size);

/// Reads a scenario file's JSON into a spec (syntax, fields and types; no semantic checks).
Result<ScenarioSpec> parse_scenario_spec(std::string_view json);

/// Validates a spec and derives its tables.
Result<Scenario> make_scenario(ScenarioSpec spec);

/// parse_scenario_spec followed by make_scenario.
Result<Scenario> parse_scenario(std::string_view json);

/// The spec as scenario-file JSON (territories as explicit cells), which parse_scenario reads back.
std::string scenario_to_json(const ScenarioSpec& spec);
/// The same scenario as the shortest JSON parse_scenario reads back as the same spec but for the
/// order of a ring's cells (defaults left out, a territory that is a ring as a ring, exits that
/// are the periphery as "periphery", no spaces): a share link's custom scenario.
std::string scenario_to_compact_json(const ScenarioSpec& spec);

/// The route that collects every reward (in any order) from the start and then enters an exit,
/// ignoring the adversaries: its length is that of an optimal game when they never get in the
/// way (exact up to kExactRouteCells rewards, route.h; beyond, `lower` bounds it).
Route shortest_route(const Scenario& scenario);

/// The same scenario with every adversary's movement replaced by `movement`.
Result<Scenario> with_movement(const Scenario& scenario, Movement movement);

/// The adversary keyword of the CLI's --adversary and the page: "scenario" (nullopt: each
/// adversary keeps its own movement) or a movement name; anything else is an error naming the
/// accepted words.
Result<std::optional<Movement>> parse_adversary(std::string_view keyword);

/// The scenario as played under an adversary keyword's choice (nullopt: unchanged).
Result<Scenario> with_adversary(const Scenario& scenario, std::optional<Movement> movement);

/// The adversaries' movement as outputs label a game: the movement they share, the different
/// ones joined by '+' in adversary order ("clockwise+random"), "none" without adversaries.
std::string movement_label(const Scenario& scenario);

}  // namespace casevac
