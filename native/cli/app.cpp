// The casevac command line's app: every subcommand registered on one CLI11 app, then parsed.
#include <functional>
#include <string>

#include <CLI/CLI.hpp>

#include "cli/commands.h"
#include "io/errors.h"
#include "io/machine.h"

namespace casevac::cli {

int run_cli(int argc, char** argv) {
  CLI::App app{
      "casevac: UAV reward-collecting games against patrolling adversaries.\n"
      "Reproduces 'Solving reward-collecting problems with UAVs: a comparison of online "
      "optimization and Q-learning' and runs any scenario."};
  app.set_version_flag("--version", version_line());
  app.require_subcommand(1);
  for (int i = 0; i < argc; ++i) invocation() += (i > 0 ? " " : "") + std::string(argv[i]);
  std::function<int()> run;
  add_optimum_command(app, run);
  add_run_command(app, run);
  add_replicate_command(app, run);
  add_compare_command(app, run);
  add_report_command(app, run);
  add_merge_command(app, run);
  add_score_command(app, run);
  std::string known;
  bool is_known = false;
  for (const CLI::App* command : app.get_subcommands({})) {
    known += (known.empty() ? "" : ", ") + command->get_name();
    is_known = is_known || (argc > 1 && command->get_name() == argv[1]);
  }
  if (argc > 1 && argv[1][0] != '-' && !is_known) {
    return report_error("",
                        casevac::invalid_input("unknown command " + casevac::in_quotes(argv[1]) +
                                               " (commands: " + known + ")"));
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success))
      return app.exit(e);  // help, version
    const std::string command = argc > 1 && is_known ? argv[1] : "";
    return report_error(command, casevac::invalid_input(e.what()));
  }
  return run ? run() : kExitBadInput;
}

}  // namespace casevac::cli
