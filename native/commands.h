// The casevac subcommands. Each registers its options on the app and, when selected, sets `run`
// to its action (which returns the exit code).
#pragma once

#include <functional>

namespace CLI {
class App;
}  // namespace CLI

namespace casevac::cli {

void add_optimum_command(CLI::App& app, std::function<int()>& run);
void add_run_command(CLI::App& app, std::function<int()>& run);
void add_replicate_command(CLI::App& app, std::function<int()>& run);
void add_compare_command(CLI::App& app, std::function<int()>& run);
void add_report_commands(CLI::App& app, std::function<int()>& run);

}  // namespace casevac::cli
