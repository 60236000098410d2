#!/usr/bin/env bash
# Usage: reliability_test.sh CASEVAC_BINARY ASSETS_DIR. What a probe of 14,000 hostile commands
# found (issue 27), one check each: depth bombs and runaway inputs refused on one line, inputs
# never destroyed by outputs, run directories that recover from a kill at any moment, every
# detectable corruption of a run directory named (a warning; --strict: exit 2), strict flag
# values and the exit codes of lost output. Exit 1 if any check failed.
set -uo pipefail
source "$(dirname "$0")/lib.sh"
cd "$work" || exit 1
five="$assets/scenarios/paper-5x5.json"

# One line on stderr and the exit code: `one_line CODE PATTERN -- ARGS`.
one_line() {
  local code=$1 pattern=$2
  shift 3
  local status lines
  "$casevac" "$@" >stdout.txt 2>stderr.txt
  status=$?
  lines=$(wc -l <stderr.txt)
  [ "$status" -eq "$code" ] && [ "$lines" -eq 1 ] && grep -Eq -- "$pattern" stderr.txt ||
    fail "casevac $* -> exit $status (want $code), $lines stderr lines (want 1): $(head -c 400 stderr.txt); expected: $pattern"
}

# edit FILE PYTHON: rewrites the JSON file by the statement (s: the object).
edit() {
  python3 - "$1" "$2" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
exec(sys.argv[2])
json.dump(s, open(sys.argv[1], "w"))
PY
}

# ---- Depth bombs and runaway inputs: refused on one line, exit 2 -------------------------------
python3 -c 'open("bomb.json", "w").write("{\"name\":\"t\",\"description\":" + "[" * 150000 + "]" * 150000 + "}")'
one_line 2 "bomb.json: arrays and objects nested deeper than the limit of 64 levels" -- optimum --scenario bomb.json
cp "$five" periphery.json && edit periphery.json 's["size"] = 2147483647; s["exits"] = "periphery"'
one_line 2 "size: must be between 2 and 128 \(got 2147483647\)" -- optimum --scenario periphery.json
cp "$five" ring.json && edit ring.json 's["adversaries"][0]["territory"] = {"ring": {"center": [2147483646, 2]}}'
one_line 2 "ring.center: \(2147483646, 2\) is off the 5x5 grid" -- optimum --scenario ring.json
cp "$five" exit.json && edit exit.json 's["scheme"]["exit"] = 2147483647'
one_line 2 "scheme.exit: must be between -1000000 and 1000000 \(got 2147483647\)" -- run --scenario exit.json --method optimum
# The largest values the range allows give exact answers: 8 steps, 6 of them paid -1, then a
# reward and the exit of 1,000,000 each (294 on the paper's scheme).
cp "$five" extreme.json && edit extreme.json 's["scheme"] = {"step": -1, "reward": 1000000, "capture": -1000000, "exit": 1000000}; s["rewards"][0]["value"] = 1000000'
expect 0 '"expected_return":1999994\.0' -- optimum --scenario extreme.json --json
expect 0 '"outcome":"success","profile":null,"reward":1999994,' -- run --scenario extreme.json --method optimum --json
# A capture that pays no less than a step: the improved planner plays (meetings cost it nothing).
cp "$five" lenient.json && edit lenient.json 's["scheme"]["capture"] = 0'
expect 0 '"phi":0\.0' -- run --scenario lenient.json --method online --profile improved --json

# ---- Outputs never replace an input, nor each other: refused before anything is written --------
cp "$five" mine.json
one_line 2 "^casevac run: --trace mine.json: is the --scenario file this command reads" -- run --scenario mine.json --method tabular --epochs 5 --trace mine.json
cmp -s mine.json "$five" || fail "--trace over --scenario changed the scenario file"
ln -s mine.json alias.json
one_line 2 "is the --scenario file this command reads" -- run --scenario mine.json --method tabular --epochs 5 --trace alias.json
one_line 2 "^casevac run: --save-model ./net.json: is also the --trace output" -- run --scenario mine.json --method dqn --epochs 5 --trace net.json --save-model ./net.json
[ ! -e net.json ] || fail "a refused run wrote net.json"
for flag in --trace --save-model --dump-lp; do
  one_line 2 "^casevac run: $flag: the path is empty" -- run --scenario mine.json --method online $flag ""
done
one_line 2 "^casevac replicate: --out: the path is empty" -- replicate --tables 1 --trials 1 --out ""
one_line 2 "^casevac compare: --out: the path is empty" -- compare --scenario mine.json --out ""
# Two outputs on /dev/null are fine: nothing is replaced.
expect 0 "method: dqn" -- run --scenario mine.json --method dqn --epochs 2 --trace /dev/null --save-model /dev/null
# An LP model that cannot be written is bad output (exit 2), like every other output.
mkdir lp && mkdir lp/step-000-model-1.lp
one_line 2 "cannot write" -- run --scenario mine.json --method online --dump-lp lp
# A killed run leaves a temporary trace; the next run with the same --trace removes it.
"$casevac" run --scenario "$assets/scenarios/paper-9x9.json" --method tabular --epochs 10000000 --trace t.jsonl >/dev/null 2>&1 &
pid=$!
for _ in $(seq 600); do ls t.jsonl.tmp.* >/dev/null 2>&1 && break; sleep 0.05; done
kill -KILL "$pid"
wait "$pid" 2>/dev/null
ls t.jsonl.tmp.* >/dev/null 2>&1 || fail "the killed run left no temporary trace (nothing to test)"
expect 0 "trial" -- run --scenario mine.json --method tabular --epochs 5 --trace t.jsonl
[ -z "$(ls -a | grep 't.jsonl.tmp')" ] || fail "the next run left the killed run's $(ls -a | grep 't.jsonl.tmp')"
[ "$(wc -l <t.jsonl)" -eq 5 ] || fail "the trace should have 5 epochs"
# SIGTERM cleans up as Ctrl-C does: exit 130, no result file.
"$casevac" run --scenario "$assets/scenarios/paper-9x9.json" --method tabular --epochs 10000000 --trace term.jsonl >/dev/null 2>stderr.txt &
pid=$!
for _ in $(seq 600); do ls term.jsonl.tmp.* >/dev/null 2>&1 && break; sleep 0.05; done
kill -TERM "$pid"
wait "$pid"
status=$?
[ "$status" -eq 130 ] || fail "SIGTERM: exit $status (want 130)"
[ -z "$(ls -a | grep term.jsonl)" ] || fail "SIGTERM left $(ls -a | grep term.jsonl)"

# ---- Run directories that always recover -------------------------------------------------------
replicate() { "$casevac" replicate --tables 1 --trials 2 --seed 7 --quiet "$@"; }
replicate --out base >/dev/null || fail "the base run"
grep -q '"identity_digest": "[0-9a-f]\{16\}"' base/manifest.json || fail "the manifest has no identity_digest"
grep -q '"check":"[0-9a-f]\{16\}"' base/units.jsonl || fail "the units have no check"
# A kill before the manifest was in place leaves only its temporary file: the rerun starts afresh.
mkdir early && printf '{"casev' >early/manifest.json.tmp.99999999.0
replicate --out early >/dev/null || fail "a directory holding only a killed write's manifest.json.tmp must start afresh"
[ "$(units_without_time early/units.jsonl)" = "$(units_without_time base/units.jsonl)" ] || fail "early: the units differ"
[ -z "$(ls early | grep tmp)" ] || fail "early: the leftover stayed"
# SIGKILL and SIGTERM at 20 evenly spaced moments of a run: the same command then completes it,
# equal to the uninterrupted run.
start=$(date +%s%N)
replicate --out timed >/dev/null
span=$((($(date +%s%N) - start) / 1000))  # microseconds
for i in $(seq 0 19); do
  for signal in KILL TERM; do
    rm -rf cut
    "$casevac" replicate --tables 1 --trials 2 --seed 7 --quiet --out cut >/dev/null 2>&1 &
    pid=$!
    sleep "$(printf '0.%06d' $((span * i / 20)))"
    kill -"$signal" "$pid" 2>/dev/null
    wait "$pid" 2>/dev/null
    if ! replicate --out cut >/dev/null 2>stderr.txt; then
      fail "after SIG$signal at moment $i of 20 the rerun failed: $(head -c 300 stderr.txt)"
    elif [ "$(units_without_time cut/units.jsonl)" != "$(units_without_time base/units.jsonl)" ]; then
      fail "after SIG$signal at moment $i of 20 the units differ from the uninterrupted run"
    fi
  done
done
# A comparison's manifest holds its scenarios: one too long to read back is refused before the
# directory is made (a scenario just under the 16 MiB input limit).
python3 -c '
import json
s = json.load(open("'"$five"'")); s["description"] = "x" * (16 * 1024 * 1024 - 2000)
json.dump(s, open("long.json", "w"))'
one_line 2 "manifest.json: would be [0-9]+ bytes, longer than the 16 MiB" -- compare --scenario long.json --methods optimum --quick --out long-run
[ ! -e long-run ] || fail "a refused comparison made its --out directory"

# ---- Corruption is never silent: a warning naming the file, line and field; --strict exits 2 --
# corrupt NAME PYTHON: a copy of base whose manifest.json (m) or units.jsonl lines (lines) are
# changed by the statement.
corrupt() {
  rm -rf "$1" && cp -r base "$1"
  python3 - "$1" "$2" <<'PY'
import json, sys
d, statement = sys.argv[1], sys.argv[2]
m = json.load(open(d + "/manifest.json"))
lines = open(d + "/units.jsonl").read().splitlines()
raw = None
exec(statement)
open(d + "/manifest.json", "w").write(raw if raw is not None else json.dumps(m, indent=2))
open(d + "/units.jsonl", "w").write("".join(line + "\n" for line in lines))
PY
}
# warned NAME PATTERN: report warns (exit 0) with PATTERN; --strict exits 2 on one line.
warned() {
  local name=$1 pattern=$2
  "$casevac" report "$name" >/dev/null 2>stderr.txt
  local status=$?
  [ "$status" -eq 0 ] && grep -Eq "^casevac: warning: $name/$pattern" stderr.txt ||
    fail "report $name -> exit $status, want a warning $pattern: $(head -c 400 stderr.txt)"
  one_line 2 "$name/$pattern" -- report --strict "$name"
}
corrupt unknown-key 'm["colour"] = "red"'
warned unknown-key "manifest.json: colour: unknown field"
corrupt unknown-setting 'm["settings"]["speed"] = 2'
warned unknown-setting "manifest.json: settings.speed: unknown field"
corrupt repeated-key 'raw = json.dumps(m)[:-1] + ", \"jobs\": 3}"'
warned repeated-key "manifest.json: jobs: appears twice \(duplicate key\)"
corrupt bom 'raw = "\ufeff" + json.dumps(m)'
warned bom "manifest.json: starts with a byte-order mark"
corrupt quick-flipped 'm["settings"]["quick"] = not m["settings"]["quick"]'
warned quick-flipped "manifest.json: identity_digest: does not match"
corrupt version 'm["casevac_version"] = "0.0.9"'
warned version "manifest.json: casevac_version: written by casevac \"0.0.9\""
corrupt repeated-unit 'lines.append(lines[0])'
warned repeated-unit "units.jsonl line 7: unit 'table1/reference/clockwise/0' repeats line 1"
corrupt conflicting-unit 'r = json.loads(lines[0]); r["outcome"]["wins"] += 1; lines.append(json.dumps(r))'
warned conflicting-unit "units.jsonl line 7: "
corrupt outcome-field 'r = json.loads(lines[1]); r["outcome"]["colour"] = 1; lines[1] = json.dumps(r)'
warned outcome-field "units.jsonl line 2: check: does not match the line"
corrupt edited-value 'r = json.loads(lines[1]); r["outcome"]["wins"] = 9999; lines[1] = json.dumps(r)'
warned edited-value "units.jsonl line 2: check: does not match the line"
corrupt blank-lines 'lines.insert(2, "")'
warned blank-lines "units.jsonl line 3: an empty line"
corrupt deep-line 'lines[1] = "[" * 100000 + "]" * 100000'
warned deep-line "units.jsonl line 2: arrays and objects nested deeper than the limit of 64 levels"
# A units file of blank lines only, or of another seed's units: warnings, then nothing to report.
corrupt only-blank 'lines[:] = ["", "", ""]'
one_line 2 "only-blank/units.jsonl line 1: an empty line \(casevac writes none\) \(--strict\)" -- report --strict only-blank
"$casevac" report only-blank >/dev/null 2>stderr.txt
[ $? -eq 2 ] && grep -q "only-blank/units.jsonl line 3: an empty line" stderr.txt &&
  grep -q "only-blank: holds no finished unit of its run (3 units.jsonl lines skipped)" stderr.txt ||
  fail "report of blank lines only: $(head -c 300 stderr.txt)"
corrupt other-seed 'm["seed"] = "8"'
"$casevac" report other-seed >/dev/null 2>stderr.txt
[ $? -eq 2 ] && grep -q "other-seed: holds no finished unit of its run (6 units.jsonl lines skipped)" stderr.txt ||
  fail "report with another seed must exit 2 with nothing to report: $(tail -c 300 stderr.txt)"
# A depth bomb in the manifest (it segfaulted report, merge and resume): one line, exit 2.
corrupt deep-manifest 'raw = json.dumps(m)[:-1] + ", \"x\": " + "[" * 150000 + "]" * 150000 + "}"'
one_line 2 "deep-manifest/manifest.json: arrays and objects nested deeper than the limit of 64 levels" -- report deep-manifest
one_line 2 "deep-manifest/manifest.json: arrays and objects nested deeper" -- merge --out merged-deep deep-manifest
one_line 2 "deep-manifest/manifest.json: arrays and objects nested deeper" -- replicate --tables 1 --trials 2 --seed 7 --out deep-manifest
# A resume refuses a manifest edited under its digest (its units were made under other settings).
corrupt resume-flipped 'm["settings"]["quick"] = True'
"$casevac" replicate --tables 1 --trials 2 --seed 7 --quick --quiet --out resume-flipped >/dev/null 2>stderr.txt
[ $? -eq 2 ] && grep -q "its manifest.json was edited after the run wrote it" stderr.txt ||
  fail "resume of an edited manifest: $(tail -c 300 stderr.txt)"
# A conflicting unit is rerun by a resume, which then equals the uninterrupted run.
replicate --out conflicting-unit >/dev/null 2>&1 || fail "resume of conflicting-unit"
[ "$(units_without_time conflicting-unit/units.jsonl)" = "$(units_without_time base/units.jsonl)" ] ||
  fail "conflicting-unit: after the resume the units differ"
# An improved Table 1 run reads back clean: its records' criteria of the other profiles are null,
# as its adaptor declares them (the reader took every line for corrupt).
"$casevac" replicate --tables 1 --profile improved --trials 1 --quick --quiet --out improved-t1 >/dev/null 2>&1 ||
  fail "replicate --tables 1 --profile improved"
"$casevac" report improved-t1 >/dev/null 2>stderr.txt && ! grep -q "warning" stderr.txt ||
  fail "report of an improved Table 1 run: $(head -c 300 stderr.txt)"
# report reads under a shared lock: a directory a run is writing is refused.
rm -rf busy && cp -r base busy
flock -o busy sh -c 'while [ ! -e release ]; do sleep 0.1; done' >/dev/null 2>&1 &
holder=$!
for _ in $(seq 100); do flock -n busy true 2>/dev/null || break; sleep 0.1; done
one_line 2 "^casevac report: busy: another casevac run is writing to this directory" -- report busy
touch release && wait "$holder"
expect 0 "Table 1" -- report busy
# A merge cut short after its manifest: the same merge writes it again.
for k in 0 1; do replicate --shard "$k/2" --out "part$k" >/dev/null || fail "shard $k"; done
"$casevac" merge --out whole part0 part1 >/dev/null 2>&1 || fail "merge"
rm whole/units.jsonl whole/report.md
expect 0 "Table 1" -- merge --out whole part0 part1
one_line 2 "must be a new or empty directory, or one that an earlier merge of the same shards wrote" -- merge --out whole part1 part0

# ---- Flags: plain spellings only, and the exit codes of lost output -----------------------------
for value in "" " 5" "5 " "0x10" "+5" "1e3" "5.5"; do
  one_line 2 "^casevac run: --epochs: must be an integer in decimal digits" -- run --scenario mine.json --method tabular --epochs "$value"
  one_line 2 "^casevac replicate: --trials: must be an integer in decimal digits" -- replicate --tables 1 --trials "$value"
done
for value in "" "nan" "inf" "0x10" " 1"; do
  one_line 2 "^casevac run: --phi: must be a decimal number" -- run --scenario mine.json --method online --phi "$value"
done
expect 0 '"phi":100000\.0' -- run --scenario mine.json --method online --phi 1e5 --json
# --jobs beyond the units: as many threads as units, the same results.
"$casevac" replicate --tables 1 --trials 2 --seed 7 --quiet --jobs 1024 --out many >/dev/null 2>stderr.txt ||
  fail "--jobs 1024 for 6 units: $(head -c 300 stderr.txt)"
[ "$(units_without_time many/units.jsonl)" = "$(units_without_time base/units.jsonl)" ] || fail "--jobs 1024: the units differ"
# Shipped scenarios that cannot be listed: one line, exit 2, no raw filesystem error.
CASEVAC_ASSETS=/nonexistent "$casevac" replicate --tables compare --quick --quiet >/dev/null 2>stderr.txt
[ $? -eq 2 ] && [ "$(wc -l <stderr.txt)" -eq 1 ] && grep -q "^casevac replicate: /nonexistent/scenarios: cannot list the shipped scenarios" stderr.txt ||
  fail "CASEVAC_ASSETS=/nonexistent: $(head -c 300 stderr.txt)"
# Output that cannot be written is the command's failure (exit 1, one line), never exit 0.
"$casevac" optimum --scenario mine.json >&- 2>stderr.txt
status=$?
[ "$status" -eq 1 ] && grep -q "^casevac: standard output is closed" stderr.txt || fail "stdout closed: exit $status: $(cat stderr.txt)"
if [ -w /dev/full ]; then
  "$casevac" optimum --scenario mine.json >/dev/full 2>stderr.txt
  status=$?
  [ "$status" -eq 1 ] && grep -q "^casevac: cannot write to standard output" stderr.txt || fail "stdout full: exit $status: $(cat stderr.txt)"
fi
# With stdout closed, a file opened later never lands on its number (the trace stays a trace).
"$casevac" run --scenario mine.json --method tabular --epochs 3 --trace closed.jsonl >&- 2>/dev/null
[ "$(wc -l <closed.jsonl)" -eq 3 ] && ! grep -q "exact_optimum" closed.jsonl || fail "with stdout closed the trace held other output"

# Empty values of lists and paths are refused, never read as the default.
one_line 2 "^casevac replicate: --observations: must not be empty" -- replicate --tables 4 --observations ""
one_line 2 "^casevac run: --scenario: the path is empty" -- run --scenario "" --method optimum
one_line 2 "^casevac optimum: --scenario: the path is empty" -- optimum --scenario ""
# An exit below a step (wandering would beat leaving; value iteration would crawl): refused.
cp "$five" low-exit.json && edit low-exit.json 's["scheme"]["exit"] = -1000000'
one_line 2 "scheme.exit: must be at least scheme.step \(-1\)" -- optimum --scenario low-exit.json

# ---- User text in tables: control characters escaped --------------------------------------------
cp "$five" esc.json && edit esc.json 's["name"] = "evil\u001b[31m\nname"'
"$casevac" optimum --scenario esc.json >table.txt 2>&1
grep -q 'evil\\x1b\[31m\\nname' table.txt && ! grep -q $'\x1b' table.txt || fail "optimum printed a raw control character: $(cat -v table.txt)"
"$casevac" compare --scenario esc.json --methods optimum --quick --quiet >table.txt 2>&1
! grep -q $'\x1b' table.txt && grep -q 'evil\\x1b\[31m\\nname, adversaries' table.txt || fail "compare printed a raw control character"

if [ "$failures" -gt 0 ]; then
  echo "$failures reliability check(s) failed"
  exit 1
fi
echo "all reliability checks passed"
