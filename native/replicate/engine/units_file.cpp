#include "replicate/engine/units_file.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>

#include "casevac/game/rng.h"
#include "casevac/game/strict_json.h"
#include "casevac/methods/json_forms.h"
#include "io/files.h"
#include "replicate/engine/run_directory.h"

namespace casevac::cli {
namespace {

using nlohmann::json;

// A units.jsonl line's record, every field checked; the unit's own checks come after.
Result<UnitRecord> record_from_json(const json& j) {
  static constexpr std::string_view kFields[] = {"unit", "table",   "column", "index",
                                                 "seed", "outcome", "seconds"};
  if (!j.is_object()) return invalid_input("not a JSON object");
  for (const auto& item : j.items()) {
    if (std::find(std::begin(kFields), std::end(kFields), item.key()) == std::end(kFields) &&
        item.key() != "check") {
      return invalid_input("unknown field " + in_quotes(item.key()));
    }
  }
  for (std::string_view field : kFields) {
    if (!j.contains(field)) return invalid_input("missing field '" + std::string(field) + "'");
  }
  const auto bad = [](const char* field, const char* expected) {
    return invalid_input(std::string(field) + ": must be " + expected);
  };
  if (!j["unit"].is_string()) return bad("unit", "a string");
  if (!j["table"].is_number_integer()) return bad("table", "an integer");
  if (!j["column"].is_string()) return bad("column", "a string");
  if (!j["index"].is_number_integer()) return bad("index", "an integer");
  if (!j["seed"].is_string()) return bad("seed", "a string of decimal digits");
  if (!j["outcome"].is_object()) return bad("outcome", "an object");
  if (!j["seconds"].is_number() || !(j["seconds"].get<double>() >= 0)) {
    return bad("seconds", "a number >= 0");
  }
  UnitRecord r;
  r.name = j["unit"].get<std::string>();
  r.table = small_integer(j["table"]).value_or(-1);  // -1: no table of any plan
  r.column = j["column"].get<std::string>();
  r.index = small_integer(j["index"]).value_or(-1);
  CASEVAC_TRY(r.seed, parse_seed(j["seed"].get<std::string>()));
  r.outcome = j["outcome"];
  r.seconds = j["seconds"].get<double>();
  return r;
}

Result<Ok> check_outcome(const json& outcome, std::span<const RecordField> fields) {
  for (const RecordField& field : fields) {
    const json::json_pointer pointer(field.pointer);
    const json* value = outcome.contains(pointer) ? &outcome.at(pointer) : nullptr;
    if (value == nullptr) {
      const json::json_pointer parent = pointer.parent_pointer();
      const bool parent_there =
          parent.empty() || (outcome.contains(parent) && !outcome.at(parent).is_null());
      if (field.presence == RecordField::kOptional ||
          (field.presence == RecordField::kWithParent && !parent_there)) {
        continue;
      }
    }
    const bool fits =
        value != nullptr && ((field.nullable && value->is_null()) ||
                             (field.kind == RecordField::kBoolean  ? value->is_boolean()
                              : field.kind == RecordField::kNumber ? value->is_number()
                              : field.kind == RecordField::kString ? value->is_string()
                                                                   : value->is_object()));
    if (!fits) {
      const char* kind = field.kind == RecordField::kBoolean  ? "a boolean"
                         : field.kind == RecordField::kNumber ? "a number"
                         : field.kind == RecordField::kString ? "a string"
                                                              : "an object";
      return invalid_input("outcome" + std::string(field.pointer) + ": must be " + kind +
                           (field.nullable ? " or null" : ""));
    }
  }
  return Ok{};
}

// The record without its check and without what measures time (every field whose name holds
// "seconds", at any depth): what the check covers.
json checked_part(const json& value) {
  if (value.is_object()) {
    json kept = json::object();
    for (const auto& item : value.items()) {
      if (item.key() != "check" && item.key().find("seconds") == std::string::npos) {
        kept[item.key()] = checked_part(item.value());
      }
    }
    return kept;
  }
  if (!value.is_array()) return value;
  json kept = json::array();
  for (const json& item : value) kept.push_back(checked_part(item));
  return kept;
}

// The check of a units.jsonl line: a hash of its checked part, 16 hexadecimal digits.
std::string record_check(const json& line) {
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx",
                static_cast<unsigned long long>(derive_seed(0, dump(checked_part(line)))));
  return hex;
}

// A line's check field: required in runs whose manifest is sealed, and equal to the check of
// the line's content.
Result<Ok> verify_check(const json& j, bool required) {
  if (!j.contains("check")) {
    if (required) return invalid_input("missing field 'check'");
    return Ok{};
  }
  if (!j["check"].is_string() || j["check"].get<std::string>() != record_check(j)) {
    return invalid_input("check: does not match the line (changed after casevac wrote it)");
  }
  return Ok{};
}

// The record of one line, checked against the plan's unit of that name.
Result<UnitRecord> unit_of_line(std::string_view line, const ReplicationPlan& plan,
                                const std::map<std::string_view, const PlannedUnit*>& by_name,
                                bool checks_required) {
  auto parsed = parse_strict_json(line);
  if (!parsed) {
    const bool limit = parsed.error().code == ErrorCode::kLimitExceeded;
    return invalid_input(limit ? parsed.error().message : "not valid JSON");
  }
  if (!parsed->duplicates.empty()) return invalid_input(parsed->duplicates.front());
  const json& j = parsed->value;
  CASEVAC_TRY(UnitRecord record, record_from_json(j));
  const auto it = by_name.find(record.name);
  if (it == by_name.end())
    return invalid_input("unit " + in_quotes(record.name) + " is not a unit of this run");
  const PlannedUnit& unit = *it->second;
  const PlannedTable& table = plan.tables[unit.table];
  if (record.table != table.definition->number || record.column != table.columns[unit.column].key ||
      record.index != unit.index || record.seed != unit.seed) {
    return invalid_input("unit " + in_quotes(record.name) +
                         ": its table, column, index or seed differ from the run's");
  }
  CASEVAC_CHECK_OK(check_outcome(record.outcome, table.definition->outcome_fields));
  CASEVAC_CHECK_OK(verify_check(j, checks_required));
  return record;
}

}  // namespace

// Appends a unit's line and its newline in one write, so a kill leaves at most one torn line.
Result<Ok> append_line(int fd, const std::string& line, const std::string& path) {
  const std::string text = line + "\n";
  const ssize_t written = ::write(fd, text.data(), text.size());
  if (written != static_cast<ssize_t>(text.size())) {
    return invalid_input(path + ": cannot append (" + std::strerror(errno) + ")");
  }
  return Ok{};
}

// Rewrites units.jsonl with exactly `records` (drops corrupt lines), atomically.
Result<Ok> rewrite_units(const std::string& path, const std::vector<UnitRecord>& records) {
  std::string content;
  for (const UnitRecord& r : records) content += dump(to_json(r)) + "\n";
  return write_file_atomically(path, content);
}

std::optional<int> small_integer(const json& value) {
  if (value.is_number_unsigned()) {
    const uint64_t n = value.get<uint64_t>();
    return n <= static_cast<uint64_t>(std::numeric_limits<int>::max())
               ? std::optional<int>(static_cast<int>(n))
               : std::nullopt;
  }
  if (!value.is_number_integer()) return std::nullopt;
  const int64_t n = value.get<int64_t>();
  return n >= std::numeric_limits<int>::min() && n <= std::numeric_limits<int>::max()
             ? std::optional<int>(static_cast<int>(n))
             : std::nullopt;
}

json to_json(const UnitRecord& r) {
  json line = {{"unit", r.name},
               {"table", r.table},
               {"column", r.column},
               {"index", r.index},
               {"seed", std::to_string(r.seed)},
               {"outcome", r.outcome},
               {"seconds", r.seconds}};
  line["check"] = record_check(line);
  return line;
}

UnitsText parse_units(std::string_view text, const ReplicationPlan& plan, bool checks_required) {
  std::map<std::string_view, const PlannedUnit*> by_name;
  for (const PlannedUnit& unit : plan.units) by_name.emplace(unit.name, &unit);
  UnitsText units;
  units.unterminated = !text.empty() && text.back() != '\n';
  std::map<std::string, std::pair<int, std::size_t>> first_line;  // unit: its line, its record
  std::vector<bool> conflicting;
  for (int number = 1; !text.empty(); ++number) {
    const std::size_t end = text.find('\n');
    const std::string_view line = text.substr(0, end);
    text = end == std::string_view::npos ? std::string_view() : text.substr(end + 1);
    const std::string where = "line " + std::to_string(number) + ": ";
    if (line.empty()) {
      units.corrupt.push_back(where + "an empty line (casevac writes none)");
      continue;
    }
    auto record = unit_of_line(line, plan, by_name, checks_required);
    if (!record) {
      units.corrupt.push_back(where + record.error().message);
      continue;
    }
    const auto [first, inserted] =
        first_line.emplace(record->name, std::pair{number, units.records.size()});
    if (inserted) {
      units.records.push_back(std::move(record).value());
      conflicting.push_back(false);
      continue;
    }
    const auto& [line_number, index] = first->second;
    const bool same = units.records[index].outcome == record->outcome;
    units.corrupt.push_back(where + "unit " + in_quotes(record->name) +
                            (same ? " repeats line " + std::to_string(line_number)
                                  : " conflicts with line " + std::to_string(line_number) +
                                        " (another outcome); both are dropped"));
    if (!same) conflicting[index] = true;
  }
  std::vector<UnitRecord> kept;
  for (std::size_t i = 0; i < units.records.size(); ++i) {
    if (!conflicting[i]) kept.push_back(std::move(units.records[i]));
  }
  units.records = std::move(kept);
  return units;
}

Result<UnitsText> read_units(const std::string& path, const ReplicationPlan& plan, bool strict,
                             bool checks_required) {
  CASEVAC_TRY(const std::string text, read_own_file(path, kUnitsLimit));
  UnitsText units = parse_units(text, plan, checks_required);
  for (const std::string& corrupt : units.corrupt) {
    CASEVAC_CHECK_OK(
        corruption(path + " " + corrupt, strict, "skipped (a resume reruns what is missing)"));
  }
  return units;
}

}  // namespace casevac::cli
