// The comparison the paper set out to make: every method (and profile) of the request on every
// scenario and adversary movement, held against the exact optimum of the game. A column is one
// (scenario, movement, method, profile); its units are the method's units (a tabular trial, a
// DQN replication, a planner's game, an optimal game), each recorded in the one vocabulary every
// method reports in (UnitOutcome), so rows mean the same in every column.
#include <algorithm>
#include <set>

#include "casevac/game/rng.h"
#include "casevac/methods/comparison.h"
#include "casevac/methods/json_forms.h"
#include "casevac/methods/registry.h"
#include "io/machine.h"
#include "io/scenario_files.h"
#include "replicate/engine/method_column.h"
#include "replicate/tables/summary.h"

namespace casevac::cli {
namespace {

using nlohmann::json;

// Units per column unless --games says otherwise.
constexpr int kGames = 10;
constexpr int kQuickGames = 3;

// The profiles of the request that `entry` has (one column for a method without profiles).
std::vector<Profile> profiles_for(const MethodEntry& entry, const std::vector<Profile>& requested) {
  if (entry.profiles.empty()) return {entry.default_profile()};
  std::vector<Profile> profiles;
  for (Profile p : requested) {
    if (entry.has_profile(p)) profiles.push_back(p);
  }
  return profiles;
}

// A method that refuses a scenario (its model or table beyond a limit, a layout it cannot plan)
// is a column without units that says why; any other failure stops the comparison.
Result<Ok> refusal(const Error& error) {
  if (error.code == ErrorCode::kInvalidInput || error.code == ErrorCode::kLimitExceeded)
    return Ok{};
  return error;
}

Column refused_column(std::string key, std::string label, std::string block,
                      const std::string& why) {
  Column column;
  column.key = std::move(key);
  column.label = std::move(label);
  column.block = std::move(block);
  column.units = 0;
  column.inputs = {{"exact_optimum", nullptr}, {"refused", why}};
  return column;
}

// The games `requested` (the --adversary keywords) makes of `base`, in order: "all" is
// clockwise, counterclockwise and random, leaving out (with a note in `skipped`) those its
// territories do not allow; a movement asked for by name that they do not allow is an error.
struct Movements {
  std::vector<std::pair<std::string, Scenario>> played;  // (keyword, the game)
  std::vector<std::string> skipped;
};
Result<Movements> movements_of(const Scenario& base, const std::vector<std::string>& requested) {
  Movements movements;
  for (const std::string& keyword : requested) {
    if (keyword != "all") {
      CASEVAC_TRY(Scenario played, with_adversary(base, keyword));
      movements.played.emplace_back(keyword, std::move(played));
      continue;
    }
    for (Movement m : kMovements) {
      auto played = casevac::with_adversary(base, m);
      if (played) {
        movements.played.emplace_back(std::string(movement_name(m)), std::move(*played));
      } else {
        movements.skipped.push_back(base.name() + " with --adversary " +
                                    std::string(movement_name(m)) + ": " + played.error().message);
      }
    }
  }
  return movements;
}

Result<std::vector<Column>> compare_columns(const ReplicateSettings& settings) {
  const CompareSettings& request = settings.compare;
  const int units = request.games.value_or(settings.quick ? kQuickGames : kGames);
  std::vector<Column> columns;
  std::set<std::string> names;
  for (const json& file : request.scenarios) {
    CASEVAC_TRY(const Scenario base, parse_scenario(file.dump()));
    if (!names.insert(base.name()).second) {
      return invalid_input("--scenario: two scenarios are named " + in_quotes(base.name()) +
                           " (names label the comparison's blocks)");
    }
    std::set<std::string> blocks;
    CASEVAC_TRY(Movements movements, movements_of(base, request.adversaries));
    for (auto& [adversary, played] : movements.played) {
      const std::string block = base.name() + ", adversaries " + movement_label(played);
      if (!blocks.insert(block).second) continue;  // "scenario" and the movement its file gives
      const auto game = std::make_shared<PreparedGame>(std::move(played), exact_options());
      for (const std::string& name : request.methods) {
        CASEVAC_TRY(const MethodEntry* entry, find_method(name));
        for (Profile profile : profiles_for(*entry, settings.profiles)) {
          MethodParams params;
          params.profile = profile;
          const std::string profile_text =
              entry->profiles.empty() ? "" : std::string(profile_name(profile));
          const std::string key = compare_column_key(base.name(), adversary, *entry, profile);
          const std::string label = name + (profile_text.empty() ? "" : " " + profile_text);
          auto method = ColumnMethod::make(game, name, params);
          if (!method) {
            CASEVAC_CHECK_OK(refusal(method.error()));
            columns.push_back(refused_column(key, label, block, method.error().message));
            continue;
          }
          Column column = method_column(*method, key, label, block, units);
          column.run = [method = *method](int /*index*/, uint64_t seed) -> Result<json> {
            CASEVAC_TRY(const UnitOutcome unit, method->run_unit(seed));
            return json::parse(comparison_record_json(unit));
          };
          columns.push_back(std::move(column));
        }
      }
    }
  }
  if (columns.empty()) {
    return invalid_input("--methods: none of the methods has any of the profiles asked for");
  }
  return columns;
}

// The comparison's columns of `block` as the core summarises them: each unit's record read
// back, and the exact optimum of the column's game.
std::vector<ComparisonColumn> block_columns(const std::string& block,
                                            const std::vector<Column>& columns,
                                            const std::vector<std::vector<UnitRecord>>& units) {
  std::vector<ComparisonColumn> out;
  for (std::size_t c = 0; c < columns.size(); ++c) {
    if (columns[c].block != block) continue;
    ComparisonColumn& column = out.emplace_back();
    const json& optimum = columns[c].inputs["exact_optimum"];
    if (optimum.is_number()) column.optimum = optimum.get<double>();
    for (const UnitRecord& u : units[c]) {
      // The reader checked every field the record holds (compare_tables' outcome fields).
      column.units.push_back({parse_comparison_record(u.outcome.dump()).value(), u.seconds});
    }
  }
  return out;
}

// A row of the core's as a printed line, with a count's Wilson or a mean's bootstrap 95%
// interval where the row has one.
Line line_of(const ComparisonRow& row, const std::vector<ComparisonColumn>& columns) {
  Line line{row.label, row.values, {}, row.decimals, {}, ""};
  if (!row.interval) return line;
  const bool count = row.kind == ComparisonRow::Kind::kCount;
  line.interval_kind = count ? "wilson" : "bootstrap";
  for (std::size_t c = 0; c < row.values.size(); ++c) {
    const std::vector<double>& sample = row.samples[c];
    if (!row.values[c] || sample.empty()) {
      line.intervals.push_back(std::nullopt);
    } else if (count) {
      line.intervals.push_back(wilson_interval(static_cast<int>(*row.values[c]),
                                               static_cast<int>(columns[c].units.size())));
    } else {
      line.intervals.push_back(bootstrap_interval(sample, derive_seed(c, row.label)));
    }
  }
  return line;
}

Block compare_block(const std::string& block, const std::vector<Column>& columns,
                    const std::vector<std::vector<UnitRecord>>& units) {
  Block out;
  out.heading = block;
  for (const Column& column : columns) {
    if (column.block == block) out.columns.push_back(column.label);
  }
  const std::vector<ComparisonColumn> summarised = block_columns(block, columns, units);
  for (const ComparisonRow& row : comparison_rows(summarised)) {
    out.lines.push_back(line_of(row, summarised));
  }
  return out;
}

// A bar chart of one row: a group per block (game), a bar per method and profile.
Chart row_chart(const std::vector<Block>& blocks, const std::string& row, std::string title,
                std::string y_label, double scale) {
  Chart chart{std::move(title), "bars", "game", std::move(y_label), {}, "", {}};
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    std::string category = blocks[b].heading;
    const std::size_t cut = category.find(", adversaries ");
    if (cut != std::string::npos) category.replace(cut, 14, " ");
    chart.categories.push_back(category);
    const auto line = std::find_if(blocks[b].lines.begin(), blocks[b].lines.end(),
                                   [&](const Line& l) { return l.label.rfind(row, 0) == 0; });
    if (line == blocks[b].lines.end()) continue;
    for (std::size_t c = 0; c < blocks[b].columns.size(); ++c) {
      const std::string& name = blocks[b].columns[c];
      auto series = std::find_if(chart.series.begin(), chart.series.end(),
                                 [&](const Chart::Series& s) { return s.name == name; });
      if (series == chart.series.end()) {
        chart.series.push_back({name, {}, std::vector<double>(blocks.size(), std::nan(""))});
        series = chart.series.end() - 1;
      }
      if (line->ours[c]) series->y[b] = *line->ours[c] * scale;
    }
  }
  return chart;
}

TableSummary compare_summary(const ReplicateSettings& settings, const std::vector<Column>& columns,
                             const std::vector<std::vector<UnitRecord>>& units,
                             const Published& /*published*/) {
  TableSummary summary = begin_summary(kCompareTable, "Every method against the exact optimum",
                                       settings, columns, "units");
  std::string profiles;
  for (Profile p : settings.profiles)
    profiles += (profiles.empty() ? "" : ", ") + std::string(profile_name(p));
  summary.profile = profiles;
  int units_per_column = 0;
  for (const Column& c : columns) units_per_column = std::max(units_per_column, c.units);
  summary.setup.front() = "profiles " + profiles + ", root seed " + std::to_string(settings.seed) +
                          ", " + std::to_string(units_per_column) +
                          (units_per_column == 1 ? " unit" : " units") + " per column";
  summary.setup.push_back(
      "a unit: a tabular trial or DQN replication (trained, then its greedy policy scored exactly "
      "where the profile scores it), a planner's game, an optimal game");
  summary.setup.push_back(
      "success probability and return of a stationary policy are exact (the mean over units, "
      "with a bootstrap 95% interval); a planner's are over its games");
  summary.setup.push_back(
      "regret is against the exact optimum of the game as each column's profile plays it (the "
      "reference planner's rules differ slightly, spec O10)");
  for (const json& file : settings.compare.scenarios) {  // parsed and checked by compare_columns
    const Result<Scenario> base = parse_scenario(file.dump());
    const Result<Movements> movements =
        base ? movements_of(*base, settings.compare.adversaries) : Result<Movements>(base.error());
    if (!movements) continue;
    for (const std::string& note : movements->skipped) summary.setup.push_back("skipped: " + note);
  }
  std::vector<std::string> blocks;
  for (const Column& c : columns) {
    if (std::find(blocks.begin(), blocks.end(), c.block) == blocks.end()) blocks.push_back(c.block);
    if (c.inputs.contains("refused")) {
      summary.setup.push_back("not run: " + c.label + " on " + c.block + ": " +
                              c.inputs["refused"].get<std::string>());
    }
  }
  for (const std::string& block : blocks)
    summary.blocks.push_back(compare_block(block, columns, units));
  // Per unit shares: a successful-units count over the units of its column.
  std::vector<Block> shares = summary.blocks;
  for (Block& block : shares) {
    const Line& all = block.lines[0];
    Line& successes = block.lines[1];
    for (std::size_t c = 0; c < successes.ours.size(); ++c) {
      if (successes.ours[c] && all.ours[c] && *all.ours[c] > 0) *successes.ours[c] /= *all.ours[c];
    }
  }
  summary.charts = {row_chart(summary.blocks, "Regret vs the", "Regret per method and game",
                              "regret (return below the optimum)", 1),
                    row_chart(shares, "Successful units", "Successful units per method and game",
                              "share of units", 1)};
  return summary;
}

}  // namespace

std::vector<TableDefinition> compare_tables() {
  TableDefinition table{kCompareTable, "compare", comparison_record_fields(), compare_columns,
                        compare_summary};
  table.profiles_in_columns = true;
  return {table};
}

}  // namespace casevac::cli
