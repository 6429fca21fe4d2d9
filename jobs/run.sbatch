#!/usr/bin/env bash
#SBATCH --job-name=mogras
#SBATCH --ntasks=2
#SBATCH --cpus-per-task=1
#SBATCH --time=02:00:00
#SBATCH --output=mogras-%j.log
# One run of mogras in an allocation: SLURM_NTASKS ranks x SLURM_CPUS_PER_TASK threads.
# usage: sbatch [-n TASKS] [-c CPUS] jobs/run.sbatch [CONFIG.toml] [--set key=value ...]
# MOGRAS (default: build/mogras in the submit folder) and MPIRUN_FLAGS (extra mpirun flags,
# e.g. --allow-run-as-root) may be set in the environment. An interrupted run (time limit,
# scancel) keeps its checkpoint: submitting the same job again continues it (docs/checkpoint.md).
set -euo pipefail
cd "${SLURM_SUBMIT_DIR:-.}"
config=${1:-input/demo.toml}
shift || true
export OMP_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
# shellcheck disable=SC2086
exec mpirun -n "${SLURM_NTASKS:-2}" ${MPIRUN_FLAGS:-} "${MOGRAS:-build/mogras}" run "$config" "$@"
