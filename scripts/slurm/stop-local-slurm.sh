#!/usr/bin/env bash
# Stop the cluster started by start-local-slurm.sh: cancel its jobs, then terminate exactly
# the daemons whose pids it recorded (slurmd, slurmctld, munged), never anything by name.
#   COLONY_SLURM_DIR    the cluster's directory                      [/tmp/colony-slurm]
#   COLONY_SLURM_PURGE=1  also delete that directory
set -uo pipefail

DIR=${COLONY_SLURM_DIR:-/tmp/colony-slurm}
CONF=$DIR/slurm.conf
PIDFILE=$DIR/daemons.pids
say() { echo "stop-local-slurm: $*" >&2; }
is_ours() {
  [ -r "/proc/$1/stat" ] || return 1
  [ "$(cut -d' ' -f3 "/proc/$1/stat" 2>/dev/null)" != Z ] || return 1
  [ "$(cat "/proc/$1/comm" 2>/dev/null)" = "$2" ]
}
pid_of() { awk -v n="$1" '$1 == n { print $2 }' "$PIDFILE"; }

if [ ! -s "$PIDFILE" ]; then
  say "no cluster recorded in $DIR"
else
  # Cancel jobs first so that no job step outlives slurmd.
  ctld=$(pid_of slurmctld)
  if [ -n "$ctld" ] && is_ours "$ctld" slurmctld && [ -f "$CONF" ]; then
    jobs=$(SLURM_CONF=$CONF timeout 5 squeue --noheader --format=%A 2>/dev/null | sort -u | tr '\n' ' ')
    if [ -n "${jobs// /}" ]; then
      say "cancelling jobs $jobs"
      # shellcheck disable=SC2086
      SLURM_CONF=$CONF timeout 5 scancel $jobs 2>/dev/null || true
      for _ in $(seq 100); do
        [ -z "$(SLURM_CONF=$CONF timeout 5 squeue --noheader 2>/dev/null)" ] && break
        sleep 0.1
      done
    fi
  fi
  for name in slurmd slurmctld munged; do
    pid=$(pid_of $name)
    [ -n "$pid" ] || continue
    if ! is_ours "$pid" $name; then say "$name ($pid) was not running"; continue; fi
    kill -TERM "$pid" 2>/dev/null
    for _ in $(seq 100); do is_ours "$pid" $name || break; sleep 0.1; done
    if is_ours "$pid" $name; then
      say "$name ($pid) ignored SIGTERM for 10 s; killing it"
      kill -KILL "$pid" 2>/dev/null
      sleep 0.5
    fi
    if is_ours "$pid" $name; then say "warning: $name ($pid) is still alive"; else say "stopped $name ($pid)"; fi
  done
  rm -f "$PIDFILE"
fi
# Remove /etc/slurm/slurm.conf only when it is our link.
if [ "$(readlink /etc/slurm/slurm.conf 2>/dev/null || true)" = "$CONF" ]; then rm -f /etc/slurm/slurm.conf; fi
if [ "${COLONY_SLURM_PURGE:-0}" = 1 ]; then rm -rf "$DIR"; fi
exit 0
