#!/usr/bin/env bash
#SBATCH --job-name=mogras-merge
#SBATCH --ntasks=2
#SBATCH --cpus-per-task=1
#SBATCH --time=01:00:00
#SBATCH --output=mogras-merge-%j.log
# The merge after a job array of jobs/array.sbatch: writes OUTPUT (the configuration's
# run.output) from the N shard files OUTPUT.shard-I-of-N, the dataset a single run writes.
# Submit it with a dependency on the array, so it starts once every shard has succeeded:
#   array=$(sbatch --parsable --array=0-3 jobs/array.sbatch 4 my.toml)
#   sbatch --dependency=afterok:$array jobs/merge.sbatch out/run.h5 4
# usage: sbatch [-n TASKS] jobs/merge.sbatch OUTPUT N [--set key=value ...]
# MOGRAS and MPIRUN_FLAGS as for jobs/run.sbatch.
set -euo pipefail
cd "${SLURM_SUBMIT_DIR:-.}"
output=${1:?usage: sbatch jobs/merge.sbatch OUTPUT N [--set key=value ...]}
shards=${2:?usage: sbatch jobs/merge.sbatch OUTPUT N [--set key=value ...]}
shift 2
files=()
for ((i = 0; i < shards; ++i)); do files+=("$output.shard-$i-of-$shards"); done
export OMP_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
# shellcheck disable=SC2086
exec mpirun -n "${SLURM_NTASKS:-2}" ${MPIRUN_FLAGS:-} "${MOGRAS:-build/mogras}" merge "$output" \
  "${files[@]}" "$@"
