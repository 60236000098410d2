#include "runner.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <thread>

#include "casevac/game/rng.h"
#include "cli_support.h"
#include "manifest.h"

namespace casevac::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

Result<UnitRecord> record_from_json(const json& j) {
  if (!j.is_object() || !j.contains("unit") || !j["unit"].is_string() || !j.contains("seed") ||
      !j["seed"].is_string() || !j.contains("outcome") || !j.contains("seconds") ||
      !j["seconds"].is_number()) {
    return invalid_input("not a unit record (needs unit, seed, outcome, seconds)");
  }
  UnitRecord r;
  r.name = j["unit"].get<std::string>();
  r.table = j.value("table", 0);
  r.column = j.value("column", std::string());
  r.index = j.value("index", 0);
  r.seed = std::stoull(j["seed"].get<std::string>());
  r.outcome = j["outcome"];
  r.seconds = j["seconds"].get<double>();
  return r;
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

// Checks out_dir: empty/new, or a run of the same identity (then returns its units).
Result<std::vector<UnitRecord>> prepare_out_dir(const RunnerOptions& options, std::size_t& skipped) {
  const fs::path dir(options.out_dir);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    return invalid_input("--out " + options.out_dir + ": cannot create the directory");
  }
  const fs::path manifest_path = dir / "manifest.json";
  if (!fs::exists(manifest_path)) {
    if (!fs::is_empty(dir)) {
      return invalid_input("--out " + options.out_dir +
                           ": the directory is not empty and holds no casevac run (manifest.json)");
    }
    return std::vector<UnitRecord>{};
  }
  CASEVAC_TRY(const json previous, read_manifest(options.out_dir));
  std::vector<std::string> fields = identity_fields(options.manifest);
  fields.push_back("shard");
  for (const std::string& field : fields) {
    if (previous.value(field, json()) != options.manifest.value(field, json())) {
      return invalid_input("--out " + options.out_dir + ": holds a run with a different " + field +
                           " (" + previous.value(field, json()).dump() + " there, " +
                           options.manifest.value(field, json()).dump() +
                           " now); use another directory");
    }
  }
  const fs::path units_path = dir / "units.jsonl";
  if (!fs::exists(units_path)) return std::vector<UnitRecord>{};
  return read_units(units_path.string(), options.strict, skipped);
}

// Rewrites units.jsonl with exactly `records` (drops corrupt lines), atomically.
Result<Ok> rewrite_units(const std::string& path, const std::vector<UnitRecord>& records) {
  std::string content;
  for (const UnitRecord& r : records) content += to_json(r).dump() + "\n";
  return write_file_atomically(path, content);
}

}  // namespace

std::atomic<bool>& interrupt_flag() {
  static std::atomic<bool> flag{false};
  return flag;
}

json to_json(const UnitRecord& r) {
  return {{"unit", r.name},       {"table", r.table},     {"column", r.column},
          {"index", r.index},     {"seed", std::to_string(r.seed)},
          {"outcome", r.outcome}, {"seconds", r.seconds}};
}

Result<std::vector<UnitRecord>> read_units(const std::string& path, bool strict,
                                           std::size_t& skipped_lines) {
  std::ifstream in(path);
  if (!in) return invalid_input(path + ": cannot open");
  std::vector<UnitRecord> records;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    const json j = json::parse(line, nullptr, false);
    auto record = j.is_discarded() ? Result<UnitRecord>(invalid_input("not valid JSON"))
                                   : record_from_json(j);
    if (!record) {
      const std::string message =
          path + " line " + std::to_string(number) + ": " + record.error().message;
      if (strict) return invalid_input(message + " (--strict)");
      std::cerr << "casevac: " << message << "; skipped (the unit reruns)\n";
      ++skipped_lines;
      continue;
    }
    records.push_back(std::move(record).value());
  }
  return records;
}

Result<Shard> parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  int k = -1;
  int n = 0;
  if (slash != std::string::npos &&
      std::sscanf(text.c_str(), "%d/%d", &k, &n) == 2 &&
      text.find_first_not_of("0123456789/") == std::string::npos && n >= 1 && k >= 0 && k < n) {
    return Shard{k, n};
  }
  return invalid_input("--shard: expected K/N with 0 <= K < N (got '" + text + "')");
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
      CASEVAC_TRY(std::vector<Column> columns, definition->columns(with_profile));
      plan.tables.push_back({definition, with_profile, std::move(columns)});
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
        unit.name = unit_name(table.definition->number, table.settings.profile,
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
  if (!options.out_dir.empty()) {
    CASEVAC_TRY(const auto previous, prepare_out_dir(options, outcome.skipped_lines));
    for (const UnitRecord& r : previous) finished.emplace(r.name, r);  // first record wins
    units_path = (fs::path(options.out_dir) / "units.jsonl").string();
    std::vector<UnitRecord> kept;
    for (const auto& [name, r] : finished) kept.push_back(r);
    if (outcome.skipped_lines > 0 || kept.size() != previous.size()) {
      CASEVAC_CHECK_OK(rewrite_units(units_path, kept));
    }
    CASEVAC_CHECK_OK(write_file_atomically(fs::path(options.out_dir) / "manifest.json",
                                           options.manifest.dump(2) + "\n"));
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
  std::ofstream units_file;
  if (!units_path.empty()) {
    units_file.open(units_path, std::ios::app);
    if (!units_file) return invalid_input(units_path + ": cannot append");
  }
  Progress progress(plan, todo.size(), options.progress);
  std::mutex mutex;
  std::atomic<std::size_t> next{0};
  std::optional<Error> failure;
  auto worker = [&] {
    while (!interrupt_flag().load()) {
      const std::size_t i = next.fetch_add(1);
      if (i >= todo.size()) return;
      const PlannedUnit& unit = *todo[i];
      const PlannedTable& table = plan.tables[unit.table];
      const Column& column = table.columns[unit.column];
      const auto started = std::chrono::steady_clock::now();
      auto result = column.run(unit.index, unit.seed);
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      std::lock_guard lock(mutex);
      if (!result) {
        if (!failure) failure = Error{result.error().code, unit.name + ": " + result.error().message};
        interrupt_flag().store(true);
        return;
      }
      UnitRecord record{unit.name, table.definition->number, column.key, unit.index,
                        unit.seed, std::move(result).value(), seconds};
      if (units_file.is_open()) {
        units_file << to_json(record).dump() << "\n";
        units_file.flush();
      }
      finished.emplace(record.name, std::move(record));
      progress.finished(unit, seconds);
    }
  };
  std::vector<std::thread> threads;
  for (int j = 0; j < std::max(1, options.jobs); ++j) threads.emplace_back(worker);
  for (std::thread& t : threads) t.join();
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
