#include "summary.h"

namespace casevac::cli {

SummaryBuilder::SummaryBuilder(int table, std::string block, const std::vector<Column>& columns,
                               const std::vector<std::vector<UnitRecord>>& units,
                               const Published& published)
    : table_(table), block_(std::move(block)), published_(&published) {
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (columns[i].block == block_) {
      columns_.push_back(&columns[i]);
      units_.push_back(units[i]);
    }
  }
}

Block SummaryBuilder::block(std::string heading) const {
  Block block;
  block.heading = std::move(heading);
  for (const Column* column : columns_) block.columns.push_back(column->label);
  return block;
}

std::vector<std::optional<double>> SummaryBuilder::published_row(const std::string& row) const {
  std::vector<std::optional<double>> values;
  if (row.empty()) return values;
  for (std::size_t i = 0; i < columns_.size(); ++i) {
    values.push_back(published_->value(table_, block_, row, static_cast<int>(i)));
  }
  return values;
}

Line SummaryBuilder::count(std::string label, const std::string& published_row,
                           const UnitFilter& filter) const {
  Line line{std::move(label), {}, this->published_row(published_row), 0};
  for (const auto& units : units_) {
    int n = 0;
    for (const UnitRecord& u : units) n += filter(u) ? 1 : 0;
    line.ours.push_back(n);
  }
  return line;
}

Line SummaryBuilder::mean(std::string label, const std::string& published_row,
                          const UnitFilter& filter, const UnitValue& value, int decimals) const {
  Line line{std::move(label), {}, this->published_row(published_row), decimals};
  for (const auto& units : units_) {
    double sum = 0;
    int n = 0;
    for (const UnitRecord& u : units) {
      if (!filter(u)) continue;
      sum += value(u);
      ++n;
    }
    line.ours.push_back(n > 0 ? std::optional<double>(sum / n) : std::nullopt);
  }
  return line;
}

Line SummaryBuilder::input(std::string label, const std::string& key, int decimals) const {
  Line line{std::move(label), {}, {}, decimals};
  for (const Column* column : columns_) {
    const auto& value = column->inputs[key];
    line.ours.push_back(value.is_number() ? std::optional<double>(value.get<double>())
                                          : std::nullopt);
  }
  return line;
}

}  // namespace casevac::cli
