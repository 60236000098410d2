#!/usr/bin/env bash
# Usage: slurm_test.sh CASEVAC_BINARY. Starts a single-node Slurm cluster on this machine
# (Debian's slurmctld, slurmd and munge; root needed), submits scripts/slurm/replicate.sbatch
# (a 3-shard array and the merge job depending on it), waits for the merge, and checks that
# the merged run equals a one-machine run unit for unit and has its report.
set -euo pipefail
casevac=$(realpath "$1")
repo=$(cd "$(dirname "$0")/../.." && pwd)
work=$(mktemp -d /tmp/casevac-slurm.XXXXXX)
chmod 755 "$work"
pids=()
cleanup() {
  scancel --quiet --user root 2>/dev/null || true
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
  sleep 1
  rm -rf "$work"
}
trap cleanup EXIT

host=$(hostname -s)
cpus=$(nproc)
mkdir -p "$work"/{state,spool,run}
export SLURM_CONF=$work/slurm.conf
cat >"$SLURM_CONF" <<CONF
ClusterName=casevac-test
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
SlurmctldPort=16817
SlurmdPort=16818
AuthType=auth/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
SchedulerType=sched/backfill
NodeName=$host CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF

# munge: the Debian package made a key; run the daemon with its own socket.
mkdir -p "$work/munge"
chown munge:munge "$work/munge"
runuser -u munge -- munged --socket="$work/munge/munge.socket" --pid-file="$work/munge/munged.pid" \
  --log-file="$work/munge/munged.log" --seed-file="$work/munge/munged.seed"
pids+=("$(cat "$work/munge/munged.pid")")
# Slurm's munge plugin reads the socket path from AuthInfo.
echo "AuthInfo=socket=$work/munge/munge.socket" >>"$SLURM_CONF"

slurmctld -f "$SLURM_CONF" -D >"$work/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -f "$SLURM_CONF" -D >"$work/slurmd.out" 2>&1 &
pids+=($!)
for _ in $(seq 60); do
  sinfo -h -o '%T' 2>/dev/null | grep -Eq '^idle' && break
  sleep 1
done
sinfo -h -o '%T' | grep -Eq '^idle' || { echo "FAIL: the node never became idle"; cat "$work"/slurm*.log; exit 1; }

args="--tables 1 --trials 3 --seed 11"
CASEVAC_REPO=$repo CASEVAC_BIN=$casevac CASEVAC_OUT=$work/run CASEVAC_SHARDS=3 CASEVAC_ARGS=$args \
  bash "$repo/scripts/slurm/replicate.sbatch"
for _ in $(seq 180); do
  [ -s "$work/run/merged/report.md" ] && break
  sleep 1
done
if [ ! -s "$work/run/merged/report.md" ]; then
  echo "FAIL: the merge job wrote no report"; squeue; cat "$work"/run/*.log "$work"/slurm*.log; exit 1
fi

# shellcheck disable=SC2086
"$casevac" replicate $args --out "$work/single" --quiet >/dev/null
source "$repo/tests/cli/lib.sh"
[ "$(units_without_time "$work/run/merged/units.jsonl")" = "$(units_without_time "$work/single/units.jsonl")" ] ||
  { echo "FAIL: the Slurm-merged units differ from a one-machine run"; exit 1; }
grep -q "merged from 3 shards" "$work/run/merged/report.md" || { echo "FAIL: report lacks the merge"; exit 1; }
echo "slurm test passed: 3 array tasks and the dependent merge equal one run"
