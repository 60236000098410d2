// The casevac subcommands. Each registers its options on the app and, when selected, sets `run`
// to its action (which returns the exit code).
#pragma once

#include <functional>

namespace CLI {
class App;
}  // namespace CLI

namespace casevac::cli {

/// Parses the command line and runs the chosen subcommand; returns the exit code. Errors in the
/// input are one line on stderr and exit 2; exceptions propagate to main.
int run_cli(int argc, char** argv);

void add_optimum_command(CLI::App& app, std::function<int()>& run);
void add_run_command(CLI::App& app, std::function<int()>& run);
void add_replicate_command(CLI::App& app, std::function<int()>& run);
void add_compare_command(CLI::App& app, std::function<int()>& run);
void add_report_command(CLI::App& app, std::function<int()>& run);
void add_merge_command(CLI::App& app, std::function<int()>& run);
void add_score_command(CLI::App& app, std::function<int()>& run);

}  // namespace casevac::cli
