#!/usr/bin/env bash
# Usage: compare_test.sh CASEVAC_BINARY ASSETS_DIR. `casevac compare`: the comparison's rows,
# the exact optimum as the yardstick, the same table for any --jobs, resume and report, and a
# one-line refusal of every bad flag or file.
set -uo pipefail
source "$(dirname "$0")/lib.sh"
five="$assets/scenarios/paper-5x5.json"
compare() { "$casevac" compare --scenario "$five" --methods tabular,online,optimum --games 2 --quiet "$@"; }

# Bad input: exit 2, one line naming the flag. The methods are the registry's that `casevac run`
# plays, as its help lists them.
methods=$("$casevac" run --help | sed -n 's/^ *--method TEXT REQUIRED *//p')
[ -n "$methods" ] || fail "casevac run --help lists no methods"
expect 2 "^casevac compare: --methods: unknown method 'best' \(expected a comma list of $methods, or all\)$" -- compare --scenario "$five" --methods best
expect 2 "^casevac compare: --methods: unknown method 'manual'" -- compare --scenario "$five" --methods manual
expect 2 "^casevac compare: --adversary: " -- compare --scenario "$five" --adversary sideways
expect 2 "^casevac compare: --profiles: unknown profile 'best'" -- compare --scenario "$five" --profiles best
expect 2 "^casevac compare: .*missing.json" -- compare --scenario "$work/missing.json"
expect 2 "^casevac compare: --scenario: two scenarios are named 'paper-5x5'" -- compare --scenario "$five" "$five" --methods optimum
expect 2 "--games" -- compare --scenario "$five" --games 0
expect 2 "--scenario is required" -- compare
# --adversary all: the three movements, leaving out (and naming) those a territory does not allow;
# asked for by name, such a movement is an error.
ace="$assets/scenarios/ace.json"
expect 2 "^casevac compare: .*clockwise needs a territory that is a simple loop" -- compare --scenario "$ace" --adversary clockwise --methods optimum
"$casevac" compare --scenario "$ace" "$five" --adversary all --methods optimum --games 1 --quiet --json >"$work/all.json" ||
  fail "compare --adversary all"
python3 - "$work/all.json" <<'EOF' || fail "compare --adversary all: blocks and notes"
import json, sys
t = json.load(open(sys.argv[1]))
assert [b["heading"] for b in t["blocks"]] == [
    "ace, adversaries random", "paper-5x5, adversaries clockwise",
    "paper-5x5, adversaries counterclockwise", "paper-5x5, adversaries random"], [b["heading"] for b in t["blocks"]]
skipped = [s for s in t["setup"] if s.startswith("skipped: ")]
assert len(skipped) == 2 and all(s.startswith("skipped: ace with --adversary ") for s in skipped), skipped
assert "clockwise needs a territory that is a simple loop" in skipped[0], skipped
EOF
expect 2 "unknown table 'comparison'" -- replicate --tables comparison

# The rows: every method beside the optimum, whose regret is 0 by definition; the optimum's
# success probability and return are the exact model's.
compare --json --adversary clockwise,random --profiles improved,reference >"$work/table.json" ||
  fail "compare --json"
python3 - "$work/table.json" <<'EOF' || fail "the comparison's JSON"
import json, sys
t = json.load(open(sys.argv[1]))
assert t["table"] == 9 and t["profile"] == "improved, reference", t["profile"]
assert [b["heading"] for b in t["blocks"]] == ["paper-5x5, adversaries clockwise", "paper-5x5, adversaries random"]
for block in t["blocks"]:
    assert block["columns"] == ["tabular improved", "tabular reference", "online improved",
                                "online reference", "optimum"], block["columns"]
    rows = {line["label"]: line["ours"] for line in block["lines"]}
    assert rows["Units"] == [2] * 5
    assert rows["Regret vs the exact optimum"][-1] == 0
    optimum = rows["Exact optimum of the game"]  # of each column's game as its profile plays it
    assert optimum[0] == optimum[2] == optimum[4] > 0, optimum
    assert rows["Success probability of the final policy (exact)"][2] is None  # a planner's games
    assert rows["Decision milliseconds per step (mean)"][0] is None  # not measured for a learner
    assert rows["Training games per unit"][0] == 5000 and rows["Training games per unit"][1] == 1000
    lines = {line["label"]: line for line in block["lines"]}
    wins = lines["Successful units (the method's own test)"]["intervals"]  # Wilson, 2 units
    assert wins["kind"] == "wilson" and all(0 <= low <= high <= 2 for low, high in wins["per_column"]), wins
    ret = lines["Return (exact expected return of the policy, or the game's score)"]["intervals"]
    assert ret["kind"] == "bootstrap" and len(ret["per_column"]) == 5, ret
clockwise = {l["label"]: l["ours"] for l in t["blocks"][0]["lines"]}
assert clockwise["Return (exact expected return of the policy, or the game's score)"][-1] == 294
assert clockwise["Success probability of the final policy (exact)"][-1] == 1
EOF

# "scenario" and the movement the file gives are one game: one block.
"$casevac" compare --scenario "$five" --methods optimum --games 1 --quiet --json --adversary scenario,clockwise >"$work/once.json" || fail "compare scenario,clockwise"
python3 -c 'import json,sys; t=json.load(open(sys.argv[1])); assert [b["heading"] for b in t["blocks"]] == ["paper-5x5, adversaries clockwise"]' \
  "$work/once.json" || fail "the file's movement named twice should give one block"

# Same table for any --jobs (time rows aside), and the run directory resumes and reports.
without_time() {
  python3 -c '
import json, sys
t = json.load(open(sys.argv[1]))
for b in t["blocks"]:
    b["lines"] = [l for l in b["lines"] if "econds" not in l["label"] and "illiseconds" not in l["label"]]
print(json.dumps(t, sort_keys=True))' "$1"
}
compare --json --seed 5 --jobs 1 --out "$work/one" >"$work/one.json" || fail "jobs 1 run"
compare --json --seed 5 --jobs 2 --out "$work/two" >"$work/two.json" || fail "jobs 2 run"
[ "$(without_time "$work/one.json")" = "$(without_time "$work/two.json")" ] ||
  fail "the comparison differs between --jobs 1 and --jobs 2"
[ "$(units_without_time "$work/one/units.jsonl")" = "$(units_without_time "$work/two/units.jsonl")" ] ||
  fail "units differ between --jobs 1 and --jobs 2"
[ "$(wc -l <"$work/one/units.jsonl")" -eq 6 ] || fail "expected 6 units (3 columns x 2)"
grep -q '"unit": *"compare/paper-5x5/scenario/tabular/improved/0"' "$work/one/units.jsonl" ||
  fail "unit names: $(head -c 300 "$work/one/units.jsonl")"
head -n 3 "$work/one/units.jsonl" >"$work/half.jsonl" && mv "$work/half.jsonl" "$work/one/units.jsonl"
output=$(compare --seed 5 --out "$work/one" 2>&1 >/dev/null)
[ "$(units_without_time "$work/one/units.jsonl")" = "$(units_without_time "$work/two/units.jsonl")" ] ||
  fail "the resumed comparison differs: $output"
expect 2 "holds a run with a different seed" -- compare --scenario "$five" --methods tabular,online,optimum --games 2 --seed 6 --out "$work/one"
"$casevac" report "$work/one" >/dev/null 2>&1 || fail "report of a comparison"
grep -q "^## Comparison\. Every method against the exact optimum (profiles improved)$" "$work/one/report.md" ||
  fail "report.md heading: $(grep '^## ' "$work/one/report.md")"
grep -q "^| Regret vs the exact optimum | " "$work/one/report.md" || fail "report.md rows"
grep -q "<h2>Comparison. Every method" "$work/one/report.html" || fail "report.html heading"
for chart in "Regret per method and game" "Successful units per method and game"; do
  grep -q "aria-label=\"$chart\"" "$work/one/report.html" || fail "report.html lacks the chart '$chart'"
done

# A game whose exact model fits no machine (16x16, 14 rewards: 268 million states, over 90 GiB):
# the optimum refuses it on a line, both planners play it (the improved one in its ordered
# layer), and the regret is against the best method there.
python3 -c '
import json, sys
json.dump({"name": "wide", "size": 16, "start": [0, 0], "exits": [[15, 15]],
           "rewards": [{"cell": [2, r + 1]} for r in range(14)],
           "adversaries": [{"start": [7, 7], "territory": {"ring": {"center": [8, 8]}}, "movement": "random"},
                           {"start": [11, 2], "territory": {"ring": {"center": [12, 3]}}, "movement": "clockwise"}]},
          open(sys.argv[1], "w"))' "$work/wide.json"
"$casevac" compare --scenario "$work/wide.json" --methods online,optimum --profiles paper,improved --games 2 --quiet \
  >"$work/wide.txt" 2>&1 || fail "compare on a game without an exact optimum: $(head -c 500 "$work/wide.txt")"
grep -q "^  not run: optimum on wide, adversaries random+clockwise: the exact model of 'wide' has 268435456 states" "$work/wide.txt" ||
  fail "the optimum's refusal: $(grep 'not run' "$work/wide.txt")"
grep -q "^  not run: online improved" "$work/wide.txt" && fail "the improved planner refused: $(grep 'not run' "$work/wide.txt")"
grep -Eq "^Regret vs the best method here \(no exact optimum\) +[0-9.]+ +[0-9.]+ +-$" "$work/wide.txt" ||
  fail "regret against the best method: $(grep Regret "$work/wide.txt")"
grep -Eq "^Units +2 +2 +-$" "$work/wide.txt" || fail "units of the columns: $(grep ^Units "$work/wide.txt")"

# `replicate --tables compare`: the shipped scenarios, every method (one shard's unit, to be quick;
# planning solves evac-16's exact model once: the release build only). Within 2 GB of address
# space: planning builds every column's method, and a tabular column's table for the page's shown
# trial (2.8 GB on evac-20) is made only when the page uses it.
if [ "${CASEVAC_LIGHT_TESTS:-0}" != 1 ]; then
  (ulimit -v 2000000; "$casevac" replicate --tables compare --profile improved --quick --shard 0/100000 --quiet) >"$work/shipped.txt" 2>&1 ||
    fail "replicate --tables compare: $(tail -c 500 "$work/shipped.txt")"
  grep -q "^Comparison\. Every method against the exact optimum (profiles improved)$" "$work/shipped.txt" ||
    fail "replicate --tables compare: its heading"
  # 6 scenarios x 4 methods x 3 games, less the 3 of the optimum on evac-20 and the 9 of the
  # optimum, tabular and DQN on evac-64 (refused, each a "not run" row with its reason).
  grep -q "partial: 1 of 60 units present" "$work/shipped.txt" || fail "units: $(grep partial "$work/shipped.txt")"
  for method in tabular dqn optimum; do
    grep -q "^  not run: $method improved on evac-64, .*the limit of" "$work/shipped.txt" ||
      grep -q "^  not run: $method on evac-64, .*the limit of" "$work/shipped.txt" || fail "$method's refusal of evac-64"
  done
  for game in "paper-5x5, adversaries clockwise" "paper-9x9, adversaries clockwise" "ace, adversaries random" \
              "evac-16, adversaries clockwise+random+counterclockwise" "evac-20, adversaries clockwise+random+counterclockwise" \
              "evac-64, adversaries clockwise+counterclockwise+random"; do
    grep -q "^$game" "$work/shipped.txt" || fail "replicate --tables compare lacks the block '$game'"
  done
  # The larger exact game: its state count as README gives it (256 cells x 8 x 24 x 4 x 2^3), and
  # an optimum within the best conceivable route (three casualties and the exit: 700 less steps).
  "$casevac" optimum --scenario "$assets/scenarios/evac-16.json" --json >"$work/evac16.json" || fail "optimum of evac-16"
  python3 -c '
import json, sys
o = json.load(open(sys.argv[1]))
assert o["states"] == 256 * 8 * 24 * 4 * 2**3 and o["transitions"] == 17694720, o
assert 0 < o["expected_return"] <= 700 - 30 and 0 <= o["success_probability"] <= 1, o' "$work/evac16.json" ||
    fail "evac-16's exact model: $(cat "$work/evac16.json")"
  grep -q "^  not run: optimum on evac-20, adversaries clockwise+random+counterclockwise: the exact model of 'evac-20' has 58982400 states" "$work/shipped.txt" ||
    fail "the optimum's refusal of evac-20: $(grep 'not run' "$work/shipped.txt")"
fi

[ "$failures" -eq 0 ] || { echo "$failures failure(s)"; exit 1; }
echo "compare tests passed"
