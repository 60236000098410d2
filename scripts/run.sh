#!/usr/bin/env bash
# The main job: installs what is missing, builds native and WebAssembly, starts serving the web
# page on http://127.0.0.1:8080 (CASEVAC_PORT), then, while it serves, prints the exact optimum of
# every scenario in assets/, replicates every available table of the paper at reduced
# size (beside the published figures, with build/replication/report.html) and compares every
# method against the exact optimum on every shipped scenario (build/comparison/), and serves on
# until Ctrl-C. A second run rebuilds nothing that is up to date and resumes both run directories
# (their finished units are kept), so it serves within seconds.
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

# The page is served from here on; the server stops with the script (Ctrl-C, or an error).
port=${CASEVAC_PORT:-8080}
python3 -u -m http.server "$port" --bind 127.0.0.1 --directory build/wasm-release/web \
  >build/logs/server.log 2>&1 &
server=$!
trap 'kill "$server" 2>/dev/null || true' EXIT
trap 'exit 130' INT TERM
# Listening once it says so (unbuffered, -u); gone at once when the port is taken.
while kill -0 "$server" 2>/dev/null && ! grep -qs '^Serving HTTP' build/logs/server.log; do
  sleep 0.1
done
if ! grep -qs '^Serving HTTP' build/logs/server.log; then
  status=0
  wait "$server" || status=$?
  echo "run.sh: the web server did not start on port $port (exit status $status; in use? set" \
       "CASEVAC_PORT); the end of build/logs/server.log:" >&2
  tail -n 5 build/logs/server.log >&2
  exit 1
fi
echo
echo "Serving the web page on http://127.0.0.1:$port/ (ready in $(elapsed "$started"); Ctrl-C stops)"

# The optimum of every scenario (evac-16's takes about 12 s); a second run prints the table the
# last one saved when neither the binary nor a scenario file has changed since.
optimum=build/logs/optimum.txt
if [ -s "$optimum" ] &&
   [ -z "$(find build/native-release/native/casevac assets/scenarios -newer "$optimum" -print -quit)" ]; then
  cat "$optimum"
  echo "(the table of $optimum: the binary and assets/scenarios/ are unchanged since)"
else
  build/native-release/native/casevac optimum --scenario assets/scenarios/*.json --adversary all \
    2>&1 | tee "$optimum.partial"
  mv "$optimum.partial" "$optimum"
fi


# replicate DIR ARGS...: `casevac replicate ARGS --out DIR`, which resumes the run already in DIR.
# A directory holding a run of other settings or of another casevac version is refused (exit 2,
# the reason on stderr): then it is left as it is, and the run says how to start it afresh.
failed=0
replicate() {
  local dir=$1
  shift
  if ! build/native-release/native/casevac replicate "$@" --jobs 2 --out "$dir"; then
    echo "run.sh: $dir was left as it is (see the message above); if it holds a run with other" \
         "settings, remove it (rm -rf $dir) and run scripts/run.sh again to start it afresh" >&2
    failed=1
    return
  fi
  echo "Report: $dir/report.html"
}

echo
echo "Replicating every available table of the paper at reduced size (--quick; a second run resumes)..."
replicate build/replication --tables all --quick

echo
echo "The paper's question on every shipped scenario: every method (improved profiles) against the"
echo "exact optimum, 3 units each (--quick; the DQN's training takes most of the few minutes)..."
replicate build/comparison --tables compare --profile improved --quick

echo
if [ "$failed" -ne 0 ]; then
  echo "run.sh: a run directory was refused (above); still serving the page."
fi
echo "Done in $(elapsed "$started"). Still serving on http://127.0.0.1:$port/ (Ctrl-C stops)"
wait "$server"
