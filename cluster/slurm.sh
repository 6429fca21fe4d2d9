#!/usr/bin/env bash
# A single-node SLURM cluster on this machine for tests (docs/cluster.md): munged, slurmctld and
# slurmd on localhost, every file (configuration, key, state, spool, logs, sockets) in one
# folder; nothing system-wide is changed. Needs root (slurmd runs jobs as their users) and the
# packages slurm-wlm and munge (cluster/packages.txt).
#
#   eval "$(bash cluster/slurm.sh start DIR)"   # prints `export SLURM_CONF=DIR/slurm.conf ...`
#   sbatch --wait jobs/run.sbatch ...
#   bash cluster/slurm.sh stop DIR
#
# start waits until the node is idle (at most 60 s) and fails with the daemons' logs if not.
set -euo pipefail
cmd=${1:?usage: slurm.sh start|stop DIR} dir=${2:?usage: slurm.sh start|stop DIR}

stop() {
  for d in slurmd slurmctld munged; do
    [ -f "$dir/$d.pid" ] && kill "$(cat "$dir/$d.pid")" 2> /dev/null || true
  done
  for _ in $(seq 50); do
    alive=0
    for d in slurmd slurmctld munged; do
      [ -f "$dir/$d.pid" ] && kill -0 "$(cat "$dir/$d.pid")" 2> /dev/null && alive=1
    done
    [ "$alive" -eq 0 ] && break
    sleep 0.1
  done
  for d in slurmd slurmctld munged; do
    [ -f "$dir/$d.pid" ] && kill -9 "$(cat "$dir/$d.pid")" 2> /dev/null || true
  done
  return 0
}

case "$cmd" in
stop)
  stop
  exit 0
  ;;
start) ;;
*)
  echo "slurm.sh: unknown command $cmd (start or stop)" >&2
  exit 2
  ;;
esac

for b in munged slurmctld slurmd sbatch; do
  command -v "$b" > /dev/null || { echo "slurm.sh: $b not found (apt-get install slurm-wlm munge)" >&2; exit 1; }
done
[ "$(id -u)" -eq 0 ] || { echo "slurm.sh: needs root" >&2; exit 1; }
mkdir -p "$dir"/{state,spool,munge}
dir=$(cd "$dir" && pwd)
chmod 700 "$dir/munge"
# munge: a fresh key, its own socket.
dd if=/dev/urandom of="$dir/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$dir/munge/munge.key"
munged --key-file="$dir/munge/munge.key" --socket="$dir/munge/munge.socket" \
  --pid-file="$dir/munged.pid" --log-file="$dir/munged.log" --seed-file="$dir/munge/seed" \
  --force
cpus=$(nproc)
mem=$(awk '/MemTotal/ {print int($2 / 1024 * 0.8)}' /proc/meminfo)
host=$(hostname -s)
cat > "$dir/slurm.conf" <<CONF
ClusterName=mogras-test
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=16817
SlurmdPort=16818
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$dir/munge/munge.socket
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
JobRequeue=1
KillWait=30
MinJobAge=10
InactiveLimit=0
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP OverSubscribe=NO
CONF
export SLURM_CONF=$dir/slurm.conf
slurmctld -i -f "$SLURM_CONF"
slurmd -f "$SLURM_CONF"
for _ in $(seq 600); do
  state=$(sinfo -h -N -o %T 2> /dev/null | head -n 1 || true)
  [ "$state" = idle ] && break
  sleep 0.1
done
if [ "${state:-}" != idle ]; then
  echo "slurm.sh: the node did not become idle (state '${state:-none}'):" >&2
  tail -n 20 "$dir/slurmctld.log" "$dir/slurmd.log" "$dir/munged.log" >&2 || true
  stop
  exit 1
fi
echo "export SLURM_CONF=$dir/slurm.conf"
