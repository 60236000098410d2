#!/bin/bash
# casevac-bench scale on a tiny subset (usage: bench_scale_test.sh CASEVAC_BENCH): the lines it
# prints and their shape, never its speed; a bad subset is refused.
bench=$1
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
number='[0-9]+(\.[0-9]+)?'

output=$(CASEVAC_SCALE_SIZES=16,20 CASEVAC_SCALE_CASUALTIES=4,16 CASEVAC_SCALE_GAMES=1 "$bench" scale 2>&1)
status=$?
[ "$status" -eq 0 ] || fail "scale exited $status: $output"
for size in 16 20; do
  line="^scale: ${size}x${size} casualties=4 patrols=1 games=1 won=[01] truncated=[01] refused=0 decisions=[1-9][0-9]* clock=wall mean_decision_ms=$number worst_decision_ms=$number mean_return=-?$number( [a-z_]+=-?$number)*$"
  grep -Eq -- "$line" <<<"$output" || fail "no well-formed line for ${size}x${size}: $output"
done
# The 16x16 game is small enough for the exact optimum, so its line has the regret, and for the
# planner's exact layer; five patrols
# do not fit 16x16 (guarded casualties 6 apart, 3 from the border) but do 20x20, which alone
# makes no growth line.
grep -Eq -- "^scale: 16x16 casualties=4 .* mean_regret=-?$number layer_exact=[1-9][0-9]*" <<<"$output" ||
  fail "no regret or exact layer on 16x16: $output"
grep -Fq -- "scale: 16x16 casualties=16 patrols=5 skipped (generate: 5 patrols do not fit a 16x16 grid)" <<<"$output" ||
  fail "16x16 with 5 patrols not skipped: $output"
grep -Eq -- "^scale: casualties=4 mean decision ~ size\^-?$number \(least squares, sizes 16 to 20\)$" <<<"$output" ||
  fail "no growth line: $output"
[ "$(grep -c '^scale: ' <<<"$output")" -eq 5 ] || fail "expected 5 scale lines: $output"

for games in 0 2x; do
  output=$(CASEVAC_SCALE_GAMES=$games "$bench" scale 2>&1)
  status=$?
  [ "$status" -eq 2 ] && grep -Fq "CASEVAC_SCALE_GAMES: '$games' is not a positive integer" <<<"$output" ||
    fail "CASEVAC_SCALE_GAMES=$games -> exit $status: $output"
done

[ "$failures" -eq 0 ] && echo "bench scale tests passed"
exit $((failures > 0))
