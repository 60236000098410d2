#include "replicate/engine/executor.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <system_error>
#include <thread>

#include "casevac/methods/json_forms.h"
#include "io/files.h"
#include "replicate/engine/manifest.h"
#include "replicate/engine/run_directory.h"
#include "replicate/engine/units_file.h"

namespace casevac::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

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
                 total_, table.definition->number,
                 std::string(profile_name(table.settings.profile)).c_str(),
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
    return invalid_input(shown +
                         ": its manifest.json was edited after the run wrote it, so its "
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
  CASEVAC_TRY(UnitsText units,
              read_units(units_path.string(), plan, options.strict, previous.sealed));
  units.sealed = previous.sealed;
  return units;
}

}  // namespace

std::atomic<bool>& interrupt_flag() {
  static std::atomic<bool> flag{false};
  return flag;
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
      UnitRecord record{unit.name, table.definition->number,  column.key, unit.index,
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

}  // namespace casevac::cli
