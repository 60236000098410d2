#!/usr/bin/env bash
# Usage: replicate_test.sh CASEVAC_BINARY. The batch runner: bad input, identical units for any
# --jobs, resume after a simulated kill, refusal of foreign output directories, shards.
set -uo pipefail
source "$(dirname "$0")/lib.sh"

expect 2 "unknown table '9'" -- replicate --tables 9
expect 2 "unknown table 'x'" -- replicate --tables 1,x
expect 2 "--shard: expected K/N with 0 <= K < N <= 1000000 \(got '5/4'\)" -- replicate --tables 1 --shard 5/4
expect 2 "^casevac replicate: --profile: unknown profile 'best' \(expected reference, paper, improved, a comma list of them, both or all\)$" -- replicate --tables 1 --profile best
expect 2 "^casevac replicate: --seed: must be an integer 0..18446744073709551615 \(got '-1'\)$" -- replicate --tables 3 --quick --seed -1
expect 2 "--observations: expected a comma list" -- replicate --tables 1 --observations 10,a
expect 2 "--estimate: must be per-run or per-replication" -- replicate --tables 1 --estimate daily
expect 2 "--jobs" -- replicate --tables 1 --jobs 0

# A table or profile listed twice is run once.
"$casevac" replicate --tables 3,3 --quick --reps 2 --profile reference,reference --out "$work/twice" --quiet >/dev/null ||
  fail "--tables 3,3 run"
[ "$(wc -l <"$work/twice/units.jsonl")" -eq 4 ] || fail "--tables 3,3 should run Table 3 once (2 columns x 2 games)"

# The table beside the published figures.
expect 0 "Table 1\. 5x5 Environment.*profile: reference" -- replicate --tables 1 --trials 2 --quiet
expect 0 '"table":1' -- replicate --tables 1 --trials 2 --quiet --json
# The improved tabular profile: its own budget and rows, and it says which profile ran.
expect 0 "trials x 5000 epochs per column\)  \[profile: improved\]" -- replicate --tables 1 --trials 1 --profile improved --quiet
expect 0 "^Within 0\.5% of the exact optimum and successful +1 " -- replicate --tables 1 --trials 1 --profile improved --quiet
expect 0 "^Total number of training epochs: 2000$" -- replicate --tables 5 --quick --trials 1 --profile improved --quiet

# Same units for any --jobs.
"$casevac" replicate --tables 1 --trials 3 --seed 7 --jobs 1 --out "$work/one" --quiet >/dev/null || fail "jobs 1 run"
"$casevac" replicate --tables 1 --trials 3 --seed 7 --jobs 2 --out "$work/two" --quiet >/dev/null || fail "jobs 2 run"
[ "$(units_without_time "$work/one/units.jsonl")" = "$(units_without_time "$work/two/units.jsonl")" ] ||
  fail "units differ between --jobs 1 and --jobs 2"
[ "$(wc -l <"$work/one/units.jsonl")" -eq 9 ] || fail "expected 9 units (3 columns x 3 trials)"
python3 -c 'import json,sys; m=json.load(open(sys.argv[1])); assert m["seed"]=="7" and m["tables"]==[1] and "git_revision" in m and "command_line" in m' \
  "$work/one/manifest.json" || fail "manifest lacks fields"

# Resume after a kill: keep half the units and a torn last line; the rerun completes the rest.
mkdir "$work/killed" && cp "$work/one/manifest.json" "$work/killed/"
head -n 4 "$work/one/units.jsonl" >"$work/killed/units.jsonl"
printf '{"unit": "table1/refer' >>"$work/killed/units.jsonl"
output=$("$casevac" replicate --tables 1 --trials 3 --seed 7 --out "$work/killed" 2>&1 >/dev/null)
grep -q "units.jsonl line 5: not valid JSON; skipped" <<<"$output" || fail "torn line not reported: $output"
[ "$(grep -c '^\[' <<<"$output")" -eq 5 ] || fail "resume should run exactly the 5 missing units"
[ "$(units_without_time "$work/killed/units.jsonl")" = "$(units_without_time "$work/one/units.jsonl")" ] ||
  fail "resumed run differs from the uninterrupted one (or has duplicates)"

# A partial run (only the first column's units) reports "-" for the missing columns, not 0.
mkdir "$work/partial" && cp "$work/one/manifest.json" "$work/partial/"
head -n 3 "$work/one/units.jsonl" >"$work/partial/units.jsonl"
"$casevac" report "$work/partial" >/dev/null 2>&1 || fail "report of a partial run"
grep -q "partial: 3 of 9 units present" "$work/partial/report.md" || fail "partial run not flagged"
grep -Eq '^\| # of Successes \| [0-9]+ \[[^]]*\] \| [^|]+ \| - \| [^|]+ \| - \| [^|]+ \|$' \
  "$work/partial/report.md" || fail "missing columns should count '-': $(grep 'of Successes' "$work/partial/report.md")"

# Refusals: a different seed, a foreign directory, a corrupt line under --strict.
expect 2 "holds a run with a different seed" -- replicate --tables 1 --trials 3 --seed 8 --out "$work/one"
mkdir "$work/foreign" && echo hello >"$work/foreign/notes.txt"
expect 2 "is not empty and holds no casevac run" -- replicate --tables 1 --out "$work/foreign"
mkdir "$work/strict" && cp "$work/one/manifest.json" "$work/strict/" && echo '{bad' >"$work/strict/units.jsonl"
expect 2 "units.jsonl line 1: not valid JSON \(--strict\)" -- replicate --tables 1 --trials 3 --seed 7 --out "$work/strict" --strict

# Shards: the two halves together are the whole run.
for k in 0 1; do
  "$casevac" replicate --tables 1 --trials 3 --seed 7 --shard "$k/2" --out "$work/shard$k" --quiet >/dev/null || fail "shard $k"
done
cat "$work/shard0/units.jsonl" "$work/shard1/units.jsonl" >"$work/shards.jsonl"
[ "$(units_without_time "$work/shards.jsonl")" = "$(units_without_time "$work/one/units.jsonl")" ] ||
  fail "shards 0/2 + 1/2 differ from one run"

# GNU parallel: four shards on two job slots, merged, equal the one-machine run unit for unit.
parallel --will-cite -j 2 "$casevac" replicate --tables 1 --trials 3 --seed 7 \
  --shard {}/4 --out "$work/p{}" --quiet ::: 0 1 2 3 >/dev/null || fail "parallel shards"
"$casevac" merge --out "$work/merged" "$work"/p0 "$work"/p1 "$work"/p2 "$work"/p3 >/dev/null 2>&1 ||
  fail "merge of four shards"
[ "$(units_without_time "$work/merged/units.jsonl")" = "$(units_without_time "$work/one/units.jsonl")" ] ||
  fail "merged shards differ from one run"
[ -s "$work/merged/report.html" ] && grep -q "merged from 4 shards" "$work/merged/report.md" ||
  fail "merge wrote no report"
expect 2 "are the same shard 1/4" -- merge --out "$work/m2" "$work/p1" "$work/p1"
"$casevac" replicate --tables 1 --trials 3 --seed 8 --shard 1/4 --out "$work/seed8" --quiet >/dev/null
expect 2 "are different runs: their seed differ" -- merge --out "$work/m3" "$work/p0" "$work/seed8"
expect 2 "must be a new or empty directory" -- merge --out "$work/one" --partial "$work/p0"
# A missing shard, or one cut short, is refused unless --partial (then a warning).
expect 2 "shard 1/4 is missing: rerun its replicate command" -- merge --out "$work/m4" "$work/p0" "$work/p2" "$work/p3"
mkdir "$work/p1short" && cp "$work/p1/manifest.json" "$work/p1short/" && head -n 1 "$work/p1/units.jsonl" >"$work/p1short/units.jsonl"
expect 2 "p1short \(shard 1/4\) is incomplete: 1 of [0-9]+ units" -- merge --out "$work/m5" "$work"/p0 "$work"/p1short "$work"/p2 "$work"/p3
expect 0 "is incomplete: 1 of [0-9]+ units; the merged report is partial" -- merge --out "$work/m6" --partial "$work"/p0 "$work"/p1short "$work"/p2 "$work"/p3

# Table 5 (9x9) once, small, in the release build only (training is slow under the sanitizers).
if [ "${CASEVAC_LIGHT_TESTS:-0}" != 1 ]; then
  expect 0 "Total number of training epochs: 500" -- replicate --tables 5 --quick --trials 1 --jobs 2 --quiet
fi

# The online tables: 294 every game on the deterministic 5x5 game; the figure as an SVG file.
expect 0 "# of Successes +5 +50 +5 +50" -- replicate --tables 3 --reps 5 --quiet
"$casevac" replicate --tables 4 --reps 3 --observations 10,75 --out "$work/t4" --quiet >/dev/null || fail "table 4"
grep -q "<svg" "$work/t4/figure-5x5-success-vs-observations-reference.svg" || fail "no success-vs-observations figure"
expect 2 "holds a run with a different settings" -- replicate --tables 4 --reps 3 --observations 10 --out "$work/t4"

# The DQN tables: Table 2 small; the same units for any --jobs (float32 training is deterministic
# within a build).
"$casevac" replicate --tables 2 --reps 3 --seed 5 --jobs 1 --out "$work/d1" --quiet >/dev/null || fail "table 2, 1 job"
"$casevac" replicate --tables 2 --reps 3 --seed 5 --jobs 2 --out "$work/d2" --quiet >/dev/null || fail "table 2, 2 jobs"
[ "$(units_without_time "$work/d1/units.jsonl")" = "$(units_without_time "$work/d2/units.jsonl")" ] ||
  fail "table 2 units differ between --jobs 1 and 2"
grep -q "Greedy game of the trained network won" "$work/d1/report.md" || fail "table 2 report lacks the greedy row"

# The DQN's units follow the SIMD width: a Table 2 run from another SIMD build is refused; a
# Table 1 run (integer and double arithmetic, the same on every build) resumes. The other build
# is played by an edited manifest without its identity_digest (a manifest as casevac wrote it
# before the digest, taken as it is; an edit under a digest is refused, see fault_test.sh).
grep -q '"simd": *"[^"]' "$work/d1/manifest.json" || fail "manifest lacks the SIMD instruction sets"
mark_other_simd() { python3 -c 'import json,sys; p=sys.argv[1]; m=json.load(open(p)); m["simd"]="other"; del m["identity_digest"]; json.dump(m,open(p,"w"))' "$1"; }
mark_other_simd "$work/d1/manifest.json"
expect 2 "holds a run with a different simd" -- replicate --tables 2 --reps 3 --seed 5 --out "$work/d1"
mark_other_simd "$work/one/manifest.json"
expect 0 "Table 1\\." -- replicate --tables 1 --trials 3 --seed 7 --out "$work/one"

# Report generation from a fixed units file: the Markdown is golden.
golden=$(dirname "$0")/golden
mkdir "$work/golden" && cp "$golden/manifest.json" "$golden/units.jsonl" "$work/golden/"
"$casevac" report "$work/golden" >/dev/null 2>&1 || fail "report of the golden directory"
diff -u "$golden/report.md" "$work/golden/report.md" || fail "report.md differs from tests/cli/golden/report.md"
grep -q "<svg" "$work/golden/report.html" && ! grep -Eq "(src|href)=\"http" "$work/golden/report.html" ||
  fail "report.html should hold inline SVG and no external files"

if [ "$failures" -gt 0 ]; then
  echo "$failures replicate check(s) failed"
  exit 1
fi
echo "all replicate checks passed"
