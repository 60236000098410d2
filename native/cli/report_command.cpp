// `casevac report DIR`: DIR/report.md and DIR/report.html from a replicate or compare --out
// directory, read under a shared lock, every corruption named.
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "cli/commands.h"
#include "cli/table_run.h"
#include "io/errors.h"
#include "replicate/report/report.h"

namespace casevac::cli {
namespace {

int run_report(const std::string& dir, bool strict) {
  auto run = load_run(dir, strict);
  if (!run) return report_error("report", run.error());
  if (run->records.empty()) {
    return report_error("report", invalid_input(dir + ": holds no finished unit of its run" +
                                                (run->skipped_lines > 0
                                                     ? " (" + std::to_string(run->skipped_lines) +
                                                           " units.jsonl lines skipped)"
                                                     : std::string()) +
                                                ": nothing to report"));
  }
  return report_to("report", dir, run->plan, run->records, run->manifest);
}

}  // namespace

void add_report_command(CLI::App& app, std::function<int()>& run) {
  auto dir = std::make_shared<std::string>();
  auto strict = std::make_shared<bool>(false);
  CLI::App* report = app.add_subcommand(
      "report", "Write DIR/report.md and DIR/report.html from a replicate --out directory");
  report->add_option("DIR", *dir, "The replicate --out directory")
      ->required()
      ->check(CLI::ExistingDirectory);
  report->add_flag("--strict", *strict, "Stop at a corrupt units.jsonl line");
  report->callback(
      [dir, strict, &run] { run = [dir, strict] { return run_report(*dir, *strict); }; });
}

}  // namespace casevac::cli
