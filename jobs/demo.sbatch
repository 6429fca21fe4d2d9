#!/usr/bin/env bash
#SBATCH --job-name=mogras
#SBATCH --ntasks=2
#SBATCH --cpus-per-task=1
#SBATCH --time=00:30:00
#SBATCH --output=output/mogras-%j.log
# usage: sbatch jobs/demo.sbatch [CONFIG.toml] [--set key=value ...]
set -euo pipefail
cd "${SLURM_SUBMIT_DIR:-.}"
config=${1:-input/demo.toml}
shift || true
export OMP_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
mpirun -n "${SLURM_NTASKS:-2}" build/mogras run "$config" "$@"
