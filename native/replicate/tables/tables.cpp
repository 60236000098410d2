#include <algorithm>

#include "casevac/methods/registry.h"
#include "replicate/engine/table.h"

namespace casevac::cli {

const std::vector<TableDefinition>& table_definitions() {
  static const std::vector<TableDefinition> kTables = [] {
    std::vector<TableDefinition> tables = tabular_tables();
    for (TableDefinition& t : dqn_tables()) tables.push_back(std::move(t));
    for (TableDefinition& t : online_tables()) tables.push_back(std::move(t));
    for (TableDefinition& t : compare_tables()) tables.push_back(std::move(t));
    std::sort(tables.begin(), tables.end(), [](const TableDefinition& a, const TableDefinition& b) {
      return a.number < b.number;
    });
    return tables;
  }();
  return kTables;
}

std::vector<TableDefinition> numbered_tables(std::initializer_list<int> numbers,
                                             const std::string& method, NumberedColumns columns,
                                             NumberedSummary summarize) {
  const std::span<const RecordField> fields = find_method(method).value()->record_fields;
  std::vector<TableDefinition> tables;
  for (const int number : numbers) {
    tables.push_back(
        {number, method, fields,
         [number, columns](const ReplicateSettings& s) { return columns(number, s); },
         [number, summarize](const ReplicateSettings& s, const std::vector<Column>& c,
                             const std::vector<std::vector<UnitRecord>>& u,
                             const Published& p) { return summarize(number, s, c, u, p); }});
  }
  return tables;
}

std::string unit_name(int table, Profile profile, const std::string& column, int index) {
  return "table" + std::to_string(table) + "/" + std::string(profile_name(profile)) + "/" + column +
         "/" + std::to_string(index);
}

}  // namespace casevac::cli
