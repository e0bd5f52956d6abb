#!/usr/bin/env bash
# Stops the single-node Slurm that scripts/slurm-start.sh started: cancels every job, then stops
# slurmd, slurmctld and munged. Idempotent: what is not running is skipped. Keeps the folder
# ($GRANULAR_SLURM_DIR, default /tmp/granular-slurm) so logs can be read and a restart is quick;
# `--purge` also deletes it.
set -euo pipefail
dir="${GRANULAR_SLURM_DIR:-/tmp/granular-slurm}"
conf="$dir/slurm.conf"
log() { echo "slurm-stop: $*" >&2; }

# The pid in file $1 (named after its daemon) if that daemon is alive: a stale file may point at
# a reused pid, and a zombie counts as stopped (PID 1 reaps late here).
live_pid() {
  local pid state
  [ -s "$1" ] || return 1
  pid="$(cat "$1" 2>/dev/null)" || return 1
  [[ "$pid" =~ ^[0-9]+$ ]] || return 1
  [ "$(cat "/proc/$pid/comm" 2>/dev/null)" = "$(basename "$1" .pid)" ] || return 1
  state="$(sed 's/.*) //' "/proc/$pid/stat" 2>/dev/null | cut -d' ' -f1)" || return 1
  [ -n "$state" ] && [ "$state" != Z ] && [ "$state" != X ] || return 1
  echo "$pid"
}

running() {
  local state
  state="$(sed 's/.*) //' "/proc/$1/stat" 2>/dev/null | cut -d' ' -f1)" || return 1
  [ -n "$state" ] && [ "$state" != Z ] && [ "$state" != X ]
}

# Signals the daemon named $1 (pid file $2) with TERM, then KILL after 10 s. The pid is read
# before signalling: the daemons delete their own pid files on exit.
stop_daemon() {
  local name="$1" pid i
  pid="$(live_pid "$2")" || { log "$name not running"; return 0; }
  kill -TERM "$pid" 2>/dev/null || true
  for ((i = 0; i < 100; ++i)); do
    running "$pid" || { log "$name stopped (pid $pid)"; return 0; }
    sleep 0.1
  done
  log "$name (pid $pid) ignored TERM for 10 s; killing it"
  kill -KILL "$pid" 2>/dev/null || true
  for ((i = 0; i < 50; ++i)); do
    running "$pid" || return 0
    sleep 0.1
  done
  log "$name (pid $pid) still alive"
  return 1
}

# Cancel all jobs while slurmctld and slurmd are still up (stopping slurmd does not kill jobs).
if [ -f "$conf" ] && live_pid "$dir/run/slurmctld.pid" >/dev/null; then
  export SLURM_CONF="$conf"
  jobs="$(squeue -h -o '%A' 2>/dev/null | sort -u | tr '\n' ' ')" || jobs=""
  if [ -n "${jobs// /}" ]; then
    log "cancelling jobs $jobs"
    # shellcheck disable=SC2086
    scancel $jobs 2>/dev/null || true
    # KillWait=5 in slurm.conf: jobs are gone a few seconds after the cancel.
    for ((i = 0; i < 150; ++i)); do
      [ -z "$(squeue -h -o '%A' 2>/dev/null)" ] && break
      sleep 0.1
    done
    [ -z "$(squeue -h -o '%A' 2>/dev/null)" ] || log "jobs still listed after 15 s: $(squeue -h -o '%i %T' | tr '\n' ' ')"
  fi
fi

stop_daemon slurmd "$dir/run/slurmd.pid"
stop_daemon slurmctld "$dir/run/slurmctld.pid"
stop_daemon munged "$dir/munge/munged.pid"

if [ "${1:-}" = --purge ]; then
  rm -rf "$dir"
  log "removed $dir"
fi
