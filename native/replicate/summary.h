// Building a table's rows from its units: counts and means per column, beside the published
// figure of the same row (looked up by the row's key in assets/paper-results.json).
#pragma once

#include <functional>

#include "experiment.h"

namespace casevac::cli {

using UnitFilter = std::function<bool(const UnitRecord&)>;
using UnitValue = std::function<double(const UnitRecord&)>;

inline bool every_unit(const UnitRecord& /*unit*/) { return true; }

class SummaryBuilder {
 public:
  /// The columns of `block` (Column::block) of table `table`.
  SummaryBuilder(int table, std::string block, const std::vector<Column>& columns,
                 const std::vector<std::vector<UnitRecord>>& units, const Published& published);

  /// An empty block with this block's column labels.
  Block block(std::string heading) const;
  /// Units satisfying `filter`, per column; `published_row` "" when the paper has no such row.
  Line count(std::string label, const std::string& published_row, const UnitFilter& filter) const;
  /// Mean of `value` over the units satisfying `filter` (none: no value).
  Line mean(std::string label, const std::string& published_row, const UnitFilter& filter,
            const UnitValue& value, int decimals) const;
  /// A column input (Column::inputs[key]) as a row, without a published figure.
  Line input(std::string label, const std::string& key, int decimals) const;
  /// The units of this block's columns.
  const std::vector<std::vector<UnitRecord>>& units() const { return units_; }

 private:
  std::vector<std::optional<double>> published_row(const std::string& row) const;

  int table_;
  std::string block_;
  std::vector<const Column*> columns_;
  std::vector<std::vector<UnitRecord>> units_;
  const Published* published_;
};

}  // namespace casevac::cli
