#!/bin/bash
# End-to-end test of tools/slurm on a private one-node SLURM cluster: its own munge (socket, key)
# and slurmctld / slurmd on non-default ports, from a private slurm.conf. Submits the shipped
# array (4 shards of a small sweep) and merge exactly as the README does, then checks that the
# merged trials.csv and summary.json are byte-identical to an unsharded run's; then again with
# one task requeued (scontrol requeue) while it runs. Stops the daemons it started, by pid,
# whatever happens. Fails (does not skip) where the SLURM packages are missing.
# Usage: slurm_cluster.sh WABENCH SOURCE_DIR WORKDIR
set -uo pipefail
wabench=$(realpath "$1")
src=$(realpath "$2")
work=$3
for tool in munged slurmctld slurmd sbatch squeue scontrol sinfo; do
  command -v "$tool" > /dev/null || {
    echo "FAIL: $tool not found; install the cluster packages with .ci/install-cluster"
    exit 1
  }
done
# daemons a previous run left (killed before its cleanup ran) go first, by their pid files (if
# the pid still belongs to that daemon)
for daemon in slurmd slurmctld munge/munged; do
  pidfile=$work/$daemon.pid
  [ -f "$pidfile" ] || continue
  pid=$(cat "$pidfile")
  [ "$(ps -p "$pid" -o comm= 2> /dev/null)" = "$(basename "$daemon")" ] && kill -KILL "$pid"
done
rm -rf "$work" && mkdir -p "$work" && work=$(realpath "$work") || exit 1
cd "$work" || exit 1
mkdir -p state spool munge && chmod 700 munge

cleanup() {
  for pidfile in slurmd.pid slurmctld.pid munge/munged.pid; do
    [ -f "$work/$pidfile" ] && kill "$(cat "$work/$pidfile")" 2> /dev/null
  done
  sleep 1
  for pidfile in slurmd.pid slurmctld.pid munge/munged.pid; do
    [ -f "$work/$pidfile" ] && kill -KILL "$(cat "$work/$pidfile")" 2> /dev/null
  done
  return 0
}
trap cleanup EXIT
trap 'exit 1' INT TERM  # the EXIT trap still runs
fail() {
  echo "FAIL: $*"
  for log in slurmctld.log slurmd.log; do
    [ -f "$work/$log" ] && { echo "--- $log (tail)"; tail -20 "$work/$log"; }
  done
  exit 1
}

# munge: own key and socket
dd if=/dev/urandom of=munge/munge.key bs=1024 count=1 2> /dev/null && chmod 400 munge/munge.key
munged --force --socket="$work/munge/munge.sock" --key-file="$work/munge/munge.key" \
  --pid-file="$work/munge/munged.pid" --log-file="$work/munge/munged.log" \
  --seed-file="$work/munge/munged.seed" || fail "munged did not start"

node=$(hostname -s)  # slurmd finds its node by this name; they talk over loopback
port=$((17000 + RANDOM % 2000))
cat > slurm.conf <<CONF
ClusterName=wabenchtest
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$work/munge/munge.sock
CredType=cred/munge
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
SchedulerType=sched/backfill
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
MinJobAge=600
NodeName=$node NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=$node Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$work/slurm.conf
slurmctld || fail "slurmctld did not start"
slurmd || fail "slurmd did not start"
for _ in $(seq 1 100); do
  [ "$(sinfo -h -o %t 2> /dev/null)" = idle ] && break
  sleep 0.2
done
[ "$(sinfo -h -o %t)" = idle ] || fail "the node is not idle: $(sinfo -h -o %t)"
echo "cluster up: node $node idle, ports $port/$((port + 1))"

# job_state JOB: the distinct states of its tasks (COMPLETED, FAILED, ...)
job_state() { scontrol show job "$1" 2> /dev/null | grep -o 'JobState=[A-Z_]*' | sort -u | cut -d= -f2 | tr '\n' ' '; }
# Bounds: the two rounds took 7 s and 21 s on this project's 2-core machine; 60 s and 120 s leave
# room for a loaded CI host.
wait_jobs() {  # wait_jobs SECONDS JOB...: until no job of theirs is pending or running
  local bound=$1 start=$SECONDS
  shift
  while [ -n "$(squeue -h -j "$(IFS=,; echo "$*")" 2> /dev/null)" ]; do
    [ $((SECONDS - start)) -lt "$bound" ] || fail "jobs $* still queued after $bound s: $(squeue)"
    sleep 0.2
  done
  echo "jobs $* done in $((SECONDS - start)) s"
}

# Submitted from the work folder (the jobs' logs land there), with absolute paths.
export WABENCH=$wabench
config=$src/sweeps/quick.json
submit=$src/tools/slurm/submit.sh

# 1. the array and the merge, as the README's SLURM section submits them
"$wabench" sweep "$config" --trials 5 --quiet --out "$work/ref5" > /dev/null || fail "reference run"
read -r _ array _ merge < <("$submit" 4 "$config" "$work/run" 5 -- --cpus-per-task=1)
[ -n "$merge" ] || fail "submit.sh printed no job ids"
wait_jobs 60 "$array" "$merge"
[ "$(job_state "$merge")" = "COMPLETED " ] || fail "merge job: $(job_state "$merge"); array: $(job_state "$array")"
cmp "$work/ref5/trials.csv" "$work/run/merged/trials.csv" || fail "merged trials.csv differs"
cmp "$work/ref5/summary.json" "$work/run/merged/summary.json" || fail "merged summary.json differs"
echo "4 shards merged: trials.csv and summary.json identical to the unsharded run"

# 2. one task requeued while it runs: it resumes its folder, the merge is identical again
"$wabench" sweep "$config" --trials 60 --quiet --out "$work/ref60" > /dev/null || fail "reference run"
read -r _ array _ merge < <("$submit" 4 "$config" "$work/requeue" 60)
requeued=""
for _ in $(seq 1 600); do  # a running task with rows on disk (60 s bound)
  task=$(squeue -h -t R -j "$array" -o %i | head -1)
  if [ -n "$task" ]; then
    k=${task#*_}
    if [ "$(cat "$work/requeue/shard$k/trials.csv" 2> /dev/null | wc -l)" -ge 3 ]; then
      scontrol requeue "$task" || fail "scontrol requeue $task"
      requeued=$task
      break
    fi
  fi
  sleep 0.1
done
[ -n "$requeued" ] || fail "no task was running with rows on disk to requeue"
echo "requeued $requeued"
# SLURM holds a requeued job back (begin time about 2.5 minutes on); let it start again now
for _ in $(seq 1 100); do
  [ "$(squeue -h -j "$requeued" -o %T)" = PENDING ] && break
  sleep 0.1
done
scontrol update JobId="$requeued" StartTime=now || fail "scontrol update $requeued StartTime=now"
wait_jobs 120 "$array" "$merge"
[ "$(job_state "$merge")" = "COMPLETED " ] || fail "merge job after the requeue: $(job_state "$merge")"
log="$work/wabench-sweep-${array}_${requeued#*_}.out"
grep -q "stopped by SIGTERM" "$log" || fail "the requeued task did not report SIGTERM: $(cat "$log")"
grep -q -- "--resume" "$log" || fail "the requeued task did not resume"
cmp "$work/ref60/trials.csv" "$work/requeue/merged/trials.csv" || fail "merged trials.csv differs after the requeue"
cmp "$work/ref60/summary.json" "$work/requeue/merged/summary.json" || fail "merged summary.json differs after the requeue"
echo "requeued task resumed: trials.csv and summary.json identical to the unsharded run"
