#!/usr/bin/env bash
# Start a disposable one-node SLURM cluster on this machine (slurmctld + slurmd on
# 127.0.0.1, munge authentication) so that `colony sweep slurm` can be tested for real.
#
#   sudo scripts/slurm/start-local-slurm.sh          # installs the Debian packages if needed
#   export SLURM_CONF=/tmp/colony-slurm/slurm.conf  # or: source /tmp/colony-slurm/env
#   scripts/slurm/stop-local-slurm.sh
#
# It needs root (the daemons run as root), but neither systemd nor cgroups: processes are
# tracked with proctrack/linuxproc and tasks are not confined (task/none). Everything lives in
# one directory, which is wiped on each start, so no job of an earlier cluster comes back.
# Running it while its cluster is up only checks that cluster and returns.
#
# Settings (environment):
#   COLONY_SLURM_DIR    directory for config, state, logs, pids   [/tmp/colony-slurm]
#   COLONY_SLURM_PORT   slurmctld port; slurmd listens on PORT+1   [6817]
#   COLONY_SLURM_CPUS   CPUs the node advertises (more than the real count oversubscribes,
#                       so more array tasks run at once)          [the real count]
#   COLONY_SLURM_NO_INSTALL=1  never call apt-get; fail if the programs are missing
#   COLONY_SLURM_SELFTEST=1    after start, run a 3-task job array and check its output
set -euo pipefail

DIR=${COLONY_SLURM_DIR:-/tmp/colony-slurm}
PORT=${COLONY_SLURM_PORT:-6817}
CONF=$DIR/slurm.conf
PIDFILE=$DIR/daemons.pids    # "name pid" per line, read by the stop script
HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)

say() { echo "start-local-slurm: $*" >&2; }
fail() { say "error: $*"; exit 1; }

[ "$(id -u)" -eq 0 ] || fail "run me as root: slurmd has to start jobs as any user"

# True when pid $1 is a live (non-zombie) process whose command name is $2; a recycled
# pid of some other program does not count.
is_ours() {
  [ -r "/proc/$1/stat" ] || return 1
  [ "$(cut -d' ' -f3 "/proc/$1/stat" 2>/dev/null)" != Z ] || return 1
  [ "$(cat "/proc/$1/comm" 2>/dev/null)" = "$2" ]
}
node_up() {
  SLURM_CONF=$CONF timeout 5 sinfo --noheader --nodes=localhost --format=%T 2>/dev/null |
    grep -Eq '^(idle|mixed|allocated)'
}

# ---- already running? -------------------------------------------------------------------
if [ -s "$PIDFILE" ]; then
  up=1
  while read -r name pid; do is_ours "$pid" "$name" || up=0; done <"$PIDFILE"
  if [ "$up" -eq 1 ] && node_up; then
    say "cluster in $DIR is already up"
    echo "export SLURM_CONF=$CONF"
    exit 0
  fi
  say "found a half-dead cluster in $DIR; stopping it before starting afresh"
  COLONY_SLURM_DIR=$DIR "$HERE/stop-local-slurm.sh" || true
fi

# ---- programs -----------------------------------------------------------------------------
missing=""
for prog in munged munge slurmctld slurmd sbatch squeue sinfo scontrol scancel; do
  command -v "$prog" >/dev/null 2>&1 || missing="$missing $prog"
done
if [ -n "$missing" ]; then
  [ "${COLONY_SLURM_NO_INSTALL:-0}" != 1 ] || fail "missing:$missing (and COLONY_SLURM_NO_INSTALL=1)"
  command -v apt-get >/dev/null 2>&1 || fail "missing:$missing; install SLURM and munge by hand (no apt-get here)"
  say "installing slurmctld slurmd slurm-client munge with apt-get (missing:$missing)"
  # A policy-rc.d that answers 101 keeps the packages from starting their own services,
  # which would read /etc/slurm and fight with ours for the ports.
  policy=/usr/sbin/policy-rc.d
  own_policy=0
  if [ ! -e $policy ]; then printf '#!/bin/sh\nexit 101\n' >$policy; chmod +x $policy; own_policy=1; fi
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q >/dev/null
  apt-get install -y -q --no-install-recommends slurmctld slurmd slurm-client munge >/dev/null
  [ $own_policy -eq 0 ] || rm -f $policy
fi

for p in "$PORT" $((PORT + 1)); do
  if (exec 3<>"/dev/tcp/127.0.0.1/$p") 2>/dev/null; then
    fail "port $p is taken (another SLURM?); choose another with COLONY_SLURM_PORT"
  fi
done

# ---- fresh directories ------------------------------------------------------------------
rm -rf "$DIR/state" "$DIR/spool" "$DIR/run"
mkdir -p "$DIR/state" "$DIR/spool" "$DIR/run" "$DIR/log" "$DIR/munge"
chmod 755 "$DIR"
: >"$PIDFILE"

# ---- munge --------------------------------------------------------------------------------
# munged wants a private key and a socket directory others may traverse.
chmod 711 "$DIR/munge"
KEY=$DIR/munge/munge.key
[ -s "$KEY" ] || head -c 1024 /dev/urandom >"$KEY"
chmod 600 "$KEY"
SOCK=$DIR/munge/munge.socket
rm -f "$SOCK" "$SOCK.lock" "$DIR/munge/munged.pid"
munged --socket="$SOCK" --key-file="$KEY" --pid-file="$DIR/munge/munged.pid" \
  --log-file="$DIR/log/munged.log" --seed-file="$DIR/munge/seed" --num-threads=2 ||
  fail "munged did not start (see $DIR/log/munged.log)"
for _ in $(seq 50); do [ -S "$SOCK" ] && [ -s "$DIR/munge/munged.pid" ] && break; sleep 0.1; done
[ -s "$DIR/munge/munged.pid" ] || fail "munged wrote no pid file"
echo "munged $(cat "$DIR/munge/munged.pid")" >>"$PIDFILE"
munge -S "$SOCK" -n | unmunge -S "$SOCK" >/dev/null || fail "munge cannot decode its own credential"

# ---- slurm.conf ---------------------------------------------------------------------------
# The node must not claim more memory or cores than slurmd measures, or it is drained.
HW=$(slurmd -C | head -n 1)
field() { sed -n "s/.*[[:space:]]$1=\([0-9]*\).*/\1/p" <<<"$HW"; }
CPUS=$(field CPUs)
MEM=$(field RealMemory)
[ -n "$CPUS" ] && [ -n "$MEM" ] || fail "cannot read CPUs/RealMemory from 'slurmd -C': $HW"
TOPO="Boards=$(field Boards) SocketsPerBoard=$(field SocketsPerBoard) CoresPerSocket=$(field CoresPerSocket) ThreadsPerCore=$(field ThreadsPerCore)"
EXTRA=""
if [ -n "${COLONY_SLURM_CPUS:-}" ] && [ "$COLONY_SLURM_CPUS" != "$CPUS" ]; then
  CPUS=$COLONY_SLURM_CPUS
  TOPO="Boards=1 SocketsPerBoard=1 CoresPerSocket=$CPUS ThreadsPerCore=1"
  EXTRA="SlurmdParameters=config_overrides"   # trust the config, not the hardware
fi

cat >"$CONF" <<CONF
# Disposable one-node cluster written by scripts/slurm/start-local-slurm.sh; do not edit.
ClusterName=colony-local
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$PORT
SlurmdPort=$((PORT + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$SOCK
StateSaveLocation=$DIR/state
SlurmdSpoolDir=$DIR/spool
SlurmctldPidFile=$DIR/run/slurmctld.pid
SlurmdPidFile=$DIR/run/slurmd.pid
SlurmctldLogFile=$DIR/log/slurmctld.log
SlurmdLogFile=$DIR/log/slurmd.log
# No systemd and no cgroup delegation in containers: track processes by parent pid.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=$DIR/log/jobcomp.txt
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
# Schedule right away instead of batching submissions for 3 s.
SchedulerParameters=batch_sched_delay=0
MpiDefault=none
MailProg=/bin/true
ReturnToService=2
SlurmdTimeout=60
KillWait=5
# Keep finished jobs visible to squeue/scontrol for 10 minutes.
MinJobAge=600
MaxArraySize=10001
MaxJobCount=20000
$EXTRA
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$CPUS $TOPO RealMemory=$MEM State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
echo "export SLURM_CONF=$CONF" >"$DIR/env"

# Plain `sbatch` (without SLURM_CONF) finds the cluster too, unless /etc/slurm is someone else's.
mkdir -p /etc/slurm
if [ ! -e /etc/slurm/slurm.conf ] || [ "$(readlink /etc/slurm/slurm.conf || true)" = "$CONF" ]; then
  ln -sfn "$CONF" /etc/slurm/slurm.conf
else
  say "/etc/slurm/slurm.conf belongs to another setup; use SLURM_CONF=$CONF"
fi
export SLURM_CONF=$CONF

# ---- daemons ------------------------------------------------------------------------------
# Both fork into the background and write the pid files named in slurm.conf.
wait_for() { # pidfile name
  for _ in $(seq 100); do
    if [ -s "$1" ] && is_ours "$(cat "$1")" "$2"; then return 0; fi
    sleep 0.1
  done
  return 1
}
slurmctld || fail "slurmctld did not start (see $DIR/log/slurmctld.log)"
wait_for "$DIR/run/slurmctld.pid" slurmctld || fail "slurmctld died (see $DIR/log/slurmctld.log)"
echo "slurmctld $(cat "$DIR/run/slurmctld.pid")" >>"$PIDFILE"
slurmd -N localhost || fail "slurmd did not start (see $DIR/log/slurmd.log)"
wait_for "$DIR/run/slurmd.pid" slurmd || fail "slurmd died (see $DIR/log/slurmd.log)"
echo "slurmd $(cat "$DIR/run/slurmd.pid")" >>"$PIDFILE"

for _ in $(seq 300); do node_up && break; sleep 0.1; done
node_up || { sinfo -R >&2 || true; fail "node localhost did not come up (see $DIR/log)"; }
say "up: $(sinfo --noheader --format='partition %P, %D node, %c CPUs, %m MB' | head -n 1)"

if [ "${COLONY_SLURM_SELFTEST:-0}" = 1 ]; then
  t=$DIR/selftest
  rm -rf "$t" && mkdir -p "$t"
  job=$(sbatch --parsable --array=0-2 --output="$t/%a.log" --wrap "echo task \$SLURM_ARRAY_TASK_ID >$t/\$SLURM_ARRAY_TASK_ID.out")
  for _ in $(seq 300); do squeue --noheader --jobs="$job" 2>/dev/null | grep -q . || break; sleep 0.2; done
  for i in 0 1 2; do
    [ "$(cat "$t/$i.out" 2>/dev/null)" = "task $i" ] || fail "self-test: array task $i of job $job wrote nothing"
  done
  say "self-test passed (job array $job)"
fi
echo "export SLURM_CONF=$CONF"
