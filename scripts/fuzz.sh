#!/usr/bin/env bash
# Usage: scripts/fuzz.sh TARGET SECONDS      fuzz for SECONDS (each target, for all)
#        scripts/fuzz.sh TARGET --runs N     N inputs from random seed 1: the same inputs every time
# (TARGET: scenario, network, units, manifest, share, or all)
# Builds the libFuzzer targets (preset native-debug: clang-14 -O1, AddressSanitizer +
# UndefinedBehaviorSanitizer) and runs TARGET on its corpus in build/fuzz/corpus/TARGET, seeded
# from tests/fuzz/corpus/TARGET and the assets. Prints the executions run; exits 1 on a crash,
# leak or timeout (libFuzzer writes the input that did it to build/fuzz/artifacts/).
# CASEVAC_FUZZ_BUILT=1 skips the build: the native-debug ctest entries fuzz.TARGET set it, since
# their build is the one under test.
set -euo pipefail
cd "$(dirname "$0")/.."
targets=(scenario network units manifest share)
usage() {
  echo "usage: scripts/fuzz.sh TARGET SECONDS | scripts/fuzz.sh TARGET --runs N (TARGET: ${targets[*]} or all)" >&2
  exit 2
}
positive() { [[ "$1" =~ ^[0-9]+$ ]] && [ "$1" -ge 1 ]; }
if [ $# -eq 2 ] && positive "$2"; then
  budget=(-max_total_time="$2") budget_text="in $2 s"
elif [ $# -eq 3 ] && [ "$2" = --runs ] && positive "$3"; then
  budget=(-runs="$3" -seed=1) budget_text="(seed 1)"
else
  usage
fi
case " ${targets[*]} all " in
  *" $1 "*) ;;
  *) echo "fuzz.sh: unknown target '$1' (known: ${targets[*]}, all)" >&2; exit 2 ;;
esac
[ "$1" = all ] || targets=("$1")

if [ "${CASEVAC_FUZZ_BUILT:-0}" != 1 ] &&
   ! output=$( (cmake --preset native-debug && cmake --build --preset native-debug --target fuzzers) 2>&1); then
  tail -30 <<<"$output" >&2
  echo "fuzz.sh: the fuzz build failed" >&2
  exit 1
fi

# The seeds: the committed ones, and the files of the same kind in assets/ and the tests.
seed() {
  local target=$1 dir=$2
  mkdir -p "$dir"
  cp tests/fuzz/corpus/"$target"/* "$dir"/ 2>/dev/null || true
  case "$target" in
    scenario) cp assets/scenarios/*.json "$dir"/ ;;
    units) cp tests/cli/golden/units.jsonl "$dir"/golden-units.jsonl ;;
    manifest) cp tests/cli/golden/manifest.json "$dir"/golden-manifest.json
              cp assets/runs/table6-reference/manifest.json "$dir"/table6-manifest.json ;;
  esac
}

mkdir -p build/fuzz/artifacts
status=0
for target in "${targets[@]}"; do
  corpus=build/fuzz/corpus/$target
  seed "$target" "$corpus"
  log=build/fuzz/$target.log
  if build/native-debug/tests/fuzz/fuzz_"$target" "${budget[@]}" -timeout=10 -rss_limit_mb=2048 \
       -max_len=65536 -print_final_stats=1 -artifact_prefix=build/fuzz/artifacts/"$target"- \
       "$corpus" >"$log" 2>&1; then
    runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
    echo "fuzz $target: $runs executions $budget_text, no crash (corpus $(ls "$corpus" | wc -l) inputs)"
  else
    echo "fuzz $target: FAILED (log: $log)"
    grep -E "ERROR|runtime error|Assertion|SUMMARY|artifact" "$log" | head -20 || true
    status=1
  fi
done
exit $status
