#!/usr/bin/env bash
# Usage: scripts/robustness.sh [CASEVAC_BINARY] [robustness.py options, e.g. --category flags]
# The long robustness probe (tests/robustness/robustness.py --full): thousands of generated and
# mutated scenario files, every flag's bad spellings, clashing output paths, kills at 100 moments of
# a run, corrupt run directories. Minutes to tens of minutes on 2 cores. Builds nothing: give it a
# built binary (default build/native-release/native/casevac). Exit 1 if any check failed.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
binary=$root/build/native-release/native/casevac
if [ $# -gt 0 ] && [ "${1#-}" = "$1" ]; then
  binary=$1
  shift
fi
if [ ! -x "$binary" ]; then
  echo "scripts/robustness.sh: $binary: no such binary (build it first, e.g. cmake --preset native-release && cmake --build --preset native-release)" >&2
  exit 2
fi
exec /usr/bin/python3 "$root/tests/robustness/robustness.py" --casevac "$binary" \
  --assets "$root/assets" --full "$@"
