#!/usr/bin/env bash
# The main job: installs what is missing, builds native and WebAssembly, prints the exact optimum
# of every scenario in assets/, replicates every available table of the paper at reduced size
# (beside the published figures, with build/replication/report.html), compares every method
# against the exact optimum on every shipped scenario (build/comparison/), then serves the web page
# on http://127.0.0.1:8080 (Ctrl-C stops).
#
# Each stage prints one line with its progress and elapsed time (updated in place on a terminal);
# its full output goes to build/logs/<stage>.log, whose end is shown if the stage fails.
set -euo pipefail
cd "$(dirname "$0")/.."
started=$SECONDS
mkdir -p build/logs

elapsed() {
  local s=$((SECONDS - $1))
  printf '%dm%02ds' $((s / 60)) $((s % 60))
}

# stage NAME COMMAND...: runs COMMAND with its output in build/logs/NAME.log, showing how far the
# build is from the last "[done/total]" step Ninja printed.
stage() {
  local name=$1 log="build/logs/$1.log" begin=$SECONDS shown=""
  shift
  "$@" >"$log" 2>&1 &
  local pid=$!
  while kill -0 "$pid" 2>/dev/null; do
    local percent
    percent=$(grep -o '^\[[0-9]*/[0-9]*\]' "$log" 2>/dev/null | tail -n 1 |
              awk -F'[][/]' '$3 > 0 { printf "%d%%", 100 * $2 / $3 }' || true)
    local line="$name: ${percent:-working} ($(elapsed "$begin"))"
    if [ -t 1 ]; then
      printf '\r%-60s' "$line"
    elif [ -n "$percent" ] && [ "${percent%\%}" -ge "$(( ${shown:-0} + 10 ))" ]; then
      echo "$line"
      shown=${percent%\%}
    fi
    sleep 1
  done
  if ! wait "$pid"; then
    [ -t 1 ] && echo
    echo "$name: failed after $(elapsed "$begin"); the end of $log:" >&2
    tail -n 30 "$log" >&2
    exit 1
  fi
  [ -t 1 ] && printf '\r%-60s\r' ""
  echo "$name: done ($(elapsed "$begin"))"
}

echo "casevac: the first run on a fresh machine installs packages and compiles everything (the two"
echo "builds take about 3.5 minutes on 2 cores); later runs skip both. Logs: build/logs/"
stage setup scripts/setup.sh
export NODE_PATH=/usr/share/nodejs
# Debian's tools, which setup.sh installs, ahead of any shim earlier in PATH: emcc starts python3 at
# every call (one per compiled file), and a pyenv shim costs 0.3 s per start.
export PATH="/usr/bin:$PATH"
for preset in native-release wasm-release; do
  stage "$preset" bash -c "cmake --preset $preset && cmake --build --preset $preset"
done

build/native-release/native/casevac optimum --scenario assets/scenarios/*.json --adversary all

echo
echo "Replicating every available table of the paper at reduced size (--quick)..."
rm -rf build/replication
build/native-release/native/casevac replicate --tables all --quick --jobs 2 --out build/replication
echo "Report: build/replication/report.html"

echo
echo "The paper's question on every shipped scenario: every method (improved profiles) against the"
echo "exact optimum, 3 units each (--quick; the DQN's training takes most of the few minutes)..."
rm -rf build/comparison
build/native-release/native/casevac replicate --tables compare --profile improved --quick --jobs 2 \
  --out build/comparison
echo "Report: build/comparison/report.html"

port=${CASEVAC_PORT:-8080}
echo
echo "Ready in $(elapsed "$started"). Serving the web page on http://127.0.0.1:$port/ (Ctrl-C stops)"
exec python3 -m http.server "$port" --bind 127.0.0.1 --directory build/wasm-release/web
