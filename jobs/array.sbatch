#!/usr/bin/env bash
#SBATCH --job-name=mogras-shard
#SBATCH --ntasks=2
#SBATCH --cpus-per-task=1
#SBATCH --time=02:00:00
#SBATCH --output=mogras-%A_%a.log
# One shard of a job array: array task I computes shard I of N of the configuration's scenes
# (mogras run --shard I/N) and writes `<run.output>.shard-I-of-N`; jobs/merge.sbatch then
# writes the dataset of a single run from the N shard files (docs/cluster.md, "Job arrays").
# usage: sbatch --array=0-(N-1) [-n TASKS] [-c CPUS] jobs/array.sbatch N [CONFIG.toml] [--set ...]
# N is given explicitly so that a failed task can be submitted again alone
# (`sbatch --array=I jobs/array.sbatch N ...`): it continues from its own checkpoint.
# MOGRAS and MPIRUN_FLAGS as for jobs/run.sbatch.
set -euo pipefail
cd "${SLURM_SUBMIT_DIR:-.}"
shards=${1:?usage: sbatch --array=0-N-1 jobs/array.sbatch N [CONFIG.toml] [--set key=value ...]}
shift
config=${1:-input/demo.toml}
shift || true
index=${SLURM_ARRAY_TASK_ID:?not an array job: submit with sbatch --array=0-$((shards - 1))}
export OMP_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
echo "mogras array job ${SLURM_ARRAY_JOB_ID:-?}: shard $index/$shards on $(hostname)"
# shellcheck disable=SC2086
exec mpirun -n "${SLURM_NTASKS:-2}" ${MPIRUN_FLAGS:-} "${MOGRAS:-build/mogras}" run "$config" \
  --shard "$index/$shards" "$@"
