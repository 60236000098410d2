#!/usr/bin/env bash
# The full test run (what CI runs): installs what is missing, builds every preset and runs every
# suite: native doctest (release and ASan/UBSan debug) under ctest, the same doctest sources
# under node, node:test for the JavaScript surface of the WebAssembly module, the web page in
# headless chromium (tests/web/, screenshots in build/wasm-release/test-output/), and every fuzz
# target on a fixed set of inputs (in native-debug's ctest; longer runs: scripts/fuzz.sh), and,
# after native-release's tests, scripts/slurm/replicate.sbatch through a single-node Slurm started
# here (tests/slurm/slurm_test.sh; root, or sudo, needed).
set -euo pipefail
cd "$(dirname "$0")/.."
if [ $# -gt 0 ]; then
  echo "test.sh: takes no options (got '$1')" >&2
  exit 2
fi
scripts/setup.sh
export NODE_PATH=/usr/share/nodejs
# Debian's tools, which setup.sh installs, ahead of any shim earlier in PATH: emcc starts python3 at
# every call and the CLI tests start it 85 times per build, and a pyenv shim costs 0.3 s per start.
export PATH="/usr/bin:$PATH"

# stage NAME COMMAND...: runs COMMAND and says how long it took (the CI log's time budget).
stage() {
  local name=$1 begin=$SECONDS
  shift
  echo "== $name"
  "$@"
  echo "== $name: $((SECONDS - begin)) s"
}
for preset in native-release native-debug wasm-release; do
  cmake --preset "$preset" >/dev/null
  stage "$preset: build" cmake --build --preset "$preset"
done
# The Slurm test starts slurmctld, slurmd and munged (as root) and stops them again.
as_root=()
[ "$(id -u)" -eq 0 ] || as_root=(sudo)
# native-debug's tests include the fuzz targets (ctest entries fuzz.<target>), each on a fixed
# number of inputs from a fixed seed, so every run tries the same inputs. Longer runs:
# scripts/fuzz.sh TARGET SECONDS. The Slurm test runs the release binary, after its own tests.
for preset in native-release native-debug wasm-release; do
  stage "$preset: tests" ctest --preset "$preset"
  if [ "$preset" = native-release ]; then
    stage "slurm: job array and dependent merge" \
      "${as_root[@]}" bash tests/slurm/slurm_test.sh build/native-release/native/casevac
  fi
done
echo "== all tests passed in $SECONDS s"
