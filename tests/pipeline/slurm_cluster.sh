#!/usr/bin/env bash
# A one-node Slurm cluster of its own for a test, in a folder of the test's:
#   slurm_cluster.sh start DIR   start munged, slurmctld and slurmd; wait until the node is idle
#   slurm_cluster.sh stop DIR    stop every daemon start started, by the PIDs it recorded
# Clients use it with SLURM_CONF=DIR/slurm.conf. Everything (configuration, state, spool,
# logs, munge's socket) lives in DIR; nothing outside it is touched, so a machine's own
# Slurm or munge, if any, is not disturbed. Needs root (slurmd runs jobs as their users).
set -euo pipefail
what=${1:?start or stop}
dir=$(realpath -m "${2:?folder}")

stop() {
  local status=0
  for daemon in slurmd slurmctld munged; do
    local pidfile="$dir/run/$daemon.pid"
    [[ -s $pidfile ]] || continue
    local pid
    pid=$(cat "$pidfile")
    if kill -0 "$pid" 2>/dev/null; then
      kill "$pid" 2>/dev/null || true
      for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
      if kill -0 "$pid" 2>/dev/null; then kill -9 "$pid" 2>/dev/null || status=1; fi
    fi
    rm -f "$pidfile"
  done
  return $status
}

if [[ $what == stop ]]; then
  stop
  exit
fi
[[ $what == start ]] || { echo "usage: slurm_cluster.sh start|stop DIR" >&2; exit 2; }
[[ $(id -u) -eq 0 ]] || { echo "slurm_cluster: needs root" >&2; exit 3; }
for tool in munged slurmctld slurmd sinfo; do
  command -v "$tool" >/dev/null || { echo "slurm_cluster: $tool is not installed" >&2; exit 3; }
done
mkdir -p "$dir"/{run,state,spool,log}
install -d -o munge -g munge -m 0755 "$dir/munge"
if ! runuser -u munge -- test -x "$dir/munge"; then
  echo "slurm_cluster: the munge user cannot reach $dir (every folder above it must be searchable by others)" >&2
  exit 3
fi
host=$(hostname -s)
cpus=$(nproc)
cat > "$dir/slurm.conf" <<CONF
ClusterName=aplodtest
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmctldPort=$((6817 + RANDOM % 2000))
SlurmdPort=$((8817 + RANDOM % 2000))
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$dir/munge/munge.socket
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/run/slurmctld.pid
SlurmdPidFile=$dir/run/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=$dir/log/jobcomp.txt
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
SchedulerParameters=batch_sched_delay=0
ReturnToService=2
MinJobAge=600
MailProg=/bin/true
SlurmctldTimeout=30
SlurmdTimeout=30
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 - 512 )) State=UNKNOWN
PartitionName=main Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
runuser -u munge -- munged --socket="$dir/munge/munge.socket" --pid-file="$dir/munge/munged.pid" \
  --log-file="$dir/munge/munged.log" --seed-file="$dir/munge/munged.seed"
cp "$dir/munge/munged.pid" "$dir/run/munged.pid"
export SLURM_CONF=$dir/slurm.conf
slurmctld
slurmd
for _ in $(seq 200); do
  state=$(sinfo -h -o %T 2>/dev/null || true)
  if [[ $state == idle ]]; then exit 0; fi
  sleep 0.1
done
echo "slurm_cluster: the node did not become idle (state '${state:-none}'); logs in $dir/log" >&2
stop || true
exit 1
