#!/usr/bin/env bash
# A private single-node Slurm cluster (munged, slurmctld, slurmd) in one folder,
# for the sweep tests. Run as root (slurmd starts jobs as their user).
#   bash scripts/slurm/cluster.sh start DIR   # prints nothing on success; DIR/env sets SLURM_CONF
#   bash scripts/slurm/cluster.sh stop DIR    # stops the daemons it started (by their pid files)
# The configuration is scripts/slurm/slurm.conf.in; the daemons use free TCP
# ports on 127.0.0.1 and their own munge key and socket, so a system Slurm or
# munge, or a second cluster of this script, is not disturbed. When a daemon
# does not come up, start prints its log and exits 1.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
cmd=${1:-}
dir=${2:-}
if [ -z "$cmd" ] || [ -z "$dir" ]; then
  echo "usage: cluster.sh start|stop DIR" >&2
  exit 2
fi

free_port() {
  python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}

show_logs() {
  for f in "$dir"/munge/munged.log "$dir"/slurmctld.log "$dir"/slurmd.log "$dir"/slurmctld.out "$dir"/slurmd.out; do
    if [ -s "$f" ]; then
      echo "---- $f" >&2
      tail -n 40 "$f" >&2
    fi
  done
}

stop_pidfile() {
  local f=$1
  [ -s "$f" ] || return 0
  local pid
  pid=$(cat "$f")
  if kill -0 "$pid" 2>/dev/null; then
    kill "$pid" 2>/dev/null || true
    for _ in $(seq 50); do
      kill -0 "$pid" 2>/dev/null || break
      sleep 0.1
    done
    kill -9 "$pid" 2>/dev/null || true
  fi
  rm -f "$f"
}

case "$cmd" in
  start)
    for exe in munged slurmctld slurmd sbatch squeue scontrol; do
      if ! command -v "$exe" >/dev/null; then
        echo "cluster.sh: $exe not installed (scripts/install-deps.sh installs slurm-wlm and munge)" >&2
        exit 1
      fi
    done
    mkdir -p "$dir"/munge "$dir"/state "$dir"/spool
    dir=$(cd "$dir" && pwd)
    chmod 700 "$dir"/munge
    host=$(hostname -s)
    cpus=$(nproc)
    user=$(id -un)
    dd if=/dev/urandom of="$dir"/munge/munge.key bs=1024 count=1 status=none
    chmod 400 "$dir"/munge/munge.key
    ctld_port=$(free_port)
    slurmd_port=$(free_port)
    while [ "$slurmd_port" = "$ctld_port" ]; do slurmd_port=$(free_port); done
    sed -e "s|@DIR@|$dir|g" -e "s|@HOST@|$host|g" -e "s|@NODE@|$host|g" -e "s|@CPUS@|$cpus|g" \
        -e "s|@USER@|$user|g" -e "s|@PARTITION@|sca|g" \
        -e "s|@CTLD_PORT@|$ctld_port|g" -e "s|@SLURMD_PORT@|$slurmd_port|g" \
        "$here"/slurm.conf.in > "$dir"/slurm.conf
    printf 'export SLURM_CONF=%s/slurm.conf\n' "$dir" > "$dir"/env
    export SLURM_CONF="$dir"/slurm.conf
    munged --force --socket="$dir"/munge/munge.socket --key-file="$dir"/munge/munge.key \
      --pid-file="$dir"/munge/munged.pid --log-file="$dir"/munge/munged.log --seed-file="$dir"/munge/munged.seed
    # Foreground daemons in the background: their pids are ours to stop.
    slurmctld -D -i -f "$dir"/slurm.conf > "$dir"/slurmctld.out 2>&1 &
    echo $! > "$dir"/slurmctld.pid.own
    slurmd -D -f "$dir"/slurm.conf -N "$host" > "$dir"/slurmd.out 2>&1 &
    echo $! > "$dir"/slurmd.pid.own
    for _ in $(seq 300); do
      state=$(sinfo -h -N -o '%T' 2>/dev/null | head -n1 || true)
      if [ "$state" = "idle" ]; then exit 0; fi
      for p in slurmctld slurmd; do
        if ! kill -0 "$(cat "$dir"/$p.pid.own)" 2>/dev/null; then
          echo "cluster.sh: $p exited during start-up" >&2
          show_logs
          exit 1
        fi
      done
      sleep 0.2
    done
    echo "cluster.sh: the node did not become idle within 60 s (state: '${state:-none}')" >&2
    show_logs
    exit 1
    ;;
  stop)
    [ -d "$dir" ] || exit 0
    stop_pidfile "$dir"/slurmd.pid.own
    stop_pidfile "$dir"/slurmctld.pid.own
    stop_pidfile "$dir"/munge/munged.pid
    ;;
  logs)
    show_logs
    ;;
  *)
    echo "usage: cluster.sh start|stop|logs DIR" >&2
    exit 2
    ;;
esac
