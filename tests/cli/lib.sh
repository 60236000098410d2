# Shared by the CLI test scripts, sourced with the script's own arguments CASEVAC_BINARY
# [ASSETS_DIR]: sets $casevac and $assets (absolute) and $work, a scratch directory removed on
# exit. `expect CODE PATTERN -- ARGS...` runs "$casevac" ARGS and checks the exit code and that
# PATTERN (grep -E) appears in stdout+stderr; failures are counted.
casevac=$(realpath "$1")
assets=
if [ $# -ge 2 ]; then assets=$(realpath "$2"); fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
expect() {
  local code=$1 pattern=$2
  shift 3
  local output status
  output=$("$casevac" "$@" 2>&1)
  status=$?
  if [ "$status" -ne "$code" ] || ! grep -Eq -- "$pattern" <<<"$output"; then
    fail "casevac $* -> exit $status (want $code); output: $(head -c 800 <<<"$output"); expected: $pattern"
  fi
}

# units_without_time FILE (also used by tests/slurm/slurm_test.sh).
source "$(dirname "${BASH_SOURCE[0]}")/units.sh"
