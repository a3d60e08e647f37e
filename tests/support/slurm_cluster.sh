#!/usr/bin/env bash
# A real one-node Slurm cluster on this machine, for the tests of
# `validate campaign --launcher slurm` (validate/tests/test_slurm_launcher.py)
# and for trying the launcher by hand. Installs nothing: Debian's slurm-wlm
# and munge come from tests/install_dependencies.sh. Needs root (slurmd
# starts the jobs as their users).
#
#   bash tests/support/slurm_cluster.sh start [DIR]   start it; prints `export SLURM_CONF=...`
#   bash tests/support/slurm_cluster.sh stop DIR      stop what `start DIR` started
#   bash tests/support/slurm_cluster.sh run -- CMD... start, run CMD with SLURM_CONF set,
#                                                     stop (also when CMD fails or is killed)
#
# Everything lives in DIR (default: a new /tmp/sphsw-slurm.XXXXXX): slurm.conf,
# its own munged (key, socket: slurm.conf's AuthInfo points at it, so any
# system munged is left alone), slurmctld's state, slurmd's spool, the logs
# and pids. The ports are free ones picked at start, so clusters of
# concurrent test sessions do not meet. The node is this machine
# (NodeName=localhost, CPUs = nproc, RealMemory = MemTotal less 10 %),
# partition debug; no accounting (no slurmdbd: sacct has nothing; the
# launcher reads scontrol and squeue).
set -euo pipefail

need() {
  for p in "$@"; do
    command -v "$p" >/dev/null 2>&1 || {
      echo "slurm_cluster: $p not found: install slurm-wlm and munge (bash tests/install_dependencies.sh)" >&2
      exit 3
    }
  done
}

free_port() {
  /usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}

stop() {
  local dir=$1
  [ -d "$dir" ] || return 0
  local name pid
  for name in slurmd slurmctld munged; do
    [ -s "$dir/$name.pid" ] || continue
    pid=$(cat "$dir/$name.pid")
    # only the daemon this cluster started (its pid file), by its id
    if kill -0 "$pid" 2>/dev/null; then
      kill -TERM "$pid" 2>/dev/null || true
      for _ in $(seq 1 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
      kill -0 "$pid" 2>/dev/null && kill -KILL "$pid" 2>/dev/null || true
    fi
    rm -f "$dir/$name.pid"
  done
}

start() {
  local dir=${1:-}
  need munged slurmctld slurmd sinfo sbatch squeue scontrol
  [ "$(id -u)" -eq 0 ] || { echo "slurm_cluster: needs root (slurmd, SlurmUser=root)" >&2; exit 3; }
  if [ -z "$dir" ]; then
    dir=$(mktemp -d /tmp/sphsw-slurm.XXXXXX)
  fi
  mkdir -p "$dir"
  dir=$(cd "$dir" && pwd)
  chmod 700 "$dir"
  mkdir -p "$dir/state" "$dir/spool" "$dir/munge"
  chmod 700 "$dir/munge"
  # on a failed start, stop what did start
  trap 'stop "$dir"' ERR

  # munge: a key of its own, made here
  if [ ! -s "$dir/munge/munge.key" ]; then
    if command -v mungekey >/dev/null 2>&1; then
      mungekey --create --keyfile="$dir/munge/munge.key" --force
    else
      dd if=/dev/urandom of="$dir/munge/munge.key" bs=1 count=1024 status=none
    fi
    chmod 600 "$dir/munge/munge.key"
  fi
  munged --force --key-file="$dir/munge/munge.key" --socket="$dir/munge/munge.socket" \
    --pid-file="$dir/munged.pid" --log-file="$dir/munged.log" --seed-file="$dir/munge/seed"

  local cpus mem_mb ctld_port slurmd_port
  cpus=$(nproc)
  mem_mb=$(awk '/^MemTotal:/ {printf "%d", $2 / 1024 * 0.9}' /proc/meminfo)
  ctld_port=$(free_port)
  slurmd_port=$(free_port)
  while [ "$slurmd_port" = "$ctld_port" ]; do slurmd_port=$(free_port); done
  cat > "$dir/slurm.conf" <<EOF
# written by tests/support/slurm_cluster.sh
ClusterName=sphsw-test
SlurmctldHost=localhost
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$dir/munge/munge.socket
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool/%n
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
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
JobAcctGatherType=jobacct_gather/none
MpiDefault=none
ReturnToService=2
SchedulerType=sched/backfill
MinJobAge=300
KillWait=5
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
  export SLURM_CONF="$dir/slurm.conf"
  slurmctld -c -f "$SLURM_CONF"
  slurmd -f "$SLURM_CONF" -N localhost

  local state=""
  for _ in $(seq 1 300); do
    state=$(sinfo -h -N -o %t 2>/dev/null | head -1 || true)
    [ "$state" = "idle" ] && break
    sleep 0.2
  done
  if [ "$state" != "idle" ]; then
    echo "slurm_cluster: the node did not come up idle (sinfo: '${state}'); logs in $dir:" >&2
    tail -n 5 "$dir/slurmctld.log" "$dir/slurmd.log" >&2 || true
    stop "$dir"
    exit 1
  fi
  trap - ERR
  echo "export SLURM_CONF=$SLURM_CONF"
}

case "${1:-}" in
  start)
    start "${2:-}"
    ;;
  stop)
    [ -n "${2:-}" ] || { echo "usage: $0 stop DIR" >&2; exit 2; }
    stop "$2"
    ;;
  run)
    shift
    [ "${1:-}" = "--" ] && shift
    [ $# -gt 0 ] || { echo "usage: $0 run -- CMD..." >&2; exit 2; }
    dir=$(mktemp -d /tmp/sphsw-slurm.XXXXXX)
    trap 'stop "$dir"; rm -rf "$dir"' EXIT
    trap 'exit 130' INT TERM HUP
    conf_line=$(start "$dir") || exit 1
    eval "$conf_line"
    status=0
    "$@" || status=$?
    exit $status
    ;;
  *)
    echo "usage: $0 start [DIR] | stop DIR | run -- CMD..." >&2
    exit 2
    ;;
esac
