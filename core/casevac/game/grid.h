// The square grid the game is played on.
//
//        col 0   1   2   3   4
//   row 0  S . . . .        Cells are (row, col), 0-based, row 0 at the top; internally a cell
//       1  . a a a .        is the index row * size + col. Moves are the four neighbours: up,
//       2  . a R a .        right, down, left (ids 0-3, the tabular code's ids). Nobody may stay
//       3  . a a a .        in place and nothing leaves the grid.
//       4  . . . . E
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace casevac {

struct Cell {
  int row = 0;
  int col = 0;
  friend auto operator<=>(const Cell&, const Cell&) = default;
};

/// "(row, col)", as every message prints a cell.
std::string to_string(Cell cell);

enum class Action : uint8_t { kUp = 0, kRight = 1, kDown = 2, kLeft = 3 };

inline constexpr int kActionCount = 4;
inline constexpr std::array<Action, kActionCount> kActions{Action::kUp, Action::kRight,
                                                           Action::kDown, Action::kLeft};

/// "up", "right", "down" or "left".
std::string_view action_name(Action action);

/// kActionCounts[mask]: the number of actions in a 4-bit action mask.
inline constexpr std::array<int8_t, 16> kActionCounts{0, 1, 1, 2, 1, 2, 2, 3,
                                                      1, 2, 2, 3, 2, 3, 3, 4};

/// Number of actions in a 4-bit action mask (a static table, not a local one copied per call).
constexpr int action_count(uint8_t mask) {
  return kActionCounts[mask & 15];
}

/// True when `action`'s bit is set in `mask`.
constexpr bool has_action(uint8_t mask, Action action) {
  return (mask >> static_cast<int>(action)) & 1;
}

/// kNthAction[mask][i]: the i-th action of a mask (kUp where the mask has no i-th action).
inline constexpr auto kNthAction = [] {
  std::array<std::array<Action, kActionCount>, 16> table{};
  for (unsigned mask = 0; mask < 16; ++mask) {
    int i = 0;
    for (Action a : kActions) {
      if (has_action(static_cast<uint8_t>(mask), a)) table[mask][i++] = a;
    }
  }
  return table;
}();

/// The i-th action (0-based, in id order) of a mask with more than i actions (a table lookup:
/// the learners draw i at random, and a loop over the mask would branch on the draw).
constexpr Action nth_action(uint8_t mask, int i) {
  return kNthAction[mask & 15][i & 3];
}

class Grid {
 public:
  explicit Grid(int size = 2) : size_(size) {}

  int size() const { return size_; }
  int cell_count() const { return size_ * size_; }
  bool contains(Cell cell) const {
    return cell.row >= 0 && cell.row < size_ && cell.col >= 0 && cell.col < size_;
  }
  int index(Cell cell) const { return cell.row * size_ + cell.col; }
  Cell cell(int index) const { return Cell{index / size_, index % size_}; }

  /// The cell reached from `index` by `action`, or -1 when that leaves the grid.
  int move(int index, Action action) const;

  /// Bit a is set when action a stays on the grid from `index`.
  uint8_t legal_action_mask(int index) const;

  /// Manhattan distance: the fewest moves between two cells.
  int distance(int a, int b) const;

 private:
  int size_;
};

}  // namespace casevac
