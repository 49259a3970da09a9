#!/usr/bin/env bash
# A throwaway single-node Slurm cluster for the farm tests: munged, slurmctld
# and slurmd on this machine, every file they read or write inside DIR.
#   tests/farm/slurm_cluster.sh start DIR   writes DIR/slurm.conf and a fresh munge key,
#                                           starts the three daemons, waits until the node
#                                           is idle, prints "export SLURM_CONF=DIR/slurm.conf"
#   tests/farm/slurm_cluster.sh stop DIR    stops the daemons that start DIR started (their
#                                           pid files) and waits until they are gone
# A caller runs: eval "$(tests/farm/slurm_cluster.sh start "$dir")".
# Nothing outside DIR is read or written: no /etc/slurm, no /etc/munge, no
# /run/munge, no systemd, so a system Slurm or a parallel test cannot collide
# with it (the two TCP ports are chosen free at start). It needs root
# (SlurmUser=root: jobs run as the caller, who must be a user slurmd may run
# jobs for) and works without cgroups or an init: proctrack/linuxproc and
# task/none track a job's processes through /proc alone.
# SLURM_CLUSTER_TIMEOUT (seconds, default 60) bounds the wait for the node.
# Measured on the 2-core dev machine: start 0.4-1.6 s to an idle node (8 runs;
# 1.6 s in a minbase chroot), stop 2.3-3.5 s (each daemon takes about 2 s on SIGTERM).
set -euo pipefail

say() { echo "slurm_cluster: $*" >&2; }
usage() { say "usage: $0 start|stop DIR"; exit 2; }
[[ $# -eq 2 ]] || usage
cmd=$1
dir=$2
timeout_s=${SLURM_CLUSTER_TIMEOUT:-60}

# The daemons' names in /proc/PID/comm, by pid file: stop kills a pid only
# when it still is the daemon that file names (a pid may have been reused).
daemons=(slurmd slurmctld munged)

dump_logs() {
  local f
  for f in "$dir"/log/*.log; do
    [[ -s "$f" ]] || continue
    say "---- $f (last 40 lines) ----"
    tail -n 40 "$f" >&2
  done
}

# pid_of NAME: the live pid of the daemon whose pid file DIR/run/NAME.pid is, or nothing.
pid_of() {
  local pid
  [[ -f "$dir/run/$1.pid" ]] || return 0
  pid=$(tr -dc '0-9' <"$dir/run/$1.pid")
  [[ -n "$pid" ]] || return 0
  # comm is cut to 15 characters; the Debian binaries are slurmctld-wlm and slurmd-wlm.
  [[ "$(cat "/proc/$pid/comm" 2>/dev/null)" == "$1"* ]] && echo "$pid"
  return 0
}

stop_all() {
  local name pid pids=() waited
  for name in "${daemons[@]}"; do
    pid=$(pid_of "$name")
    [[ -z "$pid" ]] || pids+=("$pid")
  done
  # All at once: each takes about 2 s to stop (slurmctld saves its state on SIGTERM).
  ((${#pids[@]} == 0)) || kill -TERM "${pids[@]}" 2>/dev/null || true
  for pid in "${pids[@]}"; do
    for ((waited = 0; waited < 100; waited++)); do
      kill -0 "$pid" 2>/dev/null || break
      sleep 0.1
    done
    if kill -0 "$pid" 2>/dev/null; then
      say "pid $pid ($(cat "/proc/$pid/comm" 2>/dev/null)) did not stop on SIGTERM in 10 s; killing it"
      kill -KILL "$pid" 2>/dev/null || true
      while kill -0 "$pid" 2>/dev/null; do sleep 0.1; done
    fi
  done
  # Stopping slurmd leaves the jobs that still run (by design: jobs outlive a slurmd
  # restart): their slurmstepd and the job's own processes. Both carry this cluster's
  # SLURM_CONF in their environment, the job's processes a SLURM_JOB_ID too; the
  # caller, which exported SLURM_CONF after it started, has no such start-up environment.
  local p env_of
  for p in /proc/[0-9]*; do
    pid=${p#/proc/}
    [[ "$pid" != "$$" && "$pid" != "$PPID" ]] || continue
    env_of=$(tr '\0' '\n' 2>/dev/null <"$p/environ") || continue
    grep -qxF "SLURM_CONF=$dir/slurm.conf" <<<"$env_of" || continue
    if [[ "$(cat "$p/comm" 2>/dev/null)" == slurmstepd ]] || grep -q '^SLURM_JOB_ID=' <<<"$env_of"; then
      kill -KILL "$pid" 2>/dev/null || true
    fi
  done
  return 0
}

# A TCP port nothing on this machine uses: not in /proc/net/tcp{,6} in any
# state, and not the other port chosen. Random, so two clusters started at
# once are unlikely to pick the same one; slurmctld and slurmd fail loudly
# (in their logs) if one is taken in between.
free_port() {
  local port hex i
  for ((i = 0; i < 200; i++)); do
    port=$((20000 + RANDOM % 30000))
    [[ "$port" != "${2:-}" ]] || continue
    printf -v hex ':%04X ' "$port"
    if ! cat /proc/net/tcp /proc/net/tcp6 2>/dev/null | awk '{ print $2 " " }' | grep -qF "$hex"; then
      echo "$port"
      return 0
    fi
  done
  say "found no free TCP port in 20000-49999 after 200 tries"
  return 1
}

start() {
  local missing=() b
  for b in munged mungekey slurmctld slurmd sinfo scontrol; do
    command -v "$b" >/dev/null || missing+=("$b")
  done
  ((${#missing[@]} == 0)) || { say "not installed: ${missing[*]} (Debian: slurmctld slurmd slurm-client munge)"; exit 1; }
  [[ $(id -u) -eq 0 ]] || { say "needs root (SlurmUser=root, munged's key)"; exit 1; }
  [[ -d "$dir" ]] || { say "no folder $dir"; exit 1; }
  dir=$(cd "$dir" && pwd)
  [[ ! -e "$dir/slurm.conf" ]] || { say "$dir already holds a cluster (slurm.conf); stop it and use a new folder"; exit 1; }
  # munged refuses a key or log folder that others may write to, and a socket
  # folder (and every folder above it) that not everyone may enter.
  local up=$dir
  while up=$(dirname "$up") && [[ "$up" != / ]]; do
    [[ $(( $(stat -c '0%a' "$up") & 01 )) -eq 1 ]] ||
      { say "munged needs every folder above its socket to be enterable by all (o+x); $up is not (mktemp -d makes 0700: chmod 0711 it)"; exit 1; }
  done
  chmod 0711 "$dir"
  mkdir -p "$dir/munge" "$dir/log" "$dir/run" "$dir/state" "$dir/spool" "$dir/tmp" "$dir/socket"
  chmod 0700 "$dir/munge" "$dir/log" "$dir/run" "$dir/state" "$dir/spool" "$dir/tmp"
  chmod 0711 "$dir/socket"

  local host ctld_port slurmd_port cpus mem_mb
  host=$(hostname -s)
  ctld_port=$(free_port)
  slurmd_port=$(free_port "$ctld_port")
  cpus=$(nproc)
  # Without RealMemory a node has 1 MB, and a job that asks for memory (--mem) never starts.
  mem_mb=$(awk '$1 == "MemTotal:" { print int($2 / 1024) }' /proc/meminfo)

  mungekey --create --keyfile="$dir/munge/munge.key" >/dev/null
  chmod 0400 "$dir/munge/munge.key"

  # Every path and plugin named, so that no default under /etc, /var or /run is used.
  # SlurmctldHost must be this machine's short name (slurmctld checks that it is the
  # controller by name); NodeAddr keeps the traffic on loopback whatever the name resolves to.
  cat >"$dir/slurm.conf" <<EOF
# Written by tests/farm/slurm_cluster.sh for a test; removed with its folder.
ClusterName=vplpooltest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$dir/socket/munge.socket
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
TmpFS=$dir/tmp
SlurmctldPidFile=$dir/run/slurmctld.pid
SlurmdPidFile=$dir/run/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
PlugStackConfig=$dir/plugstack.conf
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SwitchType=switch/none
SchedulerType=sched/backfill
# Schedule every second: with the defaults (60 s main loop, 30 s backfill) a 6-task array and
# a job depending on it took 10-42 s here for 1 s tasks, with these 10 s each time.
SchedulerParameters=bf_interval=1,sched_interval=1
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MailProg=/bin/true
ReturnToService=2
# Finished jobs stay listed by squeue for 5 minutes (the farm test counts array tasks).
MinJobAge=300
# The node as configured, not as probed: a container's CPU count or memory may differ.
SlurmdParameters=config_overrides
NodeName=$host NodeHostname=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
  : >"$dir/plugstack.conf"
  # slurmd loads a cgroup plugin whatever the other plugins are, and its default
  # (autodetect) fails where /sys/fs/cgroup is not mounted (a chroot such as
  # .ci/fresh-machine's). Naming v1 skips the detection; with proctrack/linuxproc
  # and task/none nothing then creates or reads a cgroup (checked on a cgroup v1
  # host and in that chroot; a cgroup v2 host is untested).
  echo "CgroupPlugin=cgroup/v1" >"$dir/cgroup.conf"
  export SLURM_CONF="$dir/slurm.conf"

  local started_ms
  started_ms=$(($(date +%s%N) / 1000000))
  # From here on a failure stops what did start, so no daemon outlives a failed start.
  trap 'rc=$?; if ((rc != 0)); then dump_logs; stop_all; fi' EXIT

  munged --key-file="$dir/munge/munge.key" --socket="$dir/socket/munge.socket" \
    --origin=127.0.0.1 --pid-file="$dir/run/munged.pid" --log-file="$dir/log/munged.log" \
    --seed-file="$dir/munge/munged.seed" >>"$dir/log/munged.stderr.log" 2>&1 ||
    { say "munged did not start"; exit 1; }
  slurmctld -c -f "$SLURM_CONF" >>"$dir/log/slurmctld.log" 2>&1 ||
    { say "slurmctld did not start"; exit 1; }
  slurmd -f "$SLURM_CONF" -N "$host" >>"$dir/log/slurmd.log" 2>&1 ||
    { say "slurmd did not start"; exit 1; }

  local state="" name
  while (($(date +%s%N) / 1000000 - started_ms < timeout_s * 1000)); do
    for name in "${daemons[@]}"; do
      # The pid file appears after the fork; a daemon that exited leaves none or a dead pid.
      if [[ -f "$dir/run/$name.pid" && -z "$(pid_of "$name")" ]]; then
        say "$name exited during start-up (logs in $dir/log)"
        exit 1
      fi
    done
    state=$(sinfo -h -n "$host" -o %T 2>/dev/null || true)
    [[ "$state" != idle ]] || break
    sleep 0.2
  done
  if [[ "$state" != idle ]]; then
    say "node $host not idle after $timeout_s s (sinfo says '${state:-nothing}'); logs in $dir/log"
    scontrol show node "$host" >&2 || true
    exit 1
  fi
  trap - EXIT
  say "cluster up in $(($(date +%s%N) / 1000000 - started_ms)) ms: node $host idle, slurmctld on 127.0.0.1:$ctld_port, slurmd on :$slurmd_port"
  echo "export SLURM_CONF=$(printf '%q' "$SLURM_CONF")"
}

case "$cmd" in
  start) start ;;
  stop)
    [[ -d "$dir" ]] || { say "no folder $dir"; exit 1; }
    dir=$(cd "$dir" && pwd)
    stop_all ;;
  *) usage ;;
esac
