// Building a table's rows from its units: counts and means per column, beside the published
// figure of the same row (looked up by the row's key in assets/paper-results.json).
#pragma once

#include <functional>

#include "replicate/engine/table.h"

namespace casevac::cli {

using UnitFilter = std::function<bool(const UnitRecord&)>;
using UnitValue = std::function<double(const UnitRecord&)>;

/// Wilson score interval (95%) of `successes` out of `n` trials, in counts (0 .. n).
Interval wilson_interval(int successes, int n);

/// The central 95% range of a Binomial(n, p) count: its 2.5% and 97.5% quantiles (0 .. n).
Interval binomial_range(int n, double p);

/// Percentile bootstrap interval (95%) of the mean of `sample`, with a fixed seed.
Interval bootstrap_interval(const std::vector<double>& sample, uint64_t seed);

inline bool every_unit(const UnitRecord& /*unit*/) {
  return true;
}

/// The number at JSON pointer `pointer` of the unit's outcome, or NaN where there is none (absent
/// or null: a policy that may not end has no expected return). Samples skip NaN values.
double number_at(const UnitRecord& unit, const char* pointer);

/// A table's summary begun: number, title, profile and the first setup line, "profile P, root
/// seed S, N <unit_noun> per column".
TableSummary begin_summary(int number, std::string title, const ReplicateSettings& settings,
                           const std::vector<Column>& columns, const std::string& unit_noun);

class SummaryBuilder {
 public:
  /// The columns of `block` (Column::block) of table `table`.
  SummaryBuilder(int table, std::string block, const std::vector<Column>& columns,
                 const std::vector<std::vector<UnitRecord>>& units, const Published& published);

  /// An empty block with this block's column labels.
  Block block(std::string heading) const;
  /// Units satisfying `filter`, per column; `published_row` "" when the paper has no such row.
  Line count(std::string label, const std::string& published_row, const UnitFilter& filter) const;
  /// Mean of `value` over the units satisfying `filter` (none: no value); with a bootstrap 95%
  /// interval when `with_interval`.
  Line mean(std::string label, const std::string& published_row, const UnitFilter& filter,
            const UnitValue& value, int decimals, bool with_interval = false) const;
  /// The largest `value` over each column's units (none for a column without a value).
  Line max(std::string label, const UnitValue& value, int decimals) const;
  /// The time of each whole column, as the paper reports it: its units' seconds summed, in
  /// units of `divisor` seconds (none for a column without units).
  Line column_time(std::string label, const std::string& published_row, double divisor,
                   int decimals) const;
  /// The values of the units satisfying `filter`, per column (for histograms); a NaN value
  /// (number_at found none) is left out.
  std::vector<std::vector<double>> values(const UnitFilter& filter, const UnitValue& value) const;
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
