// `casevac merge --out DIR SHARD_DIR...`: the directories of shards (replicate --shard K/N) as
// one run, after checking they are shards of one run, each once and (unless --partial) whole.
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>

#include <CLI/CLI.hpp>

#include "casevac/game/strict_json.h"
#include "casevac/methods/json_forms.h"
#include "cli/commands.h"
#include "cli/flags.h"
#include "cli/table_run.h"
#include "io/errors.h"
#include "io/files.h"
#include "io/machine.h"
#include "replicate/engine/manifest.h"
#include "replicate/engine/run_directory.h"
#include "replicate/engine/units_file.h"
#include "replicate/report/report.h"

namespace casevac::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

int merge_failed(const Error& error) {
  return report_error("merge", error);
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
    return invalid_input(problem +
                         ": rerun its replicate command with the same --out (it "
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
    CASEVAC_TRY(const Shard shard,
                parse_shard(runs[i].manifest.value("shard", std::string("0/1"))));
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
      planned += unit.global_index % static_cast<std::size_t>(count) ==
                 static_cast<std::size_t>(shard.index);
    }
    if (runs[i].records.size() < planned) {
      CASEVAC_CHECK_OK(incomplete(dirs[i] + " (shard " + std::to_string(shard.index) + "/" +
                                      std::to_string(count) +
                                      ") is incomplete: " + std::to_string(runs[i].records.size()) +
                                      " of " + std::to_string(planned) + " units",
                                  partial));
    }
  }
  for (int k = 0; k < count; ++k) {
    if (seen.count(k) == 0) {
      CASEVAC_CHECK_OK(incomplete(
          "shard " + std::to_string(k) + "/" + std::to_string(count) + " is missing", partial));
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
  if (ec || !fs::is_directory(options.out))
    return invalid_input(shown + ": cannot create the directory");
  CASEVAC_TRY(DirectoryLock lock,
              DirectoryLock::acquire(options.out, shown, DirectoryLock::Mode::kExclusive));
  remove_leftovers(options.out);
  if (is_empty_directory(options.out)) return lock;
  const auto text = read_own_file(fs::path(options.out) / "manifest.json", kMaxInputBytes);
  const auto previous = text ? parse_strict_json(*text) : Result<StrictJson>(text.error());
  const bool same_merge = previous && previous->value.is_object() &&
                          previous->value.value("merged_from", json()) == json(options.shards);
  if (!same_merge) {
    return invalid_input(shown +
                         ": must be a new or empty directory, or one that an earlier "
                         "merge of the same shards wrote");
  }
  CASEVAC_CHECK_OK(check_run_files(options.out, shown));
  return lock;
}

int run_merge(const MergeOptions& options) {
  std::vector<LoadedRun> runs;
  for (const std::string& dir : options.shards) {
    auto run = load_run(dir, options.strict);
    if (!run) return merge_failed(run.error());
    runs.push_back(std::move(run).value());
  }
  auto checked = check_shards(runs, options.shards, options.partial);
  if (!checked) return merge_failed(checked.error());
  auto out_lock = prepare_merge_dir(options);
  if (!out_lock) return merge_failed(out_lock.error());
  std::map<std::string, UnitRecord> units;
  for (const LoadedRun& run : runs) {
    for (const UnitRecord& r : run.records) {
      const auto [it, inserted] = units.emplace(r.name, r);
      if (!inserted && it->second.outcome != r.outcome) {
        return merge_failed(
            invalid_input("unit " + r.name + " appears in two shards with different outcomes"));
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
  if (!text) return merge_failed(text.error());
  // The manifest first: a merge cut short leaves a directory that names its shards, which the
  // same merge then writes again.
  auto written = write_file_atomically(fs::path(options.out) / "manifest.json", *text);
  if (written) written = write_file_atomically(fs::path(options.out) / "units.jsonl", lines);
  if (!written) return merge_failed(written.error());
  return report_to("merge", options.out, runs[0].plan, merged, manifest);
}

}  // namespace

void add_merge_command(CLI::App& app, std::function<int()>& run) {
  auto options = std::make_shared<MergeOptions>();
  CLI::App* merge = app.add_subcommand(
      "merge", "Combine the --out directories of shards (replicate --shard K/N) into one");
  merge->add_option("--out", options->out, "New directory for the merged run")
      ->required()
      ->check(non_empty_path());
  merge->add_option("SHARD_DIR", options->shards, "Shard directories")
      ->required()
      ->check(CLI::ExistingDirectory);
  merge->add_flag("--strict", options->strict, "Stop at a corrupt units.jsonl line");
  merge->add_flag(
      "--partial", options->partial,
      "Merge even when a shard is missing or incomplete (a warning instead of an error)");
  merge->callback([options, &run] { run = [options] { return run_merge(*options); }; });
}

}  // namespace casevac::cli
