#!/usr/bin/env bash
# Usage: slurm_test.sh CASEVAC_BINARY. Starts a private single-node Slurm cluster on this machine
# (Debian's slurmctld, slurmd and munge, which scripts/setup.sh installs; root needed), submits
# scripts/slurm/replicate.sbatch (a 3-shard job array and the merge job depending on it), waits
# for them, and checks that the 3 array tasks and the merge completed, the merge started after
# the array ended, the merged units equal a one-machine run unit for unit (times aside) and the
# merged report says so. Everything lives in one scratch directory: its own munge key and socket,
# its own slurm.conf (free ports found at start, the node at 127.0.0.1 whatever the hostname),
# state and logs; the system's /etc/munge and /etc/slurm are not used. Every daemon it started
# (munged, slurmctld, slurmd) and every process of its jobs (slurmstepd, casevac) is stopped on
# exit, passed or failed, also on SIGINT/SIGTERM, and the logs are printed when it fails. Every
# wait is bounded: the node must be idle within 60 s and the jobs done within 180 s.
set -euo pipefail
if [ $# -ne 1 ]; then echo "usage: slurm_test.sh CASEVAC_BINARY" >&2; exit 2; fi
[ -x "$1" ] || { echo "FAIL: no executable casevac at '$1'" >&2; exit 2; }
casevac=$(realpath "$1")
repo=$(cd "$(dirname "$0")/../.." && pwd)
source "$repo/tests/cli/units.sh"  # units_without_time

[ "$(id -u)" -eq 0 ] || { echo "FAIL: the Slurm test starts slurmd and munged and needs root" >&2; exit 2; }
for tool in munged mungekey slurmctld slurmd sbatch squeue sinfo scontrol scancel runuser python3 timeout; do
  command -v "$tool" >/dev/null ||
    { echo "FAIL: '$tool' not found (scripts/setup.sh installs slurmctld, slurmd, slurm-client and munge)" >&2; exit 2; }
done
id munge >/dev/null 2>&1 || { echo "FAIL: no user 'munge' (the munge package creates it)" >&2; exit 2; }

work=$(mktemp -d /tmp/casevac-slurm.XXXXXX)
chmod 755 "$work"
# Every process this test starts inherits this variable, the jobs too (sbatch --export=ALL), and
# the cleanup finds whatever is left by it and touches nothing else. slurmstepd, which slurmd
# starts with an empty environment, is found by its working directory, slurmd's: $work.
export CASEVAC_SLURM_TEST=$work
export SLURM_CONF=$work/slurm.conf
cd "$work"
daemons=()  # "name pid" of the daemons started, in start order
ctld_pid=

# ours: the processes of this test still running, other than this shell and the subshell running
# ours.
ours() {
  local proc pid comm
  for proc in /proc/[0-9]*; do
    pid=${proc#/proc/}
    if [ "$pid" = $$ ] || [ "$pid" = "$BASHPID" ]; then continue; fi
    if grep -qzxF "CASEVAC_SLURM_TEST=$work" "$proc/environ" 2>/dev/null; then
      echo "$pid"
    elif read -r comm 2>/dev/null <"$proc/comm" && [ "$comm" = slurmstepd ]; then
      case "$(readlink "$proc/cwd")/" in "$work"/*) echo "$pid" ;; esac
    fi
  done
  return 0
}
# stop_pids SIGNAL PID...: sends SIGNAL, waits up to 10 s for them to exit, then SIGKILL.
stop_pids() {
  local signal=$1 pid alive
  shift
  [ $# -gt 0 ] || return 0
  kill "-$signal" "$@" 2>/dev/null
  for _ in $(seq 50); do
    alive=0
    for pid in "$@"; do kill -0 "$pid" 2>/dev/null && alive=1; done
    [ "$alive" = 0 ] && return 0
    sleep 0.2
  done
  kill -KILL "$@" 2>/dev/null
  return 0
}
print_logs() {
  local log
  if [ -n "$ctld_pid" ] && kill -0 "$ctld_pid" 2>/dev/null; then
    echo "--- squeue"
    timeout 10 squeue 2>&1
  fi
  for log in "$work"/slurmctld.log "$work"/slurmd.log "$work"/munge/munged.log "$work"/run/*.log; do
    [ -f "$log" ] || continue
    echo "--- $log (last 40 lines)"
    tail -n 40 "$log"
  done
}
cleanup() {
  local status=$? entry pid left
  set +e
  trap - ERR
  trap '' INT TERM  # every step below is bounded; a second ^C must not leave daemons behind
  [ "$status" -eq 0 ] || print_logs
  if [ -n "$ctld_pid" ] && kill -0 "$ctld_pid" 2>/dev/null; then
    timeout 10 scancel --quiet --user "$(id -un)" 2>/dev/null
    for _ in $(seq 20); do
      [ -z "$(timeout 5 squeue -h -o %i 2>/dev/null)" ] && break
      sleep 0.5
    done
  fi
  # The daemons, newest first (munged last: the Slurm daemons talk through it while stopping).
  for ((i = ${#daemons[@]} - 1; i >= 0; --i)); do
    entry=${daemons[i]}
    stop_pids TERM "${entry#* }"
  done
  # Whatever is left: slurmstepd processes and their jobs, which slurmd does not wait for.
  # shellcheck disable=SC2046
  stop_pids KILL $(ours)
  left=$(ours)
  if [ -n "$left" ]; then
    echo "FAIL: processes of the Slurm test still running:"
    for pid in $left; do echo "  $pid $(tr '\0' ' ' </proc/"$pid"/cmdline 2>/dev/null)"; done
    [ "$status" -ne 0 ] || status=1
  fi
  rm -rf "$work"
  exit "$status"
}
trap cleanup EXIT
trap 'echo "FAIL: line $LINENO: exit $?: $BASH_COMMAND"' ERR  # a command failing under set -e
trap 'echo "slurm test: interrupted" >&2; exit 130' INT
trap 'echo "slurm test: terminated" >&2; exit 143' TERM

# fail MESSAGE: the test failed; the cleanup prints the logs and stops everything.
fail() { echo "FAIL: $*"; exit 1; }
# alive: every daemon is still running.
alive() {
  local entry
  for entry in "${daemons[@]}"; do
    kill -0 "${entry#* }" 2>/dev/null || fail "${entry% *} exited (see its log below)"
  done
}

# Two free TCP ports for slurmctld and slurmd, from 16817 on (bound without SO_REUSEADDR, so a
# port in TIME_WAIT counts as taken too).
read -r ctld_port slurmd_port < <(python3 - <<'PY'
import socket
free = []
for port in range(16817, 17817):
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        try:
            s.bind(("0.0.0.0", port))
        except OSError:
            continue
    free.append(port)
    if len(free) == 2:
        break
print(*free)
PY
) || true
[ -n "${slurmd_port:-}" ] || fail "no two free TCP ports in 16817-17816 for slurmctld and slurmd"

# slurmctld accepts only a SlurmctldHost equal to this machine's (short) hostname, whatever it is;
# both daemons are reached at 127.0.0.1, so the name need not resolve. The node has a fixed name
# (slurmd -N) and at least the 2 CPUs replicate.sbatch asks for per task; config_overrides keeps
# the node up when the machine has fewer.
host=$(uname -n)
host=${host%%.*}
[ -n "$host" ] || fail "this machine has no hostname"
node="casevac-node"
cpus=$(nproc)
[ "$cpus" -ge 2 ] || cpus=2
mkdir -p "$work"/{state,spool,run,munge}
cat >"$SLURM_CONF" <<CONF
ClusterName=casevac-test
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
AuthType=auth/munge
AuthInfo=socket=$work/munge/munge.socket
CredType=cred/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
SchedulerType=sched/backfill
DependencyParameters=kill_invalid_depend
SlurmdParameters=config_overrides
NodeName=$node NodeHostname=$host NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=$node Default=YES MaxTime=INFINITE State=UP
CONF

# munge with its own key, socket, pid, seed and log files, run as the munge user.
# munged wants its socket's directory searchable by all and writable by no one else.
chown munge:munge "$work/munge"
chmod 755 "$work/munge"
runuser -u munge -- mungekey --create --keyfile="$work/munge/munge.key"
runuser -u munge -- munged --socket="$work/munge/munge.socket" --key-file="$work/munge/munge.key" \
  --pid-file="$work/munge/munged.pid" --log-file="$work/munge/munged.log" \
  --seed-file="$work/munge/munged.seed" --origin=127.0.0.1
daemons+=("munged $(cat "$work/munge/munged.pid")")

begin=$SECONDS
# In the foreground (-D) the daemons log to stderr: $work/slurmctld.log and $work/slurmd.log.
slurmctld -D -f "$SLURM_CONF" >"$work/slurmctld.log" 2>&1 &
ctld_pid=$!
daemons+=("slurmctld $ctld_pid")
slurmd -D -N "$node" -f "$SLURM_CONF" >"$work/slurmd.log" 2>&1 &
daemons+=("slurmd $!")
until timeout 10 sinfo -h -n "$node" -o %T 2>/dev/null | grep -q '^idle'; do
  alive
  [ $((SECONDS - begin)) -lt 60 ] || fail "the node never became idle in 60 s"
  sleep 1
done
echo "slurm test: node $node idle after $((SECONDS - begin)) s (slurmctld port $ctld_port, slurmd port $slurmd_port)"

begin=$SECONDS
args="--tables 1 --trials 3 --seed 11"
submitted=$(CASEVAC_REPO=$repo CASEVAC_BIN=$casevac CASEVAC_OUT=$work/run CASEVAC_SHARDS=3 \
  CASEVAC_ARGS=$args bash "$repo/scripts/slurm/replicate.sbatch")
echo "slurm test: $submitted"
[[ $submitted =~ job\ array\ ([0-9]+)\ and\ the\ merge\ as\ job\ ([0-9]+) ]] ||
  fail "unexpected output of the launcher: $submitted"
array=${BASH_REMATCH[1]}
merge=${BASH_REMATCH[2]}
while :; do
  alive
  queued=$(timeout 10 squeue -h -o %i) || fail "squeue failed"
  [ -n "$queued" ] || break
  [ $((SECONDS - begin)) -lt 180 ] || fail "the jobs were not done in 180 s"
  sleep 1
done
echo "slurm test: jobs done after $((SECONDS - begin)) s"

# field LINE NAME: the value of NAME=... in a line of `scontrol -o show job`.
field() { sed -n "s/.* $2=\([^ ]*\).*/\1/p" <<<" $1"; }
mapfile -t tasks < <(timeout 10 scontrol -o show job "$array")
[ ${#tasks[@]} -eq 3 ] || fail "the job array $array has ${#tasks[@]} tasks, not 3"
merge_line=$(timeout 10 scontrol -o show job "$merge")
merge_start=$(field "$merge_line" StartTime)
for line in "${tasks[@]}" "$merge_line"; do
  id=$(field "$line" JobId)
  task=$(field "$line" ArrayTaskId)
  [ -z "$task" ] || id=${array}_$task
  if [ "$(field "$line" JobState)" != COMPLETED ] || [ "$(field "$line" ExitCode)" != 0:0 ]; then
    fail "job $id: state $(field "$line" JobState), exit code $(field "$line" ExitCode)"
  fi
  [ "$line" = "$merge_line" ] || [[ ! $(field "$line" EndTime) > $merge_start ]] ||
    fail "the merge started at $merge_start, before task $id ended at $(field "$line" EndTime)"
done

# shellcheck disable=SC2086  # args is a list of arguments
"$casevac" replicate $args --out "$work/single" --quiet >/dev/null
merged_units=$(units_without_time "$work/run/merged/units.jsonl")
single_units=$(units_without_time "$work/single/units.jsonl")
[ -n "$single_units" ] || fail "the one-machine run wrote no units"
[ "$merged_units" = "$single_units" ] || fail "the Slurm-merged units differ from a one-machine run"
grep -q "merged from 3 shards" "$work/run/merged/report.md" || fail "the merged report.md lacks 'merged from 3 shards'"
[ -s "$work/run/merged/report.html" ] || fail "the merge wrote no report.html"
echo "slurm test passed: 3 array tasks and the dependent merge equal one run ($(wc -l <<<"$single_units") units)"
