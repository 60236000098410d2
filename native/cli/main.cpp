// casevac: the command line. Exit codes: 0 done, 1 internal failure (a lost standard output
// among them), 2 bad input; every message is one line on stderr, also when memory, the system or
// a bug fails the command.
#include <exception>
#include <iostream>
#include <new>
#include <system_error>

#include "cli/commands.h"
#include "io/errors.h"
#include "io/standard_streams.h"

using namespace casevac::cli;

int main(int argc, char** argv) {
  guard_standard_streams();
  try {
    const int code = run_cli(argc, argv);
    if (auto finished = finish_standard_output(); !finished && code == kExitOk) {
      return report_error("", finished.error());
    }
    return code;
  } catch (const std::bad_alloc&) {
    std::cerr << "casevac: out of memory (std::bad_alloc)\n";
  } catch (const std::system_error& e) {
    std::cerr << "casevac: system error: " << casevac::one_line(e.what()) << "\n";
  } catch (const std::exception& e) {
    std::cerr << "casevac: internal error: " << casevac::one_line(e.what()) << "\n";
  } catch (...) {
    std::cerr << "casevac: internal error (an unknown exception)\n";
  }
  return kExitInternal;
}
