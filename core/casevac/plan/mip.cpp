#include "casevac/plan/mip.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace casevac {

int MipModel::add_column(double cost, double lower, double upper, bool is_integer) {
  objective.push_back(cost);
  column_lower.push_back(lower);
  column_upper.push_back(upper);
  integer.push_back(is_integer ? 1 : 0);
  return column_count() - 1;
}

int MipModel::add_row(double lower, double upper, const std::vector<int>& columns,
                      const std::vector<double>& values) {
  CASEVAC_ASSERT(columns.size() == values.size());
  row_column.insert(row_column.end(), columns.begin(), columns.end());
  row_value.insert(row_value.end(), values.begin(), values.end());
  return close_row(lower, upper);
}

int MipModel::close_row(double lower, double upper) {
  row_lower.push_back(lower);
  row_upper.push_back(upper);
  row_start.push_back(static_cast<int>(row_column.size()));
  return row_count() - 1;
}

double violation(const MipModel& model, std::span<const double> values) {
  CASEVAC_ASSERT(static_cast<int>(values.size()) == model.column_count());
  double worst = 0.0;
  for (int j = 0; j < model.column_count(); ++j) {
    const double v = values[j];
    worst = std::max({worst, model.column_lower[j] - v, v - model.column_upper[j]});
    if (model.integer[j]) worst = std::max(worst, std::abs(v - std::round(v)));
  }
  for (int r = 0; r < model.row_count(); ++r) {
    double activity = 0.0;
    for (int k = model.row_start[r]; k < model.row_start[r + 1]; ++k) {
      activity += model.row_value[k] * values[model.row_column[k]];
    }
    worst = std::max({worst, model.row_lower[r] - activity, activity - model.row_upper[r]});
  }
  return worst;
}

std::string_view solve_status_name(SolveStatus status) {
  static constexpr std::array<std::string_view, 6> kNames{"optimal",    "feasible",   "infeasible",
                                                          "time_limit", "node_limit", "error"};
  return kNames[static_cast<int>(status)];
}

}  // namespace casevac
