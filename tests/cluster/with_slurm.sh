#!/usr/bin/env bash
# Runs COMMAND... on a one-node Slurm cluster of this machine: munged,
# slurmctld and slurmd started here with a generated slurm.conf in a
# temporary folder (free ports on 127.0.0.1, state, spool, logs and the
# munge key and socket all in that folder; nothing under /etc is used).
# It needs no cgroups: proctrack/linuxproc follows a job's processes by
# parentage, task/none binds nothing, and no accounting daemon is used.
# Exports SLURM_CONF for the command (sbatch, squeue, scancel read it) and
# VO_BENCH_TEST_SLURM=1. Stops every daemon it started by its pid (SIGTERM,
# then SIGKILL after 10 s) and removes the folder, whatever the command's
# outcome; exits with its status. Exit 77 (a skip for CTest) when Slurm or
# munge is not installed or a daemon cannot run here, with the reason.
set -uo pipefail
for tool in munged slurmctld slurmd sbatch squeue scancel sinfo; do
  if ! command -v "$tool" > /dev/null 2>&1 && [ ! -x "/usr/sbin/$tool" ]; then
    echo "with_slurm: SKIPPED: $tool is not installed (Debian: slurm-wlm, munge)"
    exit 77
  fi
done
PATH="$PATH:/usr/sbin"
if [ "$(id -u)" -ne 0 ]; then
  echo "with_slurm: SKIPPED: slurmd must run as root to start jobs as their user (run the slurm tests as root, as CI does)"
  exit 77
fi
tmp="$(mktemp -d /tmp/vo-bench-slurm.XXXXXX)"
mkdir -p "$tmp/state" "$tmp/spool" "$tmp/log"
pids=()
stop() {
  for p in "${pids[@]}"; do kill -TERM "$p" 2> /dev/null; done
  for p in "${pids[@]}"; do
    for _ in $(seq 100); do kill -0 "$p" 2> /dev/null || break; sleep 0.1; done
    kill -KILL "$p" 2> /dev/null
  done
  rm -rf "$tmp"
}
trap stop EXIT
free_port() { python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }
dd if=/dev/urandom of="$tmp/munge.key" bs=1024 count=1 status=none
chmod 600 "$tmp/munge.key"
munged --foreground --force --socket="$tmp/munge.socket" --key-file="$tmp/munge.key" \
  --pid-file="$tmp/munged.pid" --seed-file="$tmp/munge.seed" --log-file="$tmp/log/munged.log" \
  > "$tmp/log/munged.out" 2>&1 &
pids+=($!)
for _ in $(seq 100); do [ -S "$tmp/munge.socket" ] && break; sleep 0.1; done
if [ ! -S "$tmp/munge.socket" ]; then
  echo "with_slurm: SKIPPED: munged did not start here:"; cat "$tmp/log/munged.out" "$tmp/log/munged.log" 2> /dev/null; exit 77
fi
host="$(hostname -s)"
cat > "$tmp/slurm.conf" <<CONF
ClusterName=vobenchtest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$(free_port)
SlurmdPort=$(free_port)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
# cred_expire: a requeued job waits this long before it may start again
# (Slurm holds it past its credentials' lifetime; 120 s by default).
AuthInfo=socket=$tmp/munge.socket,cred_expire=10
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/log/slurmctld.log
SlurmdLogFile=$tmp/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SwitchType=switch/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
ReturnToService=2
# Ended jobs stay in squeue for an hour: the test reads their final state.
MinJobAge=3600
KillWait=10
# Four task slots on this machine, whatever its cores: the test's tasks sleep.
SlurmdParameters=config_overrides
NodeName=$host NodeAddr=127.0.0.1 CPUs=4 RealMemory=1000 State=UNKNOWN
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$tmp/slurm.conf"
slurmctld -D -i -f "$SLURM_CONF" > "$tmp/log/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" > "$tmp/log/slurmd.out" 2>&1 &
pids+=($!)
up=""
for _ in $(seq 300); do
  if sinfo --noheader -o "%t" 2> /dev/null | grep -q "idle"; then up=1; break; fi
  sleep 0.1
done
if [ -z "$up" ]; then
  echo "with_slurm: SKIPPED: the one-node cluster did not come up here (node never idle):"
  tail -n 20 "$tmp/log/"*.log "$tmp/log/"*.out 2> /dev/null
  exit 77
fi
export VO_BENCH_TEST_SLURM=1
echo "with_slurm: munged, slurmctld, slurmd up (pids ${pids[*]}), SLURM_CONF=$SLURM_CONF"
"$@"
status=$?
if [ "$status" -ne 0 ]; then
  echo "with_slurm: the command failed; the daemons' logs:"; tail -n 30 "$tmp/log/slurmctld.log" "$tmp/log/slurmd.log"
fi
exit $status
