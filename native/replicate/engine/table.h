// The replication of the paper's tables as independent units.
//
// A table has columns (one game setting each, e.g. "5x5, clockwise, reference profile"); a column
// has units (trials or replications) that run independently, each with its own seed derived from
// the root seed and the unit's name, so results do not depend on --jobs or on the order. A table
// definition says how to build its columns, how to run one unit (-> a JSON outcome) and how to
// summarise the outcomes into the paper's rows beside the published figures.
#pragma once

#include <functional>
#include <initializer_list>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "casevac/game/profile.h"
#include "casevac/game/result.h"
#include "casevac/methods/unit.h"

namespace casevac::cli {

/// The most trials or replications a column may have (--trials, --reps and manifest.json).
inline constexpr int kMaxUnitsPerColumn = 100'000;

/// What the comparison (`casevac compare`, `replicate --tables compare`) runs: every method of
/// `methods` under every profile of the request, on every scenario, with every adversary
/// movement of `adversaries`.
struct CompareSettings {
  std::vector<nlohmann::json> scenarios;             ///< the scenario files' contents, as read
  std::vector<std::string> adversaries{"scenario"};  ///< --adversary keywords
  std::vector<std::string> methods;                  ///< registry names
  std::optional<int> games;  ///< units per column (trials, replications or games)
};

/// The table number of the comparison (after the paper's eight).
inline constexpr int kCompareTable = 9;

/// What the user asked of `casevac replicate`.
struct ReplicateSettings {
  Profile profile = Profile::kReference;
  uint64_t seed = 1;
  std::optional<int> trials;         ///< overrides the tabular tables' trials per column
  std::optional<int> replications;   ///< overrides the DQN / online tables' replications
  bool quick = false;                ///< reduced sizes, stated in the output
  std::vector<int> observations;     ///< overrides Tables 4 and 8's observation counts
  std::string estimate = "per-run";  ///< online planner estimate sharing
  std::vector<Profile> profiles;     ///< every profile of the request (the comparison's rows)
  CompareSettings compare;
};

/// One game setting of a table.
struct Column {
  std::string key;        ///< stable id within the table, e.g. "2500/clockwise"
  std::string label;      ///< column header
  std::string block;      ///< the block of rows it belongs to ("" for single-block tables)
  int units = 0;          ///< trials or replications
  nlohmann::json inputs;  ///< echoed into every unit record
  /// Runs unit `index` with `seed`; must be thread-safe. Returns the unit's outcome.
  std::function<Result<nlohmann::json>(int index, uint64_t seed)> run;
};

/// A finished unit.
struct UnitRecord {
  std::string name;  ///< "table1/reference/clockwise/3"
  int table = 0;
  std::string column;
  int index = 0;
  uint64_t seed = 0;
  nlohmann::json outcome;
  double seconds = 0;
};

/// Whether the unit's game ended as `name` ("success", "captured", "infeasible", ...).
inline bool outcome_is(const UnitRecord& u, const char* name) {
  return u.outcome["outcome"] == name;
}
inline bool succeeded(const UnitRecord& u) {
  return outcome_is(u, "success");
}

/// A 95% interval around one of our figures.
struct Interval {
  double low = 0;
  double high = 0;
};

/// One printed row: ours and the published figure per column.
struct Line {
  std::string label;
  std::vector<std::optional<double>> ours;
  std::vector<std::optional<double>> paper;  ///< empty: the paper has no such row
  int decimals = 2;
  /// Per column, when computed: Wilson (counts) or bootstrap (means) 95% intervals.
  std::vector<std::optional<Interval>> intervals;
  std::string interval_kind;  ///< "wilson", "bootstrap" or ""
};

/// A chart of the report: points per series over x (a line chart), values (a histogram), or one
/// value per category and series (grouped bars).
struct Chart {
  std::string title;
  std::string kind;  ///< "line", "histogram" or "bars"
  std::string x_label;
  std::string y_label;
  struct Series {
    std::string name;
    std::vector<double> x;  ///< line charts only
    std::vector<double>
        y;  ///< line: y per x; histogram: the sample; bars: y per category (NaN: none)
  };
  std::vector<Series> series;
  std::string file;                     ///< when set, the report also writes DIR/<file>.svg
  std::vector<std::string> categories;  ///< bars: the groups along x
};

struct Block {
  std::string heading;  ///< e.g. "Total number of training epochs: 2,500"
  std::vector<std::string> columns;
  std::vector<Line> lines;
};

struct TableSummary {
  int number = 0;
  std::string title;
  std::string profile;
  std::vector<std::string> setup;  ///< how ours was run (sizes, scoring), one line each
  std::vector<Block> blocks;
  std::vector<std::string> differences;  ///< where and why ours differ from the paper
  std::vector<Chart> charts;
};

/// Published figures (assets/paper-results.json).
class Published {
 public:
  static Result<Published> load(const std::string& path);
  /// Table `table`, row `row` (in block `block` when the table has blocks), column `column`.
  std::optional<double> value(int table, const std::string& block, const std::string& row,
                              int column) const;
  const nlohmann::json& table(int table) const;

 private:
  nlohmann::json root_;
};

struct TableDefinition {
  int number = 0;
  std::string method;  ///< "tabular", "dqn", "online"
  /// What the summary reads from each unit's outcome: the fields its method's adaptor declares
  /// (MethodEntry::record_fields), or the comparison's record.
  std::span<const RecordField> outcome_fields;
  std::function<Result<std::vector<Column>>(const ReplicateSettings&)> columns;
  std::function<TableSummary(const ReplicateSettings&, const std::vector<Column>&,
                             const std::vector<std::vector<UnitRecord>>&, const Published&)>
      summarize;
  /// Planned once with every profile of the request in its columns (the comparison), instead
  /// of once per profile.
  bool profiles_in_columns = false;
};

/// How a method's tables build columns and summaries, given the table's number.
using NumberedColumns = Result<std::vector<Column>> (*)(int number, const ReplicateSettings&);
using NumberedSummary = TableSummary (*)(int number, const ReplicateSettings&,
                                         const std::vector<Column>&,
                                         const std::vector<std::vector<UnitRecord>>&,
                                         const Published&);

/// One definition per number in `numbers`, each calling `columns` and `summarize` with it; the
/// outcome fields are the registry method's record fields.
std::vector<TableDefinition> numbered_tables(std::initializer_list<int> numbers,
                                             const std::string& method, NumberedColumns columns,
                                             NumberedSummary summarize);

/// Every table casevac can replicate, in table order.
const std::vector<TableDefinition>& table_definitions();

/// The definitions of the tabular tables (1 and 5).
std::vector<TableDefinition> tabular_tables();
/// The definitions of the Deep Q-learning tables (2 and 6).
std::vector<TableDefinition> dqn_tables();
/// The definitions of the online-optimization tables (3, 4, 7 and 8).
std::vector<TableDefinition> online_tables();
/// The comparison (table kCompareTable), defined in table_compare.cpp.
std::vector<TableDefinition> compare_tables();

/// The unit's name, from which its seed is derived.
std::string unit_name(int table, Profile profile, const std::string& column, int index);

}  // namespace casevac::cli
