#!/usr/bin/env bash
# The main job: installs what is missing, builds native and WebAssembly, prints the exact optimum
# of every scenario in assets/, replicates every available table of the paper at reduced size
# (beside the published figures, with build/replication/report.html), then serves the web page
# on http://127.0.0.1:8080 (Ctrl-C stops).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
export NODE_PATH=/usr/share/nodejs
for preset in native-release wasm-release; do
  cmake --preset "$preset" >/dev/null
  cmake --build --preset "$preset" >/dev/null
done

build/native-release/native/casevac optimum --scenario assets/scenarios/*.json --adversary all

echo
echo "Replicating every available table of the paper at reduced size (--quick)..."
rm -rf build/replication
build/native-release/native/casevac replicate --tables all --quick --jobs 2 --out build/replication
echo "Report: build/replication/report.html"

port=${CASEVAC_PORT:-8080}
echo
echo "Serving the web page on http://127.0.0.1:$port/ (Ctrl-C stops)"
exec python3 -m http.server "$port" --bind 127.0.0.1 --directory build/wasm-release/web
