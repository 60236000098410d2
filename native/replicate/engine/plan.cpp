#include "replicate/engine/plan.h"

#include <charconv>
#include <map>
#include <system_error>

#include "casevac/game/rng.h"
#include "casevac/methods/registry.h"

namespace casevac::cli {

Result<Shard> parse_shard(const std::string& text) {
  const auto number = [](std::string_view digits, int& value) {
    const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
    return !digits.empty() && error == std::errc() && end == digits.data() + digits.size() &&
           digits.find_first_not_of("0123456789") == std::string_view::npos;
  };
  const std::string_view view = text;
  const std::size_t slash = view.find('/');
  Shard shard;
  if (slash != std::string_view::npos && number(view.substr(0, slash), shard.index) &&
      number(view.substr(slash + 1), shard.count) && shard.count >= 1 &&
      shard.count <= kMaxShards && shard.index < shard.count) {
    return shard;
  }
  return invalid_input("--shard: expected K/N with 0 <= K < N <= " + std::to_string(kMaxShards) +
                       " (got " + in_quotes(text) + ")");
}

Result<ReplicationPlan> make_plan(const std::vector<int>& tables,
                                  const std::vector<Profile>& profiles,
                                  const ReplicateSettings& settings) {
  ReplicationPlan plan;
  for (int number : tables) {
    const TableDefinition* definition = nullptr;
    for (const TableDefinition& d : table_definitions()) {
      if (d.number == number) definition = &d;
    }
    if (definition == nullptr) {
      return invalid_input("--tables: table " + std::to_string(number) +
                           " is not available in this build");
    }
    for (Profile profile : profiles) {
      ReplicateSettings with_profile = settings;
      with_profile.profile = profile;
      with_profile.profiles = profiles;
      CASEVAC_TRY(std::vector<Column> columns, definition->columns(with_profile));
      plan.tables.push_back({definition, with_profile, std::move(columns)});
      if (definition->profiles_in_columns) break;
    }
  }
  for (std::size_t t = 0; t < plan.tables.size(); ++t) {
    const PlannedTable& table = plan.tables[t];
    for (std::size_t c = 0; c < table.columns.size(); ++c) {
      for (int i = 0; i < table.columns[c].units; ++i) {
        PlannedUnit unit;
        unit.table = static_cast<int>(t);
        unit.column = static_cast<int>(c);
        unit.index = i;
        unit.name = table.definition->profiles_in_columns
                        ? compare_unit_name(table.columns[c].key, i)
                        : unit_name(table.definition->number, table.settings.profile,
                                    table.columns[c].key, i);
        unit.seed = derive_seed(settings.seed, unit.name);
        unit.global_index = plan.units.size();
        plan.units.push_back(std::move(unit));
      }
    }
  }
  return plan;
}

std::vector<std::vector<std::vector<UnitRecord>>> records_by_column(
    const ReplicationPlan& plan, const std::vector<UnitRecord>& records) {
  std::map<std::string, const UnitRecord*> by_name;
  for (const UnitRecord& r : records) by_name.emplace(r.name, &r);
  std::vector<std::vector<std::vector<UnitRecord>>> grouped(plan.tables.size());
  for (std::size_t t = 0; t < plan.tables.size(); ++t) {
    grouped[t].resize(plan.tables[t].columns.size());
  }
  for (const PlannedUnit& unit : plan.units) {
    const auto it = by_name.find(unit.name);
    if (it != by_name.end()) grouped[unit.table][unit.column].push_back(*it->second);
  }
  return grouped;
}

}  // namespace casevac::cli
