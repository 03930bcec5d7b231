#!/bin/bash
# Merges the shard folders OUT/shard* of a finished job array into OUT/merged (identical to an
# unsharded run's folder) and prints its summary. Submitted by tools/slurm/submit.sh after the
# array (--dependency=afterok), or: sbatch tools/slurm/merge.sbatch OUT
#SBATCH --job-name=wabench-merge
#SBATCH --cpus-per-task=1
#SBATCH --time=00:15:00
#SBATCH --output=wabench-merge-%j.out
set -euo pipefail
out=${1:?usage: sbatch tools/slurm/merge.sbatch OUT}
wabench=${WABENCH:-build/bin/wabench}
rm -rf "$out/merged"  # a merge run again starts over
exec "$wabench" merge --out "$out/merged" "$out"/shard*
