#include "runner.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <mutex>
#include <system_error>
#include <thread>

#include "casevac/game/rng.h"
#include "casevac/game/strict_json.h"
#include "casevac/session/json_forms.h"
#include "casevac/session/registry.h"
#include "cli_support.h"
#include "manifest.h"
#include "run_directory.h"

namespace casevac::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// A units.jsonl line's record, every field checked; the unit's own checks come after.
Result<UnitRecord> record_from_json(const json& j) {
  static constexpr std::string_view kFields[] = {"unit", "table", "column", "index",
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

Result<Ok> check_outcome(const json& outcome, const std::vector<OutcomeField>& fields) {
  for (const OutcomeField& field : fields) {
    const json::json_pointer pointer(field.pointer);
    const json* value = outcome.contains(pointer) ? &outcome.at(pointer) : nullptr;
    if (value == nullptr) {
      const json::json_pointer parent = pointer.parent_pointer();
      const bool parent_there =
          parent.empty() || (outcome.contains(parent) && !outcome.at(parent).is_null());
      if (field.presence == OutcomeField::kOptional ||
          (field.presence == OutcomeField::kWithParent && !parent_there)) {
        continue;
      }
    }
    const bool fits = value != nullptr && ((field.nullable && value->is_null()) ||
                                           (field.kind == OutcomeField::kBoolean  ? value->is_boolean()
                                            : field.kind == OutcomeField::kNumber ? value->is_number()
                                            : field.kind == OutcomeField::kString ? value->is_string()
                                                                                  : value->is_object()));
    if (!fits) {
      const char* kind = field.kind == OutcomeField::kBoolean  ? "a boolean"
                         : field.kind == OutcomeField::kNumber ? "a number"
                         : field.kind == OutcomeField::kString ? "a string"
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
  if (it == by_name.end()) return invalid_input("unit " + in_quotes(record.name) + " is not a unit of this run");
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

class Progress {
 public:
  Progress(const ReplicationPlan& plan, std::size_t total, ProgressStyle style)
      : plan_(&plan), total_(total), style_(style), start_(std::chrono::steady_clock::now()) {}

  void finished(const PlannedUnit& unit, double seconds) {
    std::lock_guard lock(mutex_);
    ++done_;
    ++done_by_table_[unit.table];
    const PlannedTable& table = plan_->tables[unit.table];
    if (style_ == ProgressStyle::kNone) return;
    if (style_ == ProgressStyle::kLines) {
      std::fprintf(stderr, "[%zu/%zu] %s %.3fs\n", done_, total_, unit.name.c_str(), seconds);
      return;
    }
    std::size_t table_total = 0;
    for (const Column& c : table.columns) table_total += static_cast<std::size_t>(c.units);
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double eta = elapsed / static_cast<double>(done_) * static_cast<double>(total_ - done_);
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(kWidth * done_ / std::max<std::size_t>(total_, 1));
    std::fprintf(stderr, "\r[%s%s] %zu/%zu  table %d (%s): %zu/%zu  ETA %s   ",
                 std::string(filled, '#').c_str(), std::string(kWidth - filled, '.').c_str(), done_,
                 total_, table.definition->number, std::string(profile_name(table.settings.profile)).c_str(),
                 done_by_table_[unit.table], table_total, format_eta(eta).c_str());
    if (done_ == total_) std::fprintf(stderr, "\n");
  }

 private:
  static std::string format_eta(double seconds) {
    char buffer[32];
    const int s = static_cast<int>(seconds + 0.5);
    std::snprintf(buffer, sizeof buffer, "%d:%02d:%02d", s / 3600, s / 60 % 60, s % 60);
    return buffer;
  }

  const ReplicationPlan* plan_;
  std::size_t total_;
  ProgressStyle style_;
  std::size_t done_ = 0;
  std::map<int, std::size_t> done_by_table_;
  std::chrono::steady_clock::time_point start_;
  std::mutex mutex_;
};

// The directory the run writes to, locked, and the units it holds already: a new or empty
// directory (once the leftovers of a run killed before its manifest was written are removed),
// or a run of the same identity whose manifest was not edited since it was written.
Result<UnitsText> prepare_out_dir(const ReplicationPlan& plan, const RunnerOptions& options,
                                  std::optional<DirectoryLock>& lock) {
  const fs::path dir(options.out_dir);
  const std::string shown = "--out " + options.out_dir;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) return invalid_input(shown + ": cannot create the directory");
  CASEVAC_TRY(lock, DirectoryLock::acquire(dir, shown, DirectoryLock::Mode::kExclusive));
  remove_leftovers(dir);
  const fs::path manifest_path = dir / "manifest.json";
  if (!fs::exists(fs::symlink_status(manifest_path, ec))) {
    if (!is_empty_directory(dir)) {
      return invalid_input(shown +
                           ": the directory is not empty and holds no casevac run (manifest.json)");
    }
    return UnitsText{};
  }
  CASEVAC_TRY(const ManifestFile previous, read_manifest(options.out_dir, options.strict));
  if (previous.sealed && !previous.intact) {
    return invalid_input(shown + ": its manifest.json was edited after the run wrote it, so its "
                                 "units cannot be trusted; use another directory");
  }
  std::vector<std::string> fields = identity_fields(options.manifest);
  fields.push_back("shard");
  for (const std::string& field : fields) {
    const json there = previous.manifest.value(field, json());
    const json now = options.manifest.value(field, json());
    if (there != now) {
      return invalid_input(shown + ": holds a run with a different " + field + " (" + dump(there) +
                           " there, " + dump(now) + " now); use another directory");
    }
  }
  CASEVAC_CHECK_OK(check_run_files(dir, shown));
  const fs::path units_path = dir / "units.jsonl";
  if (!fs::exists(fs::symlink_status(units_path, ec))) return UnitsText{};
  CASEVAC_TRY(UnitsText units, read_units(units_path.string(), plan, options.strict, previous.sealed));
  units.sealed = previous.sealed;
  return units;
}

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

}  // namespace

std::optional<int> small_integer(const json& value) {
  if (value.is_number_unsigned()) {
    const uint64_t n = value.get<uint64_t>();
    return n <= static_cast<uint64_t>(std::numeric_limits<int>::max()) ? std::optional<int>(static_cast<int>(n))
                                                                       : std::nullopt;
  }
  if (!value.is_number_integer()) return std::nullopt;
  const int64_t n = value.get<int64_t>();
  return n >= std::numeric_limits<int>::min() && n <= std::numeric_limits<int>::max()
             ? std::optional<int>(static_cast<int>(n))
             : std::nullopt;
}

std::atomic<bool>& interrupt_flag() {
  static std::atomic<bool> flag{false};
  return flag;
}

json to_json(const UnitRecord& r) {
  json line = {{"unit", r.name},       {"table", r.table},     {"column", r.column},
               {"index", r.index},     {"seed", std::to_string(r.seed)},
               {"outcome", r.outcome}, {"seconds", r.seconds}};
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
    CASEVAC_CHECK_OK(corruption(path + " " + corrupt, strict, "skipped (a resume reruns what is missing)"));
  }
  return units;
}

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
      number(view.substr(slash + 1), shard.count) && shard.count >= 1 && shard.count <= kMaxShards &&
      shard.index < shard.count) {
    return shard;
  }
  return invalid_input("--shard: expected K/N with 0 <= K < N <= " + std::to_string(kMaxShards) +
                       " (got " + in_quotes(text) + ")");
}

Result<ReplicationPlan> make_plan(const std::vector<int>& tables, const std::vector<Profile>& profiles,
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

Result<RunOutcome> run_plan(const ReplicationPlan& plan, const RunnerOptions& options) {
  RunOutcome outcome;
  std::map<std::string, UnitRecord> finished;
  std::string units_path;
  std::optional<DirectoryLock> out_lock;
  if (!options.out_dir.empty()) {
    // Before the directory is made: a manifest too long to read back is refused up front.
    CASEVAC_TRY(const std::string manifest, manifest_text(options.manifest));
    CASEVAC_TRY(const UnitsText previous, prepare_out_dir(plan, options, out_lock));
    outcome.skipped_lines = previous.corrupt.size();
    for (const UnitRecord& r : previous.records) finished.emplace(r.name, r);
    units_path = (fs::path(options.out_dir) / "units.jsonl").string();
    // Corrupt lines and an unterminated last line are repaired first, so that appending starts
    // on a line of its own; the lines of an unsealed run get their checks.
    if (!previous.corrupt.empty() || previous.unterminated ||
        (!previous.sealed && !previous.records.empty())) {
      std::vector<UnitRecord> kept;
      for (const auto& [name, r] : finished) kept.push_back(r);
      CASEVAC_CHECK_OK(rewrite_units(units_path, kept));
    }
    CASEVAC_CHECK_OK(write_file_atomically(fs::path(options.out_dir) / "manifest.json", manifest));
  }
  std::vector<const PlannedUnit*> todo;
  std::size_t in_shard = 0;
  for (const PlannedUnit& unit : plan.units) {
    if (unit.global_index % static_cast<std::size_t>(options.shard.count) !=
        static_cast<std::size_t>(options.shard.index)) {
      continue;
    }
    ++in_shard;
    if (finished.count(unit.name) == 0) todo.push_back(&unit);
  }
  outcome.resumed = in_shard - todo.size();
  int units_fd = -1;
  if (!units_path.empty()) {
    units_fd = ::open(units_path.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0666);
    if (units_fd < 0) return invalid_input(units_path + ": cannot append");
  }
  Progress progress(plan, todo.size(), options.progress);
  std::mutex mutex;
  std::atomic<std::size_t> next{0};
  std::optional<Error> failure;
  const auto fail = [&](Error error) {  // with the mutex held
    if (!failure) failure = std::move(error);
    interrupt_flag().store(true);
  };
  auto worker = [&] {
    while (!interrupt_flag().load()) {
      const std::size_t i = next.fetch_add(1);
      if (i >= todo.size()) return;
      const PlannedUnit& unit = *todo[i];
      const PlannedTable& table = plan.tables[unit.table];
      const Column& column = table.columns[unit.column];
      const auto started = std::chrono::steady_clock::now();
      Result<json> result = Error{ErrorCode::kInternal, ""};
      try {
        result = column.run(unit.index, unit.seed);
      } catch (const std::exception& e) {  // a thread must not end the process
        result = Error{ErrorCode::kInternal, std::string("internal error: ") + e.what()};
      }
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      std::lock_guard lock(mutex);
      if (!result) {
        fail(Error{result.error().code, unit.name + ": " + result.error().message});
        return;
      }
      UnitRecord record{unit.name, table.definition->number, column.key, unit.index,
                        unit.seed, std::move(result).value(), seconds};
      if (units_fd >= 0) {
        if (auto appended = append_line(units_fd, dump(to_json(record)), units_path); !appended) {
          fail(appended.error());
          return;
        }
      }
      finished.emplace(record.name, std::move(record));
      progress.finished(unit, seconds);
    }
  };
  // No more threads than units; where the system starts fewer, the ones started run every unit
  // (results do not depend on the thread count).
  const std::size_t wanted = std::clamp<std::size_t>(todo.size(), 1, std::max(1, options.jobs));
  std::vector<std::thread> threads;
  while (threads.size() < wanted) {
    try {
      threads.emplace_back(worker);
    } catch (const std::system_error& e) {
      if (threads.empty()) {
        fail(Error{ErrorCode::kInternal, std::string("cannot start a thread (") + e.what() + ")"});
        break;
      }
      std::cerr << "casevac: warning: --jobs " << options.jobs << ": the system started "
                << threads.size() << " threads, not " << wanted << " (" << one_line(e.what())
                << "); they run every unit\n";
      break;
    }
  }
  for (std::thread& t : threads) t.join();
  if (units_fd >= 0) ::close(units_fd);
  if (failure) return *failure;
  for (const PlannedUnit& unit : plan.units) {
    const auto it = finished.find(unit.name);
    if (it != finished.end()) outcome.records.push_back(it->second);
  }
  for (const PlannedUnit* unit : todo) outcome.remaining += finished.count(unit->name) == 0;
  outcome.interrupted = interrupt_flag().load() && outcome.remaining > 0;
  return outcome;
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
