#!/bin/bash
# Submits a sweep as an N-task SLURM job array and the merge that runs once every task is done:
#   tools/slurm/submit.sh N CONFIG OUT [TRIALS_PER_CELL] [-- SBATCH_OPTION...]
# Options after -- go to both sbatch calls (e.g. --partition=short, --account=lab). Prints the
# two job ids: "array JOB merge JOB".
set -euo pipefail
usage="usage: tools/slurm/submit.sh N CONFIG OUT [TRIALS_PER_CELL] [-- SBATCH_OPTION...]"
n=${1:?$usage}
config=${2:?$usage}
out=${3:?$usage}
shift 3
trials=""
if [ $# -gt 0 ] && [ "$1" != "--" ]; then
  trials=$1
  shift
fi
[ $# -gt 0 ] && [ "$1" = "--" ] && shift
here=$(dirname "$0")
mkdir -p "$out"
array=$(sbatch --parsable --array=1-"$n" "$@" "$here/sweep.sbatch" "$config" "$out" $trials)
array=${array%%;*}  # "id;cluster" on federated clusters
merge=$(sbatch --parsable --dependency=afterok:"$array" "$@" "$here/merge.sbatch" "$out")
echo "array ${array} merge ${merge%%;*}"
