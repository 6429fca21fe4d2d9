#!/usr/bin/env bash
#SBATCH --job-name=mogras
#SBATCH --ntasks=2
#SBATCH --cpus-per-task=1
#SBATCH --time=02:00:00
#SBATCH --signal=B:USR1@120
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=mogras-%j.log
# A run that checkpoints before its time limit and requeues itself until it is done.
# SLURM sends SIGUSR1 to this script 120 s before the limit (--signal=B:USR1@120; make it
# longer than your longest scene); the script forwards it to mpirun, which forwards it to
# every rank: each finishes and commits its scene, and mogras exits with status 4. The job is
# then requeued (scontrol requeue) and its next start continues from the checkpoint. Any
# other failure ends the job with that status.
# usage: sbatch [-n TASKS] [-c CPUS] [-t LIMIT] jobs/requeue.sbatch [CONFIG.toml] [--set ...]
# MOGRAS and MPIRUN_FLAGS as for jobs/run.sbatch.
set -uo pipefail
cd "${SLURM_SUBMIT_DIR:-.}"
config=${1:-input/demo.toml}
shift || true
export OMP_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
echo "mogras job ${SLURM_JOB_ID:-?}: start $(date -u +%FT%TZ), restart count ${SLURM_RESTART_COUNT:-0}"
# shellcheck disable=SC2086
mpirun -n "${SLURM_NTASKS:-2}" ${MPIRUN_FLAGS:-} "${MOGRAS:-build/mogras}" run "$config" "$@" &
pid=$!
trap 'echo "mogras job ${SLURM_JOB_ID:-?}: SIGUSR1, stopping after the current scenes"; kill -USR1 "$pid"' USR1
# `wait` returns early when a trapped signal arrives: wait again until mpirun has ended.
status=0
while :; do
  wait "$pid"
  status=$?
  kill -0 "$pid" 2> /dev/null || break
done
echo "mogras job ${SLURM_JOB_ID:-?}: mogras ended with status $status"
if [ "$status" -eq 4 ] && [ -n "${SLURM_JOB_ID:-}" ]; then
  echo "mogras job $SLURM_JOB_ID: requeued to continue from the checkpoint"
  scontrol requeue "$SLURM_JOB_ID"
  exit 0
fi
exit "$status"
