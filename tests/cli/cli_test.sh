#!/usr/bin/env bash
# Usage: cli_test.sh CASEVAC_BINARY ASSETS_DIR. Each check runs the CLI and asserts the exit
# code and the output; the script reports every failure and exits 1 if there was any.
set -uo pipefail
source "$(dirname "$0")/lib.sh"

bad() { printf '%s' "$2" >"$work/$1.json"; echo "$work/$1.json"; }

expect 0 '^casevac 0\.[0-9]+\.[0-9]+ \(git ' -- --version
expect 0 'optimum' -- --help
expect 0 '--adversary' -- optimum --help
expect 2 'A subcommand is required|requires at least 1' -- 
expect 2 "unknown command 'frobnicate'" -- frobnicate
expect 2 'arguments were not expected: red --colour' -- optimum --scenario "$assets/scenarios/paper-5x5.json" --colour red
expect 2 'does not exist|File does not exist' -- optimum --scenario /nonexistent.json
expect 2 "unknown movement 'sideways'" -- optimum --scenario "$assets/scenarios/paper-5x5.json" --adversary sideways

# The published optima, as a table and as JSON.
expect 0 'paper-5x5 +clockwise +400 +294\.000000 +1\.000000' -- optimum --scenario "$assets/scenarios/paper-5x5.json"
expect 0 'paper-9x9 +counterclockwise +20736 +475\.000000' -- optimum --scenario "$assets/scenarios/paper-9x9.json" --adversary counterclockwise
# The shipped game beyond the exact model: refused at once, naming its size and the limit.
expect 2 "^casevac optimum: .*evac-20.json: the exact model of 'evac-20' has 58982400 states and 747110400 transitions, 29\.3 GiB, more than the limit of [0-9.]+ GiB \(states = cells x territory sizes x 2\^rewards\)" -- optimum --scenario "$assets/scenarios/evac-20.json"
expect 0 '"expected_return":294\.0.*"success_probability":1\.0|"adversary":"clockwise".*"expected_return":294' -- optimum --scenario "$assets/scenarios/paper-5x5.json" --json
# In a batch (scripts/run.sh: every shipped scenario) a scenario beyond the limit is skipped with
# a note, and the rows after it are still solved.
batch=$("$casevac" optimum --scenario "$assets/scenarios/evac-20.json" "$assets/scenarios/paper-5x5.json" 2>&1) ||
  fail "optimum over evac-20 and paper-5x5 -> exit $? (want 0): $batch"
grep -Eq 'paper-5x5 +clockwise +400 +294\.000000' <<<"$batch" || fail "no paper-5x5 row after evac-20: $batch"
grep -Eq "^casevac optimum: skipped .*evac-20.json: the exact model of 'evac-20' has" <<<"$batch" ||
  fail "no note on the skipped evac-20: $batch"
# A batch with nothing left to solve is an error, and prints no table.
none=$("$casevac" optimum --scenario "$assets/scenarios/evac-20.json" "$assets/scenarios/evac-20.json" 2>"$work/none.err")
status=$?
[ "$status" -eq 2 ] || fail "optimum over evac-20 twice -> exit $status (want 2)"
[ -z "$none" ] || fail "optimum over evac-20 twice printed a table: $none"
grep -Eq "^casevac optimum: --scenario: no scenario .*could be solved" "$work/none.err" ||
  fail "no error for a batch with nothing solved: $(cat "$work/none.err")"

json=$("$casevac" optimum --scenario "$assets/scenarios/paper-5x5.json" --adversary clockwise,random --json)
[ "$(wc -l <<<"$json")" -eq 2 ] || { fail "--json with two movements should print two lines"; }
for key in scenario scenario_file adversary expected_return success_probability states; do
  grep -q "\"$key\"" <<<"$json" || { fail "--json lacks key $key"; }
done
expect 0 'random \(shared coin\)' -- optimum --scenario "$assets/scenarios/paper-9x9.json" --adversary random --shared-coin
expect 2 'shared_random_coin' -- optimum --scenario "$assets/scenarios/ace.json" --shared-coin

# Bad scenario files: one line naming the file, the field and the problem; exit 2.
expect 2 "clockwise needs a territory that is a simple loop" -- optimum --scenario "$assets/scenarios/ace.json" --adversary clockwise
expect 2 "bad1.json: malformed JSON" -- optimum --scenario "$(bad bad1 '{"name": ')"
expect 2 "bad2.json: size: must be between 2 and 128 \(got 1\)" -- optimum --scenario "$(bad bad2 '{"name":"x","size":1,"start":[0,0],"exits":[[0,1]],"rewards":[],"adversaries":[]}')"
expect 2 "bad3.json: rewards\[0\]\.cell: \(1, 1\) is an exit" -- optimum --scenario "$(bad bad3 '{"name":"x","size":3,"start":[0,0],"exits":[[1,1]],"rewards":[{"cell":[1,1]}],"adversaries":[]}')"
expect 2 "directory" -- optimum --scenario "$work"
lines=$("$casevac" optimum --scenario "$(bad bad4 '{"name":"x"}')" 2>&1 | wc -l)
[ "$lines" -eq 1 ] || { fail "a bad scenario should give a one-line error (got $lines lines)"; }

# casevac run: one trial / game.
expect 0 '"exact_optimum":294\.0.*"trial":\{.*"wins":' -- run --scenario "$assets/scenarios/paper-5x5.json" --method tabular --seed 3 --json
expect 0 'trial.greedy: ' -- run --scenario "$assets/scenarios/paper-5x5.json" --method tabular --epochs 50
expect 0 '"outcome":"success".*"reward":294' -- run --scenario "$assets/scenarios/paper-5x5.json" --method optimum --json
"$casevac" run --scenario "$assets/scenarios/paper-5x5.json" --method tabular --epochs 40 --trace "$work/trace.jsonl" >/dev/null
[ "$(wc -l <"$work/trace.jsonl")" -eq 40 ] || { fail "--trace should write one line per epoch"; }
grep -q '"epoch":0,"epsilon":1.0' "$work/trace.jsonl" || { fail "trace lacks epoch 0 with epsilon 1"; }
expect 0 '"outcome":"success".*"total_reward":294' -- run --scenario "$assets/scenarios/paper-5x5.json" --method online --observations 8 --json
"$casevac" run --scenario "$assets/scenarios/paper-5x5.json" --method online --dump-lp "$work/lp" --trace "$work/online.jsonl" >/dev/null
[ "$(ls "$work/lp" | wc -l)" -ge 8 ] && grep -q "^Minimize" "$work/lp/step-000-model-1.lp" || fail "--dump-lp should write CPLEX LP models"
[ "$(wc -l <"$work/online.jsonl")" -eq 8 ] && grep -q '"status":"optimal"' "$work/online.jsonl" || fail "online trace: one line per step"
# evac-64 (64x64, 24 casualties, 8 patrols): every method that cannot play it refuses on one
# line naming the count and the limit (exit 2), at once; the improved planner plays it.
e64="$assets/scenarios/evac-64.json"
expect 2 "^casevac run: the exact model of 'evac-64' has [0-9]+ states" -- run --scenario "$e64" --method optimum
expect 2 "^casevac run: tabular: a Q table of 'evac-64' has [0-9]+ rows \(2\^rewards x cells\)" -- run --scenario "$e64" --method tabular
expect 2 "^casevac run: tabular: a Q table of 'evac-64' has [0-9]+ rows \(game states\)" -- run --scenario "$e64" --method tabular --profile improved
expect 2 "^casevac run: dqn: a unit on 'evac-64' \(a network of 278000 weights, 3000 games of up to 16384 steps\) may train for [0-9]+ multiply-adds, more than the limit of 1000000000000000" -- run --scenario "$e64" --method dqn --profile improved
expect 2 "^casevac run: dqn: a unit on 'evac-64' .* more than the limit" -- run --scenario "$e64" --method dqn
expect 2 "^casevac run: online: the first step on 'evac-64' would plan over 1345781760 .* states .* more than the limit of 33554432 states" -- run --scenario "$e64" --method online
expect 2 "^casevac run: online: the first step on 'evac-64' would plan over [0-9]+ .* more than the limit" -- run --scenario "$e64" --method online --profile paper
expect 0 '"outcome":"success"' -- run --scenario "$e64" --method online --profile improved --observations 25 --seed 3 --json
"$casevac" run --scenario "$e64" --method online --profile improved --seed 2 --trace "$work/e64.jsonl" >/dev/null || fail "evac-64 run"
grep -q '"layer":"ordered"' "$work/e64.jsonl" || fail "evac-64 trace: the ordered layer"
# The trace says which layer answered each step: the reference profile's own model; the improved
# profile's exact DP where it fits, else its ordered layer.
grep -q '"layer":"model"' "$work/online.jsonl" || fail "online trace: the reference profile's layer"
"$casevac" run --scenario "$assets/scenarios/paper-5x5.json" --method online --profile improved --trace "$work/improved.jsonl" >/dev/null
[ "$(grep -c '"layer":"exact"' "$work/improved.jsonl")" -eq "$(wc -l <"$work/improved.jsonl")" ] || fail "improved trace: exact layer"
expect 2 "^casevac run: --phi: applies to method online only, not to method tabular$" -- run --scenario "$assets/scenarios/paper-5x5.json" --method tabular --phi 3
# Deep Q-learning: one replication, its per-epoch trace and its network, which loads back.
"$casevac" run --scenario "$assets/scenarios/paper-5x5.json" --method dqn --seed 3 --json \
  --trace "$work/dqn.jsonl" --save-model "$work/net.json" >"$work/dqn.json" || fail "dqn run"
python3 - "$work/dqn.json" "$work/dqn.jsonl" "$work/net.json" <<'PY' || fail "dqn run outputs"
import json, sys
summary = json.load(open(sys.argv[1]))
epochs = [json.loads(l) for l in open(sys.argv[2])]
net = json.load(open(sys.argv[3]))
assert summary["method"] == "dqn" and summary["profile"] == "reference", summary
assert summary["config"]["action_set"] == "frozen_at_start"
assert summary["config"]["leaky_alpha"] == 0.24, summary["config"]  # the float32 setting, not widened
assert len(epochs) == summary["replication"]["epochs"]
assert (epochs[-1]["outcome"] == "success") == (summary["replication"]["outcome"] == "success")
assert net["format"] == "casevac-mlp" and len(net["layers"]) == 3
PY
expect 0 '"action_set":"legal".*"epochs":2' -- run --scenario "$assets/scenarios/paper-5x5.json" --method dqn --profile paper --epochs 2 --json
# --all-epochs: a learning curve; the paper profile's first capture no longer ends the replication.
"$casevac" run --scenario "$assets/scenarios/paper-5x5.json" --method dqn --profile paper --epochs 30 \
  --all-epochs --seed 2 --json --trace "$work/curve.jsonl" >"$work/curve.json" || fail "dqn --all-epochs run"
python3 - "$work/curve.json" "$work/curve.jsonl" <<'PY' || fail "dqn --all-epochs outputs"
import json, sys
summary = json.load(open(sys.argv[1]))
epochs = [json.loads(l) for l in open(sys.argv[2])]
config = summary["config"]
assert not config["stop_at_first_win"] and not config["capture_fails_replication"], config
assert len(epochs) == 30 == summary["replication"]["epochs"], len(epochs)
assert sum(e["outcome"] == "captured" for e in epochs) >= 2, [e["outcome"] for e in epochs]
PY
# The improved tabular profile: its budget by default, and --trace's learning curve (the greedy
# policy's exact evaluation every epochs / 100 epochs and after the last).
expect 0 '"epochs":5000,.*"full_game_state":true.*"profile":"improved"' -- run --scenario "$assets/scenarios/paper-5x5.json" --method tabular --profile improved --json
"$casevac" run --scenario "$assets/scenarios/paper-5x5.json" --method tabular --profile improved \
  --adversary random --epochs 300 --seed 2 --json --trace "$work/tabular-curve.jsonl" >"$work/tabular-curve.json" ||
  fail "tabular improved --trace run"
python3 - "$work/tabular-curve.json" "$work/tabular-curve.jsonl" <<'PY' || fail "tabular improved --trace outputs"
import json, sys
summary = json.load(open(sys.argv[1]))
epochs = [json.loads(l) for l in open(sys.argv[2])]
assert summary["profile"] == "improved" and summary["config"]["full_game_state"], summary["config"]
# A linear epsilon schedule: the harmonic decay's beta would be a dead switch.
assert summary["config"]["epsilon_linear_fraction"] is not None, summary["config"]
assert "epsilon_beta" not in summary["config"], summary["config"]
assert summary["trial"]["greedy"]["printed_successful"] is None  # a per-cell criterion
assert len(epochs) == 300, len(epochs)
curve = [e for e in epochs if "greedy" in e]
assert [e["epoch"] + 1 for e in curve] == list(range(3, 301, 3)), [e["epoch"] for e in curve]
assert curve[-1]["greedy"] == summary["trial"]["greedy"]["evaluation"], (curve[-1], summary["trial"])
PY
expect 2 "^casevac run: --save-model: applies to method dqn only, not to method tabular$" -- run --scenario "$assets/scenarios/paper-5x5.json" --method tabular --save-model "$work/x.json"
expect 2 "^casevac run: --all-epochs: applies to method dqn only, not to method online$" -- run --scenario "$assets/scenarios/paper-5x5.json" --method online --all-epochs
expect 2 "^casevac run: --epochs: must be 1..10000000 \(got 0\)$" -- run --scenario "$assets/scenarios/paper-5x5.json" --method dqn --epochs 0
# The registry says which flags apply; a method without profiles refuses --profile.
expect 2 "^casevac run: --profile: method optimum has no profiles$" -- run --scenario "$assets/scenarios/paper-5x5.json" --method optimum --profile paper
expect 2 "^casevac run: --dump-lp: applies to method online only, not to method dqn$" -- run --scenario "$assets/scenarios/paper-5x5.json" --method dqn --dump-lp "$work/lp2"
expect 2 "^casevac run: --method: manual is played on the page only$" -- run --scenario "$assets/scenarios/paper-5x5.json" --method manual
expect 0 '"profile":null' -- run --scenario "$assets/scenarios/paper-5x5.json" --method optimum --json
# Seeds are decimal integers in 0..2^64-1, nothing else.
for seed in -1 18446744073709551616 "" 1e3 " 7" 0x10; do
  expect 2 "^casevac run: --seed: must be an integer 0..18446744073709551615 \(got '" -- run --scenario "$assets/scenarios/paper-5x5.json" --method optimum --seed "$seed"
done
expect 0 '"seed":"18446744073709551615"' -- run --scenario "$assets/scenarios/paper-5x5.json" --method optimum --seed 18446744073709551615 --json
[ ! -e "$work/x.json" ] || fail "a refused run must not write its model"
expect 2 "--method: unknown method 'magic'" -- run --scenario "$assets/scenarios/paper-5x5.json" --method magic
expect 2 "^casevac run: --epochs: applies to method tabular or dqn only, not to method optimum$" -- run --scenario "$assets/scenarios/paper-5x5.json" --method optimum --epochs 5
expect 2 "^casevac run: --profile: unknown profile 'best' \(expected one of reference, paper, improved\)$" -- run --scenario "$assets/scenarios/paper-5x5.json" --method tabular --profile best
expect 2 "ace.json: adversaries\[0\].movement: clockwise needs" -- run --scenario "$assets/scenarios/ace.json" --method tabular --adversary clockwise

# Result files never replace what their path names unless it is a regular file (or new): a
# symbolic link is written through to its target, a character device or a FIFO with a reader is
# written as it is, a directory or a FIFO nobody reads is refused (exit 2), and a refused write
# leaves no temporary file behind.
tabular_trace() { "$casevac" run --scenario "$assets/scenarios/paper-5x5.json" --method tabular --epochs 5 --trace "$@"; }
mkdir -p "$work/targets" && cd "$work/targets" || fail "cannot enter $work/targets"
echo old >real.jsonl && ln -s real.jsonl link && ln -s new.jsonl dangling
tabular_trace link >/dev/null || fail "--trace through a symbolic link"
[ -L link ] && [ "$(wc -l <real.jsonl)" -eq 5 ] || fail "--trace through a link must keep the link and write its target"
tabular_trace dangling >/dev/null || fail "--trace through a dangling link"
[ -L dangling ] && [ "$(wc -l <new.jsonl)" -eq 5 ] || fail "--trace through a dangling link must create its target"
mkfifo fifo
exec 3<>fifo  # a reader (read-write, so opening does not block)
tabular_trace fifo >/dev/null || fail "--trace into a FIFO with a reader"
[ -p fifo ] || fail "--trace must not replace a FIFO"
[ "$(timeout 5 head -n 5 <&3 | grep -c '"epoch"')" -eq 5 ] || fail "the FIFO's reader should read 5 epochs"
exec 3<&-
mkfifo lonely
expect 2 "lonely: a FIFO that nobody reads" -- run --scenario "$assets/scenarios/paper-5x5.json" --method tabular --epochs 5 --trace lonely
[ -p lonely ] || fail "a refused FIFO must stay a FIFO"
mkdir adir
expect 2 "adir: is a directory" -- run --scenario "$assets/scenarios/paper-5x5.json" --method tabular --epochs 5 --trace adir
"$casevac" run --scenario "$assets/scenarios/paper-5x5.json" --method dqn --epochs 2 --save-model link >/dev/null ||
  fail "--save-model through a symbolic link"
[ -L link ] && grep -q casevac-mlp real.jsonl || fail "--save-model through a link must keep the link"
if [ "$(id -u)" -eq 0 ] && mknod null c 1 3 2>/dev/null; then
  tabular_trace null >/dev/null || fail "--trace into a character device"
  "$casevac" run --scenario "$assets/scenarios/paper-5x5.json" --method dqn --epochs 2 --save-model null >/dev/null ||
    fail "--save-model into a character device"
  [ -c null ] || fail "--trace and --save-model must not replace a character device"
else
  echo "note: not root (or mknod refused): the character-device check was skipped"
fi
[ -z "$(ls -a | grep '\.tmp')" ] || fail "temporary files left behind: $(ls -a | grep '\.tmp')"
cd - >/dev/null || true

if [ "$failures" -gt 0 ]; then
  echo "$failures CLI check(s) failed"
  exit 1
fi
echo "all CLI checks passed"
