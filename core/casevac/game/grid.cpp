#include "casevac/game/grid.h"

#include <cstdlib>

namespace casevac {
namespace {

constexpr std::array<int, kActionCount> kRowDelta{-1, 0, 1, 0};
constexpr std::array<int, kActionCount> kColDelta{0, 1, 0, -1};
constexpr std::array<std::string_view, kActionCount> kActionNames{"up", "right", "down", "left"};

}  // namespace

std::string to_string(Cell cell) {
  std::string text = "(";  // appended piece by piece: GCC 12 warns falsely on "(" + string
  text += std::to_string(cell.row);
  text += ", ";
  text += std::to_string(cell.col);
  text += ")";
  return text;
}

std::string_view action_name(Action action) {
  return kActionNames[static_cast<int>(action)];
}

int Grid::move(int index, Action action) const {
  const Cell from = cell(index);
  const Cell to{from.row + kRowDelta[static_cast<int>(action)],
                from.col + kColDelta[static_cast<int>(action)]};
  return contains(to) ? this->index(to) : -1;
}

uint8_t Grid::legal_action_mask(int index) const {
  uint8_t mask = 0;
  for (Action a : kActions) {
    if (move(index, a) >= 0) mask = static_cast<uint8_t>(mask | (1u << static_cast<int>(a)));
  }
  return mask;
}

int Grid::distance(int a, int b) const {
  const Cell ca = cell(a);
  const Cell cb = cell(b);
  return std::abs(ca.row - cb.row) + std::abs(ca.col - cb.col);
}

}  // namespace casevac
