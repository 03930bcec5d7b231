#!/bin/bash
# One shard of a wabench sweep as a task of a SLURM job array (--array=1-N): shard K/N with K
# the task id and N taken from SLURM_ARRAY_TASK_COUNT, into OUT/shardK. Requeue-safe: a
# requeued task resumes its folder (wabench stops on SLURM's SIGTERM between trials, its rows
# written). Submit it with tools/slurm/submit.sh, or:
#   sbatch --array=1-N tools/slurm/sweep.sbatch CONFIG OUT [TRIALS_PER_CELL]
# WABENCH: the wabench binary (default build/bin/wabench, relative to the submit directory).
#SBATCH --job-name=wabench-sweep
#SBATCH --cpus-per-task=2
#SBATCH --time=01:00:00
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=wabench-sweep-%A_%a.out
set -euo pipefail
usage="usage: sbatch --array=1-N tools/slurm/sweep.sbatch CONFIG OUT [TRIALS_PER_CELL]"
config=${1:?$usage}
out=${2:?$usage}
trials=${3:-}
wabench=${WABENCH:-build/bin/wabench}
k=${SLURM_ARRAY_TASK_ID:?not an array task: $usage}
n=${SLURM_ARRAY_TASK_COUNT:?not an array task: $usage}
if [ "$k" -lt 1 ] || [ "$k" -gt "$n" ]; then
  echo "array task id $k is not in 1..$n: submit with --array=1-$n" >&2
  exit 2
fi
args=(sweep "$config" --shard "$k/$n" --threads "${SLURM_CPUS_PER_TASK:-1}" --quiet
      --out "$out/shard$k")
[ -n "$trials" ] && args+=(--trials "$trials")
[ -d "$out/shard$k" ] && args+=(--resume)  # requeued, or submitted again
echo "task $k/$n on $(hostname): $wabench ${args[*]}"
exec "$wabench" "${args[@]}"
