// casevac: the command line. Exit codes: 0 done, 1 internal failure, 2 bad input.
#include <cstdio>
#include <functional>
#include <iostream>

#include <CLI/CLI.hpp>

#include "cli_support.h"
#include "commands.h"

int main(int argc, char** argv) {
  using namespace casevac::cli;
  CLI::App app{"casevac: UAV reward-collecting games against patrolling adversaries.\n"
               "Reproduces 'Solving reward-collecting problems with UAVs: a comparison of online "
               "optimization and Q-learning' and runs any scenario."};
  app.set_version_flag("--version", version_line());
  app.require_subcommand(1);
  for (int i = 0; i < argc; ++i) invocation() += (i > 0 ? " " : "") + std::string(argv[i]);
  std::function<int()> run;
  add_optimum_command(app, run);
  add_run_command(app, run);
  add_replicate_command(app, run);
  add_report_commands(app, run);
  std::string known;
  bool is_known = false;
  for (const CLI::App* command : app.get_subcommands({})) {
    known += (known.empty() ? "" : ", ") + command->get_name();
    is_known = is_known || (argc > 1 && command->get_name() == argv[1]);
  }
  if (argc > 1 && argv[1][0] != '-' && !is_known) {
    std::cerr << "casevac: unknown command '" << argv[1] << "' (commands: " << known << ")\n";
    return kExitBadInput;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);  // prints help, version or the error
    return code == 0 ? kExitOk : kExitBadInput;
  }
  return run ? run() : kExitBadInput;
}
