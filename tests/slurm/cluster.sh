#!/usr/bin/env bash
# A single-node Slurm cluster on this machine for the tests: munged, slurmctld and slurmd
# started with a key, a slurm.conf and state folders in $1, stopped by `cluster.sh stop $1`.
# Prints the SLURM_CONF to export. Exits 77 (CTest's skip) when Slurm or root is not there.
set -euo pipefail
action=$1 dir=$2
if [[ $action == stop ]]; then
  for p in slurmd slurmctld munged; do
    [[ -f $dir/$p.pid ]] || continue
    pid=$(cat "$dir/$p.pid")
    kill "$pid" 2> /dev/null || continue
    for _ in $(seq 50); do kill -0 "$pid" 2> /dev/null || break; sleep 0.1; done
  done
  exit 0
fi
for b in munged slurmctld slurmd sbatch sinfo srun scontrol; do
  command -v $b > /dev/null ||
    { echo "skip: no $b (apt-get install slurmctld slurmd slurm-client munge)" >&2; exit 77; }
done
[[ $(id -u) == 0 ]] || { echo "skip: starting slurmd needs root" >&2; exit 77; }
mkdir -p "$dir"/{state,spool,log}
chmod 700 "$dir"
head -c 1024 /dev/urandom > "$dir/munge.key"
chmod 400 "$dir/munge.key"
skip() {
  echo "skip: $1 did not start here (logs in $dir/log):" >&2
  tail -n 3 "$dir"/log/*.log >&2 || true
  "$0" stop "$dir"
  exit 77
}
munged --force --key-file="$dir/munge.key" --socket="$dir/munge.sock" \
  --pid-file="$dir/munged.pid" --log-file="$dir/log/munged.log" --seed-file="$dir/munge.seed" ||
  skip munged
free_port() { python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }
host=$(hostname -s)
cpus=$(nproc)
cat > "$dir/slurm.conf" <<CONF
ClusterName=tograsp-test
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$(free_port)
SlurmdPort=$(free_port)
AuthType=auth/munge
AuthInfo=socket=$dir/munge.sock
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
SlurmdTimeout=30
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$dir/slurm.conf
slurmctld -i || skip slurmctld
slurmd || skip slurmd
for _ in $(seq 100); do
  sinfo -h -o %t 2> /dev/null | grep -qE '^idle' && { echo "$SLURM_CONF"; exit 0; }
  sleep 0.2
done
skip "the node"
