#!/usr/bin/env bash
# A throw-away single-node Slurm cluster (munged + slurmctld + slurmd) under DIR, for the tests of
# the Slurm executor. Needs the Debian packages slurmctld slurmd slurm-client munge (installed by
# deploy/install-deps.sh). Runs as the calling user; ports from the environment or defaults.
#   single-node.sh start DIR   -> writes DIR/slurm.conf, starts the daemons, waits for the node
#   single-node.sh stop DIR    -> stops them
# Afterwards: SLURM_CONF=DIR/slurm.conf sbatch|squeue|scontrol ...
set -euo pipefail
cmd=${1:?usage: single-node.sh start|stop DIR}
dir=$(realpath -m "${2:?usage: single-node.sh start|stop DIR}")
ctld_port=${ANNULUS_SLURMCTLD_PORT:-16817}
slurmd_port=${ANNULUS_SLURMD_PORT:-16818}
sbin=/usr/sbin

stop() {
  for p in slurmd slurmctld munged; do
    if [[ -f "$dir/$p.pid" ]]; then
      pid=$(cat "$dir/$p.pid" 2>/dev/null || true)
      [[ -n "$pid" ]] && kill "$pid" 2>/dev/null || true
    fi
  done
  for p in slurmd slurmctld munged; do
    if [[ -f "$dir/$p.pid" ]]; then
      pid=$(cat "$dir/$p.pid" 2>/dev/null || true)
      for _ in $(seq 50); do [[ -n "$pid" ]] && kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
      [[ -n "$pid" ]] && kill -9 "$pid" 2>/dev/null || true
      rm -f "$dir/$p.pid"
    fi
  done
}

case "$cmd" in
  stop) stop; exit 0 ;;
  start) ;;
  *) echo "single-node.sh: unknown command '$cmd' (start|stop)" >&2; exit 2 ;;
esac

for tool in "$sbin/slurmctld" "$sbin/slurmd" "$sbin/munged" /usr/bin/sbatch; do
  [[ -x "$tool" ]] || { echo "single-node.sh: $tool is missing (apt-get install slurmctld slurmd slurm-client munge)" >&2; exit 3; }
done
mkdir -p "$dir"/{state,spool,munge}
chmod 700 "$dir/munge"
user=$(id -un)
cpus=$(nproc)
mem=$(awk '/MemTotal/ {print int($2/1024/2)}' /proc/meminfo)
host=$(hostname -s)

if [[ ! -f "$dir/munge/munge.key" ]]; then
  dd if=/dev/urandom of="$dir/munge/munge.key" bs=1024 count=1 status=none
  chmod 400 "$dir/munge/munge.key"
fi
"$sbin/munged" --force --key-file="$dir/munge/munge.key" --socket="$dir/munge/munge.sock" \
  --pid-file="$dir/munged.pid" --log-file="$dir/munged.log" --seed-file="$dir/munge/munge.seed"

cat > "$dir/slurm.conf" <<CONF
ClusterName=annulus-test
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
AuthType=auth/munge
AuthInfo=socket=$dir/munge/munge.sock
CredType=cred/munge
SlurmUser=$user
SlurmdUser=$user
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
MinJobAge=300
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
KillWait=2
NodeName=annulus-node NodeHostname=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=annulus Nodes=annulus-node Default=YES MaxTime=INFINITE State=UP OverSubscribe=YES
CONF
export SLURM_CONF="$dir/slurm.conf"
"$sbin/slurmctld" -i
"$sbin/slurmd" -N annulus-node
for _ in $(seq 100); do
  state=$(sinfo -h -N -o '%t' 2>/dev/null | head -1 || true)
  case "$state" in idle|mix|alloc) echo "single-node slurm up: SLURM_CONF=$SLURM_CONF"; exit 0 ;; esac
  sleep 0.2
done
echo "single-node.sh: the node did not come up (state '${state:-none}'); logs in $dir" >&2
tail -20 "$dir/slurmctld.log" "$dir/slurmd.log" >&2 || true
stop
exit 1
