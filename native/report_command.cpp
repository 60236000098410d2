// `casevac report DIR` and `casevac merge --out DIR SHARD_DIR...`.
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>

#include <CLI/CLI.hpp>

#include "casevac/game/strict_json.h"
#include "casevac/session/json_forms.h"
#include "cli_flags.h"
#include "cli_support.h"
#include "commands.h"
#include "replicate/manifest.h"
#include "replicate/render.h"
#include "replicate/report.h"
#include "replicate/run_directory.h"

namespace casevac::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

int fail(const char* command, const Error& error) { return report_error(command, error); }

// Summarises `records` of `plan`, writes DIR/report.{md,html} and prints the tables.
int report_to(const char* command, const std::string& dir, const ReplicationPlan& plan,
              const std::vector<UnitRecord>& records, const json& manifest) {
  auto summaries = summarize_plan(plan, records);
  if (!summaries) return fail(command, summaries.error());
  auto written = write_report(dir, *summaries, manifest);
  if (!written) return fail(command, written.error());
  for (const TableSummary& summary : *summaries) std::cout << render_text(summary) << "\n";
  std::cerr << "casevac " << command << ": wrote " << dir << "/report.md and report.html\n";
  return kExitOk;
}

int run_report(const std::string& dir, bool strict) {
  auto run = load_run(dir, strict);
  if (!run) return fail("report", run.error());
  if (run->records.empty()) {
    return fail("report", invalid_input(dir + ": holds no finished unit of its run" +
                                        (run->skipped_lines > 0
                                             ? " (" + std::to_string(run->skipped_lines) +
                                                   " units.jsonl lines skipped)"
                                             : std::string()) +
                                        ": nothing to report"));
  }
  return report_to("report", dir, run->plan, run->records, run->manifest);
}

struct MergeOptions {
  std::string out;
  std::vector<std::string> shards;
  bool strict = false;
  bool partial = false;
};

// A missing shard or unit: an error, or with --partial a warning on stderr.
Result<Ok> incomplete(const std::string& problem, bool partial) {
  if (!partial) {
    return invalid_input(problem + ": rerun its replicate command with the same --out (it "
                                   "resumes), or merge with --partial");
  }
  std::cerr << one_line("casevac merge: " + problem + "; the merged report is partial") << "\n";
  return Ok{};
}

// Checks that every shard belongs to the same run, no shard comes twice, and (unless partial)
// every shard is there with all its units.
Result<Ok> check_shards(const std::vector<LoadedRun>& runs, const std::vector<std::string>& dirs,
                        bool partial) {
  std::map<int, std::string> seen;
  int count = 0;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    for (const std::string& field : identity_fields(runs[0].manifest)) {
      if (runs[i].manifest.value(field, json()) != runs[0].manifest.value(field, json())) {
        return invalid_input(dirs[i] + " and " + dirs[0] + " are different runs: their " + field +
                             " differ (" + dump(runs[i].manifest.value(field, json())) + " vs " +
                             dump(runs[0].manifest.value(field, json())) + ")");
      }
    }
    CASEVAC_TRY(const Shard shard, parse_shard(runs[i].manifest.value("shard", std::string("0/1"))));
    if (i == 0) count = shard.count;
    if (shard.count != count) {
      return invalid_input(dirs[i] + ": shard " + std::to_string(shard.index) + "/" +
                           std::to_string(shard.count) + " does not match the shard count " +
                           std::to_string(count) + " of " + dirs[0]);
    }
    if (!seen.emplace(shard.index, dirs[i]).second) {
      return invalid_input(dirs[i] + " and " + seen[shard.index] + " are the same shard " +
                           std::to_string(shard.index) + "/" + std::to_string(count));
    }
    std::size_t planned = 0;
    for (const PlannedUnit& unit : runs[i].plan.units) {
      planned += unit.global_index % static_cast<std::size_t>(count) == static_cast<std::size_t>(shard.index);
    }
    if (runs[i].records.size() < planned) {
      CASEVAC_CHECK_OK(incomplete(dirs[i] + " (shard " + std::to_string(shard.index) + "/" +
                                      std::to_string(count) + ") is incomplete: " +
                                      std::to_string(runs[i].records.size()) + " of " +
                                      std::to_string(planned) + " units",
                                  partial));
    }
  }
  for (int k = 0; k < count; ++k) {
    if (seen.count(k) == 0) {
      CASEVAC_CHECK_OK(incomplete("shard " + std::to_string(k) + "/" + std::to_string(count) + " is missing", partial));
    }
  }
  return Ok{};
}

// The merge's --out, locked: new, empty once a killed write's leftovers are gone, or holding an
// earlier (or cut short) merge of the same shards, which is written again.
Result<DirectoryLock> prepare_merge_dir(const MergeOptions& options) {
  const std::string shown = "--out " + options.out;
  std::error_code ec;
  fs::create_directories(options.out, ec);
  if (ec || !fs::is_directory(options.out)) return invalid_input(shown + ": cannot create the directory");
  CASEVAC_TRY(DirectoryLock lock,
              DirectoryLock::acquire(options.out, shown, DirectoryLock::Mode::kExclusive));
  remove_leftovers(options.out);
  if (is_empty_directory(options.out)) return lock;
  const auto text = read_own_file(fs::path(options.out) / "manifest.json", kMaxInputBytes);
  const auto previous = text ? parse_strict_json(*text) : Result<StrictJson>(text.error());
  const bool same_merge = previous && previous->value.is_object() &&
                          previous->value.value("merged_from", json()) == json(options.shards);
  if (!same_merge) {
    return invalid_input(shown + ": must be a new or empty directory, or one that an earlier "
                                 "merge of the same shards wrote");
  }
  CASEVAC_CHECK_OK(check_run_files(options.out, shown));
  return lock;
}

int run_merge(const MergeOptions& options) {
  std::vector<LoadedRun> runs;
  for (const std::string& dir : options.shards) {
    auto run = load_run(dir, options.strict);
    if (!run) return fail("merge", run.error());
    runs.push_back(std::move(run).value());
  }
  auto checked = check_shards(runs, options.shards, options.partial);
  if (!checked) return fail("merge", checked.error());
  auto out_lock = prepare_merge_dir(options);
  if (!out_lock) return fail("merge", out_lock.error());
  std::map<std::string, UnitRecord> units;
  for (const LoadedRun& run : runs) {
    for (const UnitRecord& r : run.records) {
      const auto [it, inserted] = units.emplace(r.name, r);
      if (!inserted && it->second.outcome != r.outcome) {
        return fail("merge", invalid_input("unit " + r.name + " appears in two shards with different outcomes"));
      }
    }
  }
  std::vector<UnitRecord> merged;
  std::string lines;
  for (const PlannedUnit& unit : runs[0].plan.units) {
    const auto it = units.find(unit.name);
    if (it == units.end()) continue;
    merged.push_back(it->second);
    lines += dump(to_json(it->second)) + "\n";
  }
  json manifest = runs[0].manifest;
  manifest["shard"] = "0/1";
  manifest["merged_from"] = options.shards;
  manifest["command_line"] = invocation();
  seal_manifest(manifest);
  auto text = manifest_text(manifest);
  if (!text) return fail("merge", text.error());
  // The manifest first: a merge cut short leaves a directory that names its shards, which the
  // same merge then writes again.
  auto written = write_file_atomically(fs::path(options.out) / "manifest.json", *text);
  if (written) written = write_file_atomically(fs::path(options.out) / "units.jsonl", lines);
  if (!written) return fail("merge", written.error());
  return report_to("merge", options.out, runs[0].plan, merged, manifest);
}

}  // namespace

void add_report_commands(CLI::App& app, std::function<int()>& run) {
  auto dir = std::make_shared<std::string>();
  auto strict = std::make_shared<bool>(false);
  CLI::App* report = app.add_subcommand(
      "report", "Write DIR/report.md and DIR/report.html from a replicate --out directory");
  report->add_option("DIR", *dir, "The replicate --out directory")->required()->check(CLI::ExistingDirectory);
  report->add_flag("--strict", *strict, "Stop at a corrupt units.jsonl line");
  report->callback([dir, strict, &run] { run = [dir, strict] { return run_report(*dir, *strict); }; });

  auto options = std::make_shared<MergeOptions>();
  CLI::App* merge = app.add_subcommand(
      "merge", "Combine the --out directories of shards (replicate --shard K/N) into one");
  merge->add_option("--out", options->out, "New directory for the merged run")
      ->required()
      ->check(non_empty_path());
  merge->add_option("SHARD_DIR", options->shards, "Shard directories")->required()->check(CLI::ExistingDirectory);
  merge->add_flag("--strict", options->strict, "Stop at a corrupt units.jsonl line");
  merge->add_flag("--partial", options->partial,
                  "Merge even when a shard is missing or incomplete (a warning instead of an error)");
  merge->callback([options, &run] { run = [options] { return run_merge(*options); }; });
}

}  // namespace casevac::cli
