#!/usr/bin/env bash
# The full test run (what CI runs): installs what is missing, builds every preset and runs every
# suite: native doctest (release and ASan/UBSan debug) under ctest, the same doctest sources
# under node, node:test for the JavaScript surface of the WebAssembly module, and the web page in
# headless chromium (tests/web/, screenshots in build/wasm-release/test-output/).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
export NODE_PATH=/usr/share/nodejs

for preset in native-release native-debug wasm-release; do
  echo "== $preset: configure and build"
  cmake --preset "$preset" >/dev/null
  cmake --build --preset "$preset"
done
for preset in native-release native-debug wasm-release; do
  echo "== $preset: tests"
  ctest --preset "$preset"
done
echo "== all tests passed"
