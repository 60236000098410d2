// Scenario validation and the derived tables (exits, reward lookup, patrol move tables).
#include "casevac/game/scenario.h"

#include <algorithm>
#include <array>
#include <limits>
#include <set>

namespace casevac {
namespace {

constexpr std::array<std::string_view, 3> kMovementNames{"clockwise", "counterclockwise", "random"};

Error field_error(const std::string& path, const std::string& problem) {
  return invalid_input(path + ": " + problem);
}

std::string grid_name(int size) {
  return std::to_string(size) + "x" + std::to_string(size);
}

// Checks that every cell is on the grid and none is listed twice.
Result<Ok> check_cells(const std::vector<Cell>& cells, const std::string& path, const Grid& grid,
                       bool indexed_paths) {
  std::set<Cell> seen;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const std::string where = indexed_paths ? path + "[" + std::to_string(i) + "]" : path;
    if (!grid.contains(cells[i])) {
      return field_error(where,
                         to_string(cells[i]) + " is off the " + grid_name(grid.size()) + " grid");
    }
    if (!seen.insert(cells[i]).second) {
      return field_error(where, to_string(cells[i]) + " is listed twice");
    }
  }
  return Ok{};
}

// Shoelace sum of a closed cell path with x = col, y = row (row 0 on top): positive means the
// path turns clockwise as seen on screen.
long long shoelace(const Grid& grid, const std::vector<int>& cycle) {
  long long sum = 0;
  for (std::size_t i = 0; i < cycle.size(); ++i) {
    const Cell a = grid.cell(cycle[i]);
    const Cell b = grid.cell(cycle[(i + 1) % cycle.size()]);
    sum += static_cast<long long>(a.col) * b.row - static_cast<long long>(b.col) * a.row;
  }
  return sum;
}

// Checks that a scheme value or a reward's value lies within +-kMaxRewardMagnitude.
Result<Ok> check_magnitude(int value, const std::string& path) {
  if (value >= -kMaxRewardMagnitude && value <= kMaxRewardMagnitude) return Ok{};
  return field_error(path, "must be between " + std::to_string(-kMaxRewardMagnitude) + " and " +
                               std::to_string(kMaxRewardMagnitude) + " (got " +
                               std::to_string(value) + ")");
}

}  // namespace

Result<Ok> check_grid_size(int size) {
  if (size >= kMinSize && size <= kMaxSize) return Ok{};
  return field_error("size", "must be between " + std::to_string(kMinSize) + " and " +
                                 std::to_string(kMaxSize) + " (got " + std::to_string(size) + ")");
}

Route shortest_route(const Scenario& scenario) {
  Route route =
      best_route(scenario.grid(), scenario.start(), scenario.reward_cells(), scenario.exits());
  if (scenario.reward_count() == 0 && scenario.is_exit(scenario.start())) {
    route.length = route.lower = 2;  // standing on an exit: leave and come back
  }
  return route;
}

std::string_view movement_name(Movement movement) {
  return kMovementNames[static_cast<int>(movement)];
}

std::optional<Movement> parse_movement(std::string_view name) {
  for (int i = 0; i < static_cast<int>(kMovementNames.size()); ++i) {
    if (kMovementNames[i] == name) return static_cast<Movement>(i);
  }
  return std::nullopt;
}

// Validates a spec step by step and fills in a Scenario's derived tables.
class ScenarioBuilder {
 public:
  explicit ScenarioBuilder(ScenarioSpec spec) { scenario_.spec_ = std::move(spec); }

  Result<Scenario> build() {
    CASEVAC_CHECK_OK(check_header());
    CASEVAC_CHECK_OK(check_exits());
    CASEVAC_CHECK_OK(check_rewards());
    const auto& adversaries = spec().adversaries;
    if (adversaries.size() > static_cast<std::size_t>(kMaxAdversaries)) {
      return field_error("adversaries", "at most " + std::to_string(kMaxAdversaries) +
                                            " adversaries are supported (got " +
                                            std::to_string(adversaries.size()) + ")");
    }
    for (std::size_t k = 0; k < adversaries.size(); ++k) {
      CASEVAC_TRY(Patrol patrol,
                  build_patrol(adversaries[k], "adversaries[" + std::to_string(k) + "]"));
      scenario_.patrols_.push_back(std::move(patrol));
    }
    scenario_.adversary_count_ = static_cast<int>(scenario_.patrols_.size());
    CASEVAC_CHECK_OK(check_step_cap());
    fill_tables();
    return std::move(scenario_);
  }

 private:
  const ScenarioSpec& spec() const { return scenario_.spec_; }
  const Grid& grid() const { return scenario_.grid_; }

  Result<Ok> check_header() {
    if (spec().name.empty()) return field_error("name", "must not be empty");
    CASEVAC_CHECK_OK(check_grid_size(spec().size));
    scenario_.grid_ = Grid(spec().size);
    if (!grid().contains(spec().start)) {
      return field_error(
          "start", to_string(spec().start) + " is off the " + grid_name(spec().size) + " grid");
    }
    scenario_.start_ = grid().index(spec().start);
    const RewardScheme& scheme = spec().scheme;
    for (const auto& [field, value] : {std::pair{"step", scheme.step},
                                       {"reward", scheme.reward},
                                       {"capture", scheme.capture},
                                       {"exit", scheme.exit}}) {
      CASEVAC_CHECK_OK(check_magnitude(value, std::string("scheme.") + field));
    }
    if (spec().scheme.step >= 0) {
      return field_error("scheme.step", "must be negative (got " +
                                            std::to_string(spec().scheme.step) +
                                            "): otherwise endless wandering pays");
    }
    // An exit that pays less than a step makes a game worth wandering through for as many steps
    // as the difference: the exact model's value iteration would take that many sweeps.
    if (scheme.exit < scheme.step) {
      return field_error("scheme.exit", "must be at least scheme.step (" +
                                            std::to_string(scheme.step) + ") (got " +
                                            std::to_string(scheme.exit) +
                                            "): otherwise wandering beats leaving");
    }
    return Ok{};
  }

  Result<Ok> check_exits() {
    if (spec().exits.empty()) return field_error("exits", "must list at least one cell");
    CASEVAC_CHECK_OK(check_cells(spec().exits, "exits", grid(), true));
    scenario_.is_exit_.assign(grid().cell_count(), 0);
    for (Cell cell : spec().exits) {
      scenario_.exits_.push_back(grid().index(cell));
      scenario_.is_exit_[grid().index(cell)] = 1;
    }
    return Ok{};
  }

  Result<Ok> check_rewards() {
    const auto& rewards = spec().rewards;
    if (rewards.size() > static_cast<std::size_t>(kMaxRewards)) {
      return field_error("rewards", "at most " + std::to_string(kMaxRewards) +
                                        " rewards are supported (got " +
                                        std::to_string(rewards.size()) + ")");
    }
    std::vector<Cell> cells;
    for (const RewardSpec& reward : rewards) cells.push_back(reward.cell);
    scenario_.reward_at_.assign(grid().cell_count(), -1);
    for (std::size_t i = 0; i < rewards.size(); ++i) {
      const std::string path = "rewards[" + std::to_string(i) + "]";
      CASEVAC_CHECK_OK(check_cells({rewards[i].cell}, path + ".cell", grid(), false));
      const int cell = grid().index(rewards[i].cell);
      if (scenario_.reward_at_[cell] >= 0) {
        return field_error(path + ".cell", to_string(rewards[i].cell) + " is listed twice");
      }
      if (scenario_.is_exit_[cell]) {
        return field_error(path + ".cell", to_string(rewards[i].cell) + " is an exit");
      }
      if (cell == scenario_.start_) {
        return field_error(path + ".cell", to_string(rewards[i].cell) + " is the UAV's start");
      }
      if (rewards[i].value <= 0) {
        return field_error(path + ".value",
                           "must be positive (got " + std::to_string(rewards[i].value) + ")");
      }
      CASEVAC_CHECK_OK(check_magnitude(rewards[i].value, path + ".value"));
      scenario_.reward_at_[cell] = static_cast<int>(i);
      scenario_.reward_cells_.push_back(cell);
    }
    return Ok{};
  }

  Result<Patrol> build_patrol(const AdversarySpec& adversary, const std::string& path) {
    const std::string territory_path = path + ".territory";
    if (adversary.territory.size() < 2) {
      return field_error(territory_path, "needs at least 2 cells (an adversary never stays put)");
    }
    CASEVAC_CHECK_OK(check_cells(adversary.territory, territory_path, grid(), false));
    Patrol patrol;
    patrol.movement_ = adversary.movement;
    patrol.position_.assign(grid().cell_count(), -1);
    for (Cell cell : adversary.territory) {
      const int index = grid().index(cell);
      if (scenario_.reward_at_[index] >= 0) {
        return field_error(territory_path, to_string(cell) + " holds a reward");
      }
      if (scenario_.is_exit_[index]) {
        return field_error(territory_path, to_string(cell) + " is an exit");
      }
      patrol.territory_.push_back(index);
    }
    std::sort(patrol.territory_.begin(), patrol.territory_.end());
    for (std::size_t i = 0; i < patrol.territory_.size(); ++i) {
      patrol.position_[patrol.territory_[i]] = static_cast<int>(i);
    }
    fill_neighbours(patrol);
    CASEVAC_CHECK_OK(check_connected(patrol, territory_path));
    if (!grid().contains(adversary.start) || patrol.position_[grid().index(adversary.start)] < 0) {
      return field_error(path + ".start", to_string(adversary.start) + " is not in its territory");
    }
    patrol.start_ = grid().index(adversary.start);
    if (patrol.start_ == scenario_.start_) {
      return field_error(path + ".start", to_string(adversary.start) + " is the UAV's start");
    }
    CASEVAC_CHECK_OK(fill_loop(patrol, path + ".movement"));
    fill_moves(patrol);
    return patrol;
  }

  void fill_neighbours(Patrol& patrol) const {
    patrol.neighbours_.assign(grid().cell_count(), {});
    for (int cell : patrol.territory_) {
      for (Action a : kActions) {
        const int next = grid().move(cell, a);
        if (next >= 0 && patrol.position_[next] >= 0) patrol.neighbours_[cell].push_back(next);
      }
      std::sort(patrol.neighbours_[cell].begin(), patrol.neighbours_[cell].end());
    }
  }

  void fill_moves(Patrol& patrol) const {
    patrol.moves_.assign(grid().cell_count(), {});
    for (int cell : patrol.territory_) {
      AdversaryMoves& moves = patrol.moves_[cell];
      if (patrol.movement_ == Movement::kRandom) {
        moves.count = static_cast<int>(patrol.neighbours_[cell].size());
        for (int i = 0; i < moves.count; ++i) {
          moves.cells[i] = static_cast<int16_t>(patrol.neighbours_[cell][i]);
          moves.probabilities[i] = 1.0 / moves.count;
        }
      } else {
        const bool clockwise = patrol.movement_ == Movement::kClockwise;
        moves.cells[0] = static_cast<int16_t>(clockwise ? patrol.clockwise_next(cell)
                                                        : patrol.counterclockwise_next(cell));
        moves.probabilities[0] = 1.0;
        moves.count = 1;
      }
    }
  }

  Result<Ok> check_connected(const Patrol& patrol, const std::string& path) const {
    std::vector<bool> reached(grid().cell_count(), false);
    std::vector<int> frontier{patrol.territory_.front()};
    reached[frontier.front()] = true;
    while (!frontier.empty()) {
      const int cell = frontier.back();
      frontier.pop_back();
      for (int next : patrol.neighbours_[cell]) {
        if (!reached[next]) {
          reached[next] = true;
          frontier.push_back(next);
        }
      }
    }
    for (int cell : patrol.territory_) {
      if (!reached[cell]) {
        return field_error(
            path, "cells are not connected: " + to_string(grid().cell(patrol.territory_.front())) +
                      " cannot reach " + to_string(grid().cell(cell)));
      }
    }
    return Ok{};
  }

  // Orders a simple-loop territory clockwise; other territories only allow random movement.
  Result<Ok> fill_loop(Patrol& patrol, const std::string& path) const {
    const auto offending =
        std::find_if(patrol.territory_.begin(), patrol.territory_.end(),
                     [&](int cell) { return patrol.neighbours_[cell].size() != 2; });
    if (offending != patrol.territory_.end()) {
      if (patrol.movement_ == Movement::kRandom) return Ok{};
      return field_error(path, std::string(movement_name(patrol.movement_)) +
                                   " needs a territory that is a simple loop, but " +
                                   to_string(grid().cell(*offending)) + " touches " +
                                   std::to_string(patrol.neighbours_[*offending].size()) +
                                   " other territory cells, not 2");
    }
    std::vector<int> cycle{patrol.start_};
    int previous = -1;
    int current = patrol.start_;
    while (true) {
      const auto& next = patrol.neighbours_[current];
      const int step = next[0] != previous ? next[0] : next[1];
      if (step == patrol.start_) break;
      cycle.push_back(step);
      previous = current;
      current = step;
    }
    if (shoelace(grid(), cycle) < 0) std::reverse(cycle.begin() + 1, cycle.end());
    patrol.loop_next_.assign(grid().cell_count(), {-1, -1});
    for (std::size_t i = 0; i < cycle.size(); ++i) {
      const int next = cycle[(i + 1) % cycle.size()];
      patrol.loop_next_[cycle[i]][0] = next;
      patrol.loop_next_[next][1] = cycle[i];
    }
    return Ok{};
  }

  // Tables the game's inner loop reads instead of recomputing.
  void fill_tables() {
    Scenario& s = scenario_;
    s.stochastic_ = std::any_of(s.patrols_.begin(), s.patrols_.end(),
                                [](const Patrol& p) { return p.movement() == Movement::kRandom; });
    s.moves_.resize(static_cast<std::size_t>(grid().cell_count()) * kActionCount);
    s.legal_.resize(grid().cell_count());
    for (int cell = 0; cell < grid().cell_count(); ++cell) {
      for (Action a : kActions) {
        s.moves_[static_cast<std::size_t>(cell) * kActionCount + static_cast<int>(a)] =
            grid().move(cell, a);
      }
      s.legal_[cell] = grid().legal_action_mask(cell);
    }
  }

  Result<Ok> check_step_cap() const {
    if (!spec().step_cap) return Ok{};
    const int cap = *spec().step_cap;
    if (cap < 1)
      return field_error("step_cap", "must be at least 1 (got " + std::to_string(cap) + ")");
    const int route = shortest_route(scenario_).lower;
    if (route > cap) {
      return field_error("step_cap",
                         "the exit is unreachable: collecting every reward and "
                         "exiting takes at least " +
                             std::to_string(route) + " steps, the cap is " + std::to_string(cap));
    }
    return Ok{};
  }

  Scenario scenario_;
};

Result<Scenario> make_scenario(ScenarioSpec spec) {
  return ScenarioBuilder(std::move(spec)).build();
}

Result<Scenario> parse_scenario(std::string_view json) {
  CASEVAC_TRY(ScenarioSpec spec, parse_scenario_spec(json));
  return make_scenario(std::move(spec));
}

Result<Scenario> with_movement(const Scenario& scenario, Movement movement) {
  ScenarioSpec spec = scenario.spec();
  for (AdversarySpec& adversary : spec.adversaries) adversary.movement = movement;
  return make_scenario(std::move(spec));
}

Result<std::optional<Movement>> parse_adversary(std::string_view keyword) {
  if (keyword == "scenario") return std::optional<Movement>();
  if (const auto movement = parse_movement(keyword)) return std::optional<Movement>(*movement);
  return invalid_input("adversary: unknown movement " + in_quotes(keyword) +
                       " (expected scenario, clockwise, counterclockwise or random)");
}

Result<Scenario> with_adversary(const Scenario& scenario, std::optional<Movement> movement) {
  if (!movement) return scenario;
  return with_movement(scenario, *movement);
}

std::string movement_label(const Scenario& scenario) {
  std::string label;
  for (int k = 0; k < scenario.adversary_count(); ++k) {
    const std::string name(movement_name(scenario.patrol(k).movement()));
    if (label.find(name) == std::string::npos) label += (label.empty() ? "" : "+") + name;
  }
  return label.empty() ? "none" : label;
}

}  // namespace casevac
