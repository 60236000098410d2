#include "replicate/tables/summary.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "casevac/game/rng.h"

namespace casevac::cli {

Interval wilson_interval(int successes, int n) {
  if (n <= 0) return {0, 1};
  constexpr double z = 1.959963984540054;
  const double p = static_cast<double>(successes) / n;
  const double denominator = 1 + z * z / n;
  const double centre = (p + z * z / (2.0 * n)) / denominator;
  const double half = z * std::sqrt(p * (1 - p) / n + z * z / (4.0 * n * n)) / denominator;
  return {std::max(0.0, centre - half) * n, std::min(1.0, centre + half) * n};
}

Interval binomial_range(int n, double p) {
  Interval range{0, static_cast<double>(n)};
  double cumulative = 0;
  bool low_found = false;
  for (int k = 0; k <= n; ++k) {
    cumulative += std::exp(std::lgamma(n + 1.0) - std::lgamma(k + 1.0) - std::lgamma(n - k + 1.0) +
                           k * std::log(p) + (n - k) * std::log1p(-p));
    if (!low_found && cumulative >= 0.025) {
      range.low = k;
      low_found = true;
    }
    if (cumulative >= 0.975) {
      range.high = k;
      break;
    }
  }
  return range;
}

Interval bootstrap_interval(const std::vector<double>& sample, uint64_t seed) {
  constexpr int kResamples = 2000;
  if (sample.empty()) return {0, 0};
  Rng rng(seed);
  std::vector<double> means(kResamples);
  for (double& mean : means) {
    double sum = 0;
    for (std::size_t i = 0; i < sample.size(); ++i) sum += sample[rng.uniform_int(sample.size())];
    mean = sum / static_cast<double>(sample.size());
  }
  std::sort(means.begin(), means.end());
  return {means[static_cast<std::size_t>(0.025 * kResamples)],
          means[static_cast<std::size_t>(0.975 * kResamples) - 1]};
}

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
  Line line{std::move(label), {}, this->published_row(published_row), 0, {}, "wilson"};
  for (const auto& units : units_) {
    if (units.empty()) {  // a partial run without this column's units: no count, not 0
      line.ours.push_back(std::nullopt);
      line.intervals.push_back(std::nullopt);
      continue;
    }
    int n = 0;
    for (const UnitRecord& u : units) n += filter(u) ? 1 : 0;
    line.ours.push_back(n);
    line.intervals.push_back(wilson_interval(n, static_cast<int>(units.size())));
  }
  return line;
}

Line SummaryBuilder::mean(std::string label, const std::string& published_row,
                          const UnitFilter& filter, const UnitValue& value, int decimals,
                          bool with_interval) const {
  Line line{std::move(label), {}, this->published_row(published_row),
            decimals,         {}, with_interval ? "bootstrap" : ""};
  const auto samples = values(filter, value);
  for (std::size_t c = 0; c < samples.size(); ++c) {
    const auto& sample = samples[c];
    double sum = 0;
    for (double v : sample) sum += v;
    line.ours.push_back(sample.empty()
                            ? std::nullopt
                            : std::optional<double>(sum / static_cast<double>(sample.size())));
    if (with_interval) {
      line.intervals.push_back(sample.empty() ? std::nullopt
                                              : std::optional<Interval>(bootstrap_interval(
                                                    sample, derive_seed(c, line.label))));
    }
  }
  return line;
}

Line SummaryBuilder::max(std::string label, const UnitValue& value, int decimals) const {
  Line line{std::move(label), {}, {}, decimals, {}, ""};
  for (const std::vector<double>& sample : values(every_unit, value)) {
    line.ours.push_back(
        sample.empty() ? std::nullopt
                       : std::optional<double>(*std::max_element(sample.begin(), sample.end())));
  }
  return line;
}

TableSummary begin_summary(int number, std::string title, const ReplicateSettings& settings,
                           const std::vector<Column>& columns, const std::string& unit_noun) {
  TableSummary summary;
  summary.number = number;
  summary.title = std::move(title);
  summary.profile = std::string(profile_name(settings.profile));
  summary.setup = {"profile " + summary.profile + ", root seed " + std::to_string(settings.seed) +
                   ", " + std::to_string(columns.front().units) + " " + unit_noun + " per column"};
  return summary;
}

Line SummaryBuilder::column_time(std::string label, const std::string& published_row,
                                 double divisor, int decimals) const {
  Line line{std::move(label), {}, this->published_row(published_row), decimals, {}, ""};
  for (const auto& units : units_) {
    double seconds = 0;
    for (const UnitRecord& u : units) seconds += u.seconds;
    line.ours.push_back(units.empty() ? std::nullopt : std::optional<double>(seconds / divisor));
  }
  return line;
}

double number_at(const UnitRecord& unit, const char* pointer) {
  const nlohmann::json::json_pointer at(pointer);
  return unit.outcome.contains(at) && unit.outcome.at(at).is_number()
             ? unit.outcome.at(at).get<double>()
             : std::numeric_limits<double>::quiet_NaN();
}

std::vector<std::vector<double>> SummaryBuilder::values(const UnitFilter& filter,
                                                        const UnitValue& value) const {
  std::vector<std::vector<double>> samples;
  for (const auto& units : units_) {
    std::vector<double>& sample = samples.emplace_back();
    for (const UnitRecord& u : units) {
      if (!filter(u)) continue;
      const double v = value(u);
      if (!std::isnan(v)) sample.push_back(v);
    }
  }
  return samples;
}

Line SummaryBuilder::input(std::string label, const std::string& key, int decimals) const {
  Line line{std::move(label), {}, {}, decimals, {}, ""};
  for (const Column* column : columns_) {
    const auto& value = column->inputs[key];
    line.ours.push_back(value.is_number() ? std::optional<double>(value.get<double>())
                                          : std::nullopt);
  }
  return line;
}

}  // namespace casevac::cli
