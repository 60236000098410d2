#!/usr/bin/env bash
# Usage: results_test.sh CASEVAC_BINARY ASSETS_DIR [--update]
# Results must not move unless a change means them to: every table at reduced size in both
# profiles (`replicate --tables all --quick --profile both --json`) and one `run --json` of each
# method and profile are compared, times aside, with the stored copies in golden/results/.
# --update rewrites the stored copies (for a change that is meant to move results: say which and
# why in its commit message).
set -uo pipefail
casevac=$(realpath "$1")
assets=$(realpath "$2")
update=${3:-}
golden="$(dirname "$0")/golden/results"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
s5="$assets/scenarios/paper-5x5.json"
s9="$assets/scenarios/paper-9x9.json"

# name|arguments: the runs whose JSON is kept.
runs=(
  "tabular-reference|run --scenario $s5 --method tabular --seed 3"
  "tabular-paper|run --scenario $s5 --method tabular --profile paper --seed 3"
  "tabular-9x9-random|run --scenario $s9 --method tabular --adversary random --epochs 300 --seed 2"
  "dqn-reference|run --scenario $s5 --method dqn --seed 3"
  "dqn-paper|run --scenario $s5 --method dqn --profile paper --epochs 20 --all-epochs --seed 4"
  "online-reference|run --scenario $s5 --method online --seed 1"
  "online-paper|run --scenario $s5 --method online --profile paper --adversary random --observations 25 --seed 2"
  "online-9x9-random|run --scenario $s9 --method online --adversary random --observations 10 --seed 3"
  "optimum-ace|run --scenario $assets/scenarios/ace.json --method optimum --seed 5"
)

# The JSON without what measures time: keys named seconds or *_seconds, and table lines whose
# label speaks of time.
normalise() {
  python3 -c '
import json, re, sys
def strip(x):
    if isinstance(x, dict):
        return {k: strip(v) for k, v in x.items() if k != "seconds" and not k.endswith("_seconds")}
    if isinstance(x, list):
        return [strip(v) for v in x if not (isinstance(v, dict) and re.search(r"[Tt]ime|seconds", str(v.get("label", ""))))]
    return x
for line in sys.stdin:
    if line.strip():
        print(json.dumps(strip(json.loads(line)), sort_keys=True))'
}

check() {
  local name=$1
  shift
  local output
  if ! output=$("$casevac" "$@" 2>"$work/stderr"); then
    echo "FAIL: casevac $* exited non-zero: $(head -c 400 "$work/stderr")"
    failures=$((failures + 1))
    return
  fi
  normalise <<<"$output" | sed "s|$assets|ASSETS|g" >"$work/$name.json"
  if [ "$update" = --update ]; then
    cp "$work/$name.json" "$golden/$name.json"
  elif ! diff -q "$golden/$name.json" "$work/$name.json" >/dev/null; then
    echo "FAIL: $name differs from golden/results/$name.json (casevac $*):"
    diff <(python3 -m json.tool --no-ensure-ascii <"$golden/$name.json" 2>/dev/null || cat "$golden/$name.json") \
         <(python3 -m json.tool --no-ensure-ascii <"$work/$name.json" 2>/dev/null || cat "$work/$name.json") | head -40
    failures=$((failures + 1))
  fi
}

check tables-quick replicate --tables all --quick --profile both --json --jobs 2 --quiet
for entry in "${runs[@]}"; do
  # shellcheck disable=SC2086  # the arguments are words
  check "${entry%%|*}" ${entry#*|} --json
done
if [ "$failures" -gt 0 ]; then
  echo "$failures result check(s) failed (an intended change: rerun with --update and say why)"
  exit 1
fi
echo "all result checks passed"
