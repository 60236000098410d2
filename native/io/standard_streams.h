// Standard output as a result like any other: a command whose output is lost (closed, a full
// disk) fails, and closed standard streams never lend their numbers to the files it opens.
#pragma once

#include "casevac/game/result.h"

namespace casevac::cli {

/// Standard input, output and error that the caller closed are opened on /dev/null, so that no
/// file the command opens lands on their numbers; a closed standard output is remembered.
void guard_standard_streams();

/// Flushes standard output: Ok, or an error naming why the command's output was lost (closed,
/// a full disk, a broken pipe).
Result<Ok> finish_standard_output();

}  // namespace casevac::cli
