#!/usr/bin/env bash
# The full test run (what CI runs): installs what is missing, builds every preset and runs every
# suite: native doctest (release and ASan/UBSan debug) under ctest, the same doctest sources
# under node, node:test for the JavaScript surface of the WebAssembly module, the web page in
# headless chromium (tests/web/, screenshots in build/wasm-release/test-output/), and every fuzz
# target on a fixed set of inputs (in native-debug's ctest; longer runs: scripts/fuzz.sh).
#   --slurm  also start a single-node Slurm here and run the job-array script through it
set -euo pipefail
cd "$(dirname "$0")/.."
slurm=()
for arg in "$@"; do
  case "$arg" in
    --slurm) slurm=(--slurm) ;;
    *) echo "test.sh: unknown option '$arg' (known: --slurm)" >&2; exit 2 ;;
  esac
done
scripts/setup.sh "${slurm[@]}"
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
# native-debug's tests include the fuzz targets (ctest entries fuzz.<target>), each on a fixed
# number of inputs from a fixed seed, so every run tries the same inputs. Longer runs:
# scripts/fuzz.sh TARGET SECONDS.
for preset in native-release native-debug wasm-release; do
  stage "$preset: tests" ctest --preset "$preset"
done
if [ ${#slurm[@]} -gt 0 ]; then
  echo "== Slurm: job array and dependent merge on a single-node cluster"
  bash tests/slurm/slurm_test.sh build/native-release/native/casevac
fi
echo "== all tests passed in $SECONDS s"
