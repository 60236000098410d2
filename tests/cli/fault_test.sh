#!/usr/bin/env bash
# Usage: fault_test.sh CASEVAC_BINARY ASSETS_DIR. Fault injection: every corruption of a run
# directory, every hostile input file and flag of issue 18, each checked against its documented
# outcome (README: "Scenario files", `casevac replicate`, `casevac merge`), and kills: SIGKILL in
# the middle of a replication then a rerun equals an uninterrupted run; Ctrl-C stops `run`
# cleanly. Exit 1 if any check failed.
set -uo pipefail
source "$(dirname "$0")/lib.sh"
cd "$work" || exit 1

# Every message of casevac is one line: `one_line CODE -- ARGS` checks the exit code and that
# stderr has exactly one line.
one_line() {
  local code=$1
  shift 2
  local status lines
  "$casevac" "$@" >/dev/null 2>"$work/stderr"
  status=$?
  lines=$(wc -l <"$work/stderr")
  [ "$status" -eq "$code" ] && [ "$lines" -eq 1 ] ||
    fail "casevac $* -> exit $status (want $code), $lines stderr lines (want 1): $(head -c 400 "$work/stderr")"
}

# ---- A run directory and its corruptions --------------------------------------------------------
replicate() { "$casevac" replicate --tables 1 --trials 2 --seed 7 --quiet "$@"; }
replicate --out base >/dev/null || fail "the base run"
[ "$(wc -l <base/units.jsonl)" -eq 6 ] || fail "the base run should have 6 units"

# corrupt NAME PYTHON: a copy of base whose units.jsonl line 2 is rewritten by the Python
# expression (r: the record as a dict; return the new line's text).
corrupt() {
  local name=$1 expression=$2
  rm -rf "$name" && cp -r base "$name"
  python3 - "$name/units.jsonl" "$expression" <<'PY'
import json, sys
path, expression = sys.argv[1], sys.argv[2]
lines = open(path).read().splitlines()
r = json.loads(lines[1])
lines[1] = eval(expression)
open(path, "w").write("\n".join(lines) + "\n")
PY
}

# Each bad record: `report` names its line and skips it (exit 0); the rerun reruns that unit
# alone and the directory ends equal to the uninterrupted run.
check_bad_record() {
  local name=$1 why=$2
  expect 0 "units.jsonl line 2: $why.*skipped" -- report "$name"
  local output
  output=$(replicate --out "$name" 2>&1 >/dev/null)
  grep -q "units.jsonl line 2: $why" <<<"$output" || fail "$name: resume did not report line 2 ($output)"
  [ "$(units_without_time "$name/units.jsonl")" = "$(units_without_time base/units.jsonl)" ] ||
    fail "$name: after the rerun the units differ from the uninterrupted run"
}
corrupt seed-abc 'json.dumps({**r, "seed": "abc"})'
check_bad_record seed-abc "seed: must be an integer"
corrupt seed-2-64 'json.dumps({**r, "seed": "18446744073709551616"})'
check_bad_record seed-2-64 "seed: must be an integer"
corrupt table-one 'json.dumps({**r, "table": "one"})'
check_bad_record table-one "table: must be an integer"
corrupt column-7 'json.dumps({**r, "column": 7})'
check_bad_record column-7 "column: must be a string"
corrupt outcome-empty 'json.dumps({**r, "outcome": {}})'
check_bad_record outcome-empty "outcome/wins: must be a number"
corrupt outcome-x 'json.dumps({**r, "outcome": "x"})'
check_bad_record outcome-x "outcome: must be an object"
corrupt renamed 'json.dumps({**r, "unit": "table1/reference/clockwise/99"})'
check_bad_record renamed "unit 'table1/reference/clockwise/99' is not a unit of this run"
corrupt wrong-seed 'json.dumps({**r, "seed": "123"})'
check_bad_record wrong-seed "unit '[^']*': its table, column, index or seed differ"
corrupt garbage '"\x00\xff not json"'
check_bad_record garbage "not valid JSON"
corrupt extra-field 'json.dumps({**r, "note": 1})'
check_bad_record extra-field "unknown field 'note'"

# A complete last record without its newline: the rerun terminates it first (no glued records).
rm -rf unterminated && cp -r base unterminated
head -n 4 base/units.jsonl >unterminated/units.jsonl
sed -n 5p base/units.jsonl | tr -d '\n' >>unterminated/units.jsonl
replicate --out unterminated >/dev/null 2>&1 || fail "rerun after an unterminated last line"
[ "$(units_without_time unterminated/units.jsonl)" = "$(units_without_time base/units.jsonl)" ] ||
  fail "unterminated last line: the rerun glued or lost records"
[ "$(tail -c 1 unterminated/units.jsonl | od -An -c | tr -d ' ')" = '\n' ] || fail "units.jsonl must end with a newline"

# A torn last line (a kill in the middle of a write): reported, its unit rerun.
rm -rf torn && cp -r base torn
head -n 5 base/units.jsonl >torn/units.jsonl
printf '{"unit": "table1/refer' >>torn/units.jsonl
output=$(replicate --out torn 2>&1 >/dev/null)
grep -q "units.jsonl line 6: not valid JSON; skipped" <<<"$output" || fail "torn line not reported: $output"
[ "$(units_without_time torn/units.jsonl)" = "$(units_without_time base/units.jsonl)" ] || fail "torn: rerun differs"

# units.jsonl that is not a regular file: refused, never read as empty or forever.
rm -rf units-dir && cp -r base units-dir && rm units-dir/units.jsonl && mkdir units-dir/units.jsonl
expect 2 "units.jsonl: not a regular file" -- report units-dir
rm -rf units-zero && cp -r base units-zero && ln -sf /dev/zero units-zero/units.jsonl
expect 2 "units.jsonl: not a regular file" -- report units-zero

# Manifest fields: each malformed one is refused by name (exit 2), never an abort.
check_bad_manifest() {
  local field=$1 expression=$2
  rm -rf manifest-bad && cp -r base manifest-bad
  python3 - manifest-bad/manifest.json "$expression" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
exec(sys.argv[2])
json.dump(m, open(sys.argv[1], "w"))
PY
  expect 2 "manifest.json: field '$field' is missing or malformed" -- report manifest-bad
}
check_bad_manifest seed 'm["seed"] = "abc"'
check_bad_manifest settings.quick 'm["settings"]["quick"] = "yes"'
check_bad_manifest settings.observations 'm["settings"]["observations"] = ["a"]'
check_bad_manifest settings.trials 'm["settings"]["trials"] = 1e10'
check_bad_manifest settings.trials 'm["settings"]["trials"] = 10000000000'
check_bad_manifest tables 'm["tables"] = [10]'
check_bad_manifest settings.compare 'm["tables"] = [9]'
check_bad_manifest shard 'm["shard"] = "0/1/2"'
check_bad_manifest settings 'del m["settings"]'
rm -rf manifest-torn && cp -r base manifest-torn && printf '{"seed": ' >manifest-torn/manifest.json
expect 2 "manifest.json: malformed JSON" -- report manifest-torn

# A file casevac did not write in a run directory: the rerun refuses it.
rm -rf foreign && cp -r base foreign && echo notes >foreign/notes.txt
expect 2 "holds 'notes.txt', which casevac did not write" -- replicate --tables 1 --trials 2 --seed 7 --out foreign

# A directory another run is writing (it holds the directory's lock: flock(1) stands in for it):
# refused on one line, nothing written; once it ends, the same run resumes there.
rm -rf busy && cp -r base busy && head -n 2 base/units.jsonl >busy/units.jsonl
flock -o busy sh -c 'while [ ! -e release ]; do sleep 0.1; done' >/dev/null 2>&1 &
holder=$!
for _ in $(seq 100); do flock -n busy true 2>/dev/null || break; sleep 0.1; done
expect 2 "^casevac replicate: --out busy: another casevac run is writing to this directory; wait for it to end or use another directory$" -- replicate --tables 1 --trials 2 --seed 7 --quiet --out busy
[ "$(wc -l <busy/units.jsonl)" -eq 2 ] || fail "a refused run wrote to the busy directory"
touch release && wait "$holder"
replicate --out busy >/dev/null || fail "the run after the lock's holder ended"
[ "$(wc -l <busy/units.jsonl)" -eq 6 ] || fail "the resumed run should complete the 6 units"

# ---- Shards: an incomplete or missing shard is refused unless --partial -------------------------
for k in 0 1; do replicate --shard "$k/2" --out "shard$k" >/dev/null || fail "shard $k"; done
head -n 1 shard1/units.jsonl >shard1/units.part && mv shard1/units.part shard1/units.jsonl
expect 2 "shard1 \(shard 1/2\) is incomplete: 1 of 3 units: rerun its replicate command" -- merge --out merged shard0 shard1
[ ! -e merged/units.jsonl ] || fail "a refused merge must not write units"
output=$("$casevac" merge --partial --out merged-partial shard0 shard1 2>&1)
status=$?
[ "$status" -eq 0 ] && grep -q "is incomplete: 1 of 3 units; the merged report is partial" <<<"$output" ||
  fail "merge --partial should merge (exit $status) and warn about the incomplete shard: $output"
expect 2 "shard 1/2 is missing: rerun" -- merge --out merged-missing shard0

# ---- Input files: a size limit, no hang --------------------------------------------------------
expect 2 "/dev/zero: longer than the limit of 16 MiB" -- run --scenario /dev/zero --method optimum
expect 2 "/dev/urandom: (longer than the limit|malformed)" -- optimum --scenario /dev/urandom
mkfifo lonely.json
timeout 20 "$casevac" run --scenario lonely.json --method optimum >/dev/null 2>&1
[ $? -eq 2 ] || fail "a FIFO without a writer as --scenario must fail at once with exit 2 (124: it hung)"

# ---- Numbers, NUL bytes and repeated keys in scenario files ------------------------------------
scenario() { printf '%s' "$2" >"$1.json"; echo "$work/$1.json"; }
base_json='"name":"x","size":3,"start":[0,0],"exits":[[2,2]],"rewards":[],"adversaries":[]'
expect 2 "scheme.step: is out of range" -- optimum --scenario "$(scenario big "{$base_json,\"scheme\":{\"step\":18446744073709551614}}")"
expect 2 "size: is out of range" -- optimum --scenario "$(scenario huge-size '{"name":"x","size":4294967298,"start":[0,0],"exits":[[1,1]],"rewards":[],"adversaries":[]}')"
printf '{%s}\0{"name":"hidden"}' "$base_json" >nul.json
expect 2 "holds a NUL byte \(at byte [0-9]+\)" -- optimum --scenario nul.json
expect 2 "size: appears twice \(duplicate key\)" -- optimum --scenario "$(scenario twice "{$base_json,\"size\":4}")"
expect 2 "adversaries\[0\]\.territory\.cells: appears twice" -- optimum --scenario "$(scenario twice2 '{"name":"x","size":4,"start":[0,0],"exits":[[3,3]],"rewards":[],"adversaries":[{"start":[1,1],"territory":{"cells":[[1,1],[1,2]],"cells":[[1,1]]},"movement":"random"}]}')"

# ---- Flags --------------------------------------------------------------------------------------
for shard in 0/1/2 4294967296/4294967297 " 0/1" "0/0" "-1/2" "+0/1" "1/1" "0/" "/1" "0x1/2"; do
  expect 2 "^casevac replicate: --shard: expected K/N with 0 <= K < N <= 1000000 \(got '" -- replicate --tables 1 --shard "$shard"
done
# CLI11's own errors, and user text with a newline, stay on one line.
one_line 2 -- run --scenario "$assets/scenarios/paper-5x5.json" --method
one_line 2 -- run --scenario "$assets/scenarios/paper-5x5.json" --method optimum --colour $'red\nblue'
one_line 2 -- replicate --jobs 0
one_line 2 -- optimum
one_line 2 -- run --scenario $'no\nsuch.json' --method optimum
one_line 2 -- run --scenario "$assets/scenarios/paper-5x5.json" --method optimum --seed $'1\n2'
one_line 2 -- frobnicate $'x\ny'
# A path that is not valid UTF-8 with --json: the JSON replaces it, never an abort.
cp "$assets/scenarios/paper-5x5.json" "$(printf 'bad-\xff.json')"
"$casevac" run --scenario "$(printf 'bad-\xff.json')" --method optimum --json >utf8.json 2>&1 ||
  fail "a non-UTF-8 path with --json"
python3 -c 'import json,sys; json.load(open(sys.argv[1]))' utf8.json || fail "--json with a non-UTF-8 path must stay valid JSON"
# --observations 0: the output names the empty estimate.
expect 0 '"estimate":"none \(0 observations\)' -- run --scenario "$assets/scenarios/paper-5x5.json" --method online --observations 0 --json

# ---- The exact model's memory limit --------------------------------------------------------------
# 32x32, no rewards, four adversaries patrolling 1020 cells at random: 1024 x 1020^4 states.
python3 - <<'PY'
import json
territory = [[r, c] for r in range(32) for c in range(32) if (r, c) not in [(0, 0), (0, 1), (31, 31), (31, 30)]]
json.dump({"name": "oversize", "size": 32, "start": [0, 0], "exits": [[31, 31]], "rewards": [],
           "adversaries": [{"start": [0, 2], "territory": {"cells": territory}, "movement": "random"}] * 4},
          open("oversize.json", "w"))
PY
expect 2 "^casevac optimum: oversize.json: the exact model of 'oversize' has [0-9]+ states and [0-9]+ transitions, (more than )?[0-9.]+ [A-Z]iB, more than the limit of [0-9.]+ GiB \(states = cells x territory sizes x 2\^rewards\)" -- optimum --scenario oversize.json
expect 2 "^casevac run: the exact model of 'oversize' has" -- run --scenario oversize.json --method optimum
expect 0 '"unscored":"the exact model of .oversize. has' -- run --scenario oversize.json --method tabular --epochs 2 --json
expect 0 '"exact_optimum":null' -- run --scenario oversize.json --method tabular --epochs 2 --json
# A step cap of 10^8: the time-dependent policy is counted too (refused at once, no allocation).
python3 -c '
import json; s = json.load(open("'"$assets"'/scenarios/paper-5x5.json")); s["step_cap"] = 100000000
json.dump(s, open("capped.json", "w"))'
expect 2 "the exact model of 'paper-5x5' has 400 states and [0-9]+ transitions over 100000000 steps" -- optimum --scenario capped.json

# ---- Memory: a long trial's log is streamed, not kept -------------------------------------------
# Allocation failure is one line and exit 1 (release build only: the sanitizers reserve far more
# address space than any ulimit here allows). 14 rewards on 32x32: two Q tables of 512 MiB, within
# the smallest exact limit (1 GiB) on any machine, beyond 1,000,000 KB of address space.
if [ "${CASEVAC_LIGHT_TESTS:-0}" != 1 ]; then
  python3 -c '
import json
json.dump({"name": "r14", "size": 32, "start": [0, 0], "exits": [[31, 31]],
           "rewards": [{"cell": [1, 2 * r]} for r in range(14)], "adversaries": []}, open("r14.json", "w"))'
  (ulimit -v 1000000; "$casevac" run --scenario r14.json --method tabular --epochs 1 >/dev/null 2>stderr.txt; echo $? >rc.txt)
  [ "$(cat rc.txt)" = 1 ] && [ "$(wc -l <stderr.txt)" -eq 1 ] && grep -q "^casevac: out of memory" stderr.txt ||
    fail "a failed allocation must be exit 1 with one line (got $(cat rc.txt): $(head -c 300 stderr.txt))"
  # 300,000 epochs with --trace in 200 MB of address space: the old in-memory trace took ~190 MB.
  (ulimit -v 200000; "$casevac" run --scenario "$assets/scenarios/paper-5x5.json" --method tabular \
     --epochs 300000 --trace long.jsonl >/dev/null 2>stderr.txt; echo $? >rc.txt)
  [ "$(cat rc.txt)" = 0 ] && [ "$(wc -l <long.jsonl)" -eq 300000 ] ||
    fail "300000 epochs with --trace in 200 MB (exit $(cat rc.txt): $(head -c 300 stderr.txt))"
fi

# ---- Kills -------------------------------------------------------------------------------------
# SIGKILL in the middle of a replication, then the same command: the units of an uninterrupted run,
# none lost or doubled.
# (300 units of about 3 ms each in the paper profile, whose trials do not cycle as T9's do: the
# kill comes after the first few, long before the last.)
# (exec: $! must be casevac itself, not a subshell that SIGKILL would end while casevac goes on.)
# The sanitizer build (CASEVAC_LIGHT_TESTS) runs about 15 times slower: 30 trials (90 units) there.
kill_trials=100
[ "${CASEVAC_LIGHT_TESTS:-0}" = 1 ] && kill_trials=30
kill_run() {
  exec "$casevac" replicate --tables 1 --profile paper --trials "$kill_trials" --seed 9 --jobs 2 --quiet --out "$1"
}
(kill_run whole >/dev/null) || fail "the uninterrupted run"
kill_run killed >/dev/null 2>&1 &
pid=$!
for _ in $(seq 3000); do  # until some units are written (at most 60 s)
  [ -s killed/units.jsonl ] && [ "$(wc -l <killed/units.jsonl)" -ge 3 ] && break
  sleep 0.02
done
kill -KILL "$pid" 2>/dev/null
wait "$pid" 2>/dev/null
written=$(wc -l <killed/units.jsonl)
[ "$written" -lt $((3 * kill_trials)) ] || fail "SIGKILL came after the run had finished ($written units): resume not exercised"
(kill_run killed >/dev/null 2>&1) || fail "the rerun after SIGKILL"
[ "$(units_without_time killed/units.jsonl)" = "$(units_without_time whole/units.jsonl)" ] ||
  fail "after SIGKILL and a rerun the units differ from the uninterrupted run"

# Ctrl-C (SIGINT) stops `run` at once: exit 130, one line, no result file and no temporary file.
"$casevac" run --scenario "$assets/scenarios/paper-9x9.json" --method tabular --epochs 10000000 \
  --trace interrupted.jsonl >/dev/null 2>stderr.txt &
pid=$!
for _ in $(seq 600); do ls interrupted.jsonl.tmp.* >/dev/null 2>&1 && break; sleep 0.1; done
kill -INT "$pid"
wait "$pid"
status=$?
[ "$status" -eq 130 ] || fail "Ctrl-C: exit $status (want 130)"
grep -q "^casevac run: interrupted; no result file was written$" stderr.txt || fail "Ctrl-C message: $(cat stderr.txt)"
[ -z "$(ls -a | grep interrupted.jsonl)" ] || fail "Ctrl-C left $(ls -a | grep interrupted.jsonl)"

# On a terminal a learner's run shows its progress (epochs, steps, ETA) on stderr.
script -qec "'$casevac' run --scenario '$assets/scenarios/paper-5x5.json' --method tabular --epochs 2000" \
  /dev/null >tty.txt 2>&1 || fail "run on a terminal"
grep -aEq "casevac run: epoch [0-9]+ of 2000, [0-9]+ steps, ETA [0-9]+:[0-9]{2}:[0-9]{2}" tty.txt ||
  fail "no progress line on a terminal: $(tail -c 300 tty.txt)"
"$casevac" run --scenario "$assets/scenarios/paper-5x5.json" --method tabular --epochs 50 2>stderr.txt >/dev/null
[ ! -s stderr.txt ] || fail "no progress line when stderr is not a terminal: $(cat stderr.txt)"

if [ "$failures" -gt 0 ]; then
  echo "$failures fault check(s) failed"
  exit 1
fi
echo "all fault checks passed"
