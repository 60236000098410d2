#!/usr/bin/env bash
#SBATCH --job-name=casevac-replicate
#SBATCH --cpus-per-task=2
#SBATCH --output=casevac-%x-%A_%a.log
#
# Runs `casevac replicate` as a Slurm job array, one shard per array task, then merges the
# shards into one directory and report in a job that depends on the whole array.
#
#   CASEVAC_OUT=/scratch/run CASEVAC_SHARDS=16 CASEVAC_ARGS="--tables all --seed 1" \
#     sbatch scripts/slurm/replicate.sbatch
#
# Submitted like this from the repository root, or run with bash, the script is the launcher: it submits itself as an array of
# CASEVAC_SHARDS tasks (each runs --shard K/N into $CASEVAC_OUT/shard-K with --jobs set to the
# task's CPUs) and a merge job (--dependency=afterok on the array) that writes $CASEVAC_OUT/merged
# with report.md and report.html. A failed or timed-out shard can be resubmitted alone: it resumes
# from its units.jsonl. Environment:
#   CASEVAC_OUT     output directory on a file system shared by the nodes (required)
#   CASEVAC_SHARDS  number of shards (default 8)
#   CASEVAC_ARGS    arguments for replicate (default "--tables all")
#   CASEVAC_BIN     the casevac binary (default: build/native-release/native/casevac beside this
#                   script's repository)
set -euo pipefail

if [ -n "${CASEVAC_REPO:-}" ]; then
  repo=$CASEVAC_REPO
elif [ -n "${SLURM_JOB_ID:-}" ]; then
  repo=$SLURM_SUBMIT_DIR  # sbatch runs a copy of this script: submit from the repository root
else
  repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
fi
bin=${CASEVAC_BIN:-$repo/build/native-release/native/casevac}
out=${CASEVAC_OUT:?set CASEVAC_OUT to a directory shared by the nodes}
shards=${CASEVAC_SHARDS:-8}
args=${CASEVAC_ARGS:---tables all}
mode=${CASEVAC_MODE:-launch}

case "$mode" in
  launch)
    [ -x "$bin" ] || { echo "casevac binary not found: $bin (build the native-release preset)" >&2; exit 2; }
    mkdir -p "$out"
    export CASEVAC_REPO=$repo CASEVAC_BIN=$bin CASEVAC_OUT=$out CASEVAC_SHARDS=$shards CASEVAC_ARGS=$args
    array=$(CASEVAC_MODE=shard sbatch --parsable --export=ALL --array="0-$((shards - 1))" \
              --output="$out/shard-%a.log" "$repo/scripts/slurm/replicate.sbatch")
    array=${array%%;*}
    merge=$(CASEVAC_MODE=merge sbatch --parsable --export=ALL --dependency="afterok:$array" \
              --cpus-per-task=1 --output="$out/merge.log" "$repo/scripts/slurm/replicate.sbatch")
    echo "submitted shards as job array $array and the merge as job ${merge%%;*}"
    ;;
  shard)
    k=${SLURM_ARRAY_TASK_ID:?the shard mode runs as an array task}
    # shellcheck disable=SC2086  # CASEVAC_ARGS is a list of arguments
    exec "$bin" replicate $args --shard "$k/$shards" --jobs "${SLURM_CPUS_PER_TASK:-1}" \
      --out "$out/shard-$k" --quiet
    ;;
  merge)
    dirs=()
    for ((k = 0; k < shards; ++k)); do dirs+=("$out/shard-$k"); done
    exec "$bin" merge --out "$out/merged" "${dirs[@]}"
    ;;
  *)
    echo "CASEVAC_MODE must be launch, shard or merge (got $mode)" >&2
    exit 2
    ;;
esac
