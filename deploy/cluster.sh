#!/usr/bin/env bash
# A Dask cluster for `auvsim sweep|design --cluster ADDR` (docs/cluster/README.md): a scheduler
# and workers on this machine, or on the hosts of a hosts file; stopped cleanly.
#
#   deploy/cluster.sh start [--workers N] [--port P] [--dir DIR] [--path BIN_DIR] [--hosts FILE]
#   deploy/cluster.sh stop  [--port P] [--dir DIR]
#   deploy/cluster.sh status [--port P] [--dir DIR]
#
# start prints the scheduler's address (tcp://HOST:P, also in DIR/address) once every worker
# has joined. Defaults: 2 workers, port 8786, DIR = ${TMPDIR:-/tmp}/auvsim-cluster-P (pid files
# and logs), the workers' PATH led by BIN_DIR (default: this checkout's build/bin), so that
# `auvsim` there is the one they run. Each worker is one process with one thread and no nanny:
# a worker killed stays dead and the scheduler gives its runs to the others.
#
# A hosts file has one line per process, `ROLE ADDRESS COMMAND...` (ROLE scheduler or worker;
# exactly one scheduler line; COMMAND runs the process on that host, empty for this machine):
#   scheduler 10.251.0.1 ip netns exec auvsim-h1
#   worker    10.251.0.2 ip netns exec auvsim-h2
#   worker    10.251.0.3 ip netns exec auvsim-h3
# (ssh works too, `worker 192.0.2.7 ssh -tt user@host`: the host then needs Debian's
# python3-distributed and the same auvsim build; stop ends ssh, and -tt ends the remote side.)
set -euo pipefail
cd "$(dirname "$0")/.."
PY=/usr/bin/python3
[[ -x $PY ]] || PY=python3

usage() {
  sed -n '2,9p' "$0" | sed 's/^# \{0,1\}//' >&2
  exit 2
}
[[ $# -ge 1 ]] || usage
action="$1"
shift
workers=2
port=8786
dir=""
bin_dir="$PWD/build/bin"
hosts=""
while (($#)); do
  case "$1" in
    --workers) workers="$2"; shift ;;
    --port) port="$2"; shift ;;
    --dir) dir="$2"; shift ;;
    --path) bin_dir="$2"; shift ;;
    --hosts) hosts="$2"; shift ;;
    *) echo "cluster.sh: unknown option '$1'" >&2; usage ;;
  esac
  shift
done
[[ "$workers" =~ ^[0-9]+$ && "$workers" -ge 1 && "$workers" -le 256 ]] || {
  echo "cluster.sh: --workers must be 1..256, got '$workers'" >&2
  exit 2
}
[[ "$port" =~ ^[0-9]+$ && "$port" -ge 1024 && "$port" -le 65535 ]] || {
  echo "cluster.sh: --port must be 1024..65535, got '$port'" >&2
  exit 2
}
dir="${dir:-${TMPDIR:-/tmp}/auvsim-cluster-$port}"

alive() { [[ -f "$1" ]] && kill -0 "$(cat "$1")" 2>/dev/null; }

stop() {
  local f pid any=0
  shopt -s nullglob
  for f in "$dir"/worker-*.pid "$dir"/scheduler.pid; do  # the workers first
    pid="$(cat "$f")"
    if kill -0 "$pid" 2>/dev/null; then
      kill -TERM "$pid" 2>/dev/null || true
      any=1
    fi
  done
  if ((any)); then
    for _ in $(seq 50); do  # up to 5 s for an orderly stop, then SIGKILL
      any=0
      for f in "$dir"/worker-*.pid "$dir"/scheduler.pid; do alive "$f" && any=1; done
      ((any)) || break
      sleep 0.1
    done
    for f in "$dir"/worker-*.pid "$dir"/scheduler.pid; do
      alive "$f" && kill -KILL "$(cat "$f")" 2>/dev/null || true
    done
  fi
  rm -f "$dir"/*.pid "$dir"/address
}

# Runs the rest of the line in the background as host command + program; records its pid.
launch() {
  local pidfile="$1" log="$2"
  shift 2
  "$@" >"$log" 2>&1 &
  echo $! >"$pidfile"
}

# Waits until `n` workers have joined the scheduler at `addr`, from where `cmd` runs.
wait_workers() {
  local addr="$1" n="$2"
  shift 2
  "$@" env PYTHONWARNINGS=ignore "$PY" - "$addr" "$n" <<'PY'
import sys, time
from distributed import Client
addr, n = sys.argv[1], int(sys.argv[2])
deadline = time.monotonic() + 60
while True:
    try:
        c = Client(addr, timeout=5)
        break
    except OSError:
        if time.monotonic() > deadline:
            sys.exit(f"cluster.sh: the scheduler at {addr} did not answer within 60 s")
        time.sleep(0.3)
try:
    c.wait_for_workers(n, timeout=60)
except Exception:
    sys.exit(f"cluster.sh: {len(c.scheduler_info()['workers'])} of {n} workers joined {addr}")
c.close()
PY
}

start() {
  mkdir -p "$dir"
  if alive "$dir/scheduler.pid"; then
    echo "cluster.sh: a cluster already runs from $dir (stop it first)" >&2
    exit 1
  fi
  trap 'stop; exit 1' ERR
  local env_path="$bin_dir:$PATH"
  local sched_addr sched_cmd=() k=0 role addr cmd
  if [[ -z "$hosts" ]]; then
    sched_addr=127.0.0.1
    launch "$dir/scheduler.pid" "$dir/scheduler.log" \
      "$PY" -m distributed.cli.dask_scheduler --host "$sched_addr" --port "$port" --no-dashboard
    for ((k = 1; k <= workers; ++k)); do
      launch "$dir/worker-$k.pid" "$dir/worker-$k.log" env PATH="$env_path" \
        "$PY" -m distributed.cli.dask_worker "tcp://$sched_addr:$port" --host "$sched_addr" \
        --nthreads 1 --nworkers 1 --no-nanny --name "w$k" --local-directory "$dir/w$k" \
        --death-timeout 60
    done
  else
    [[ -r "$hosts" ]] || { echo "cluster.sh: cannot read hosts file $hosts" >&2; exit 2; }
    sched_addr="$(awk '$1 == "scheduler" {print $2}' "$hosts")"
    [[ $(awk '$1 == "scheduler"' "$hosts" | wc -l) -eq 1 ]] || {
      echo "cluster.sh: $hosts: needs exactly one 'scheduler ADDRESS COMMAND...' line" >&2
      exit 2
    }
    read -r -a sched_cmd <<<"$(awk '$1 == "scheduler" {$1 = ""; $2 = ""; print}' "$hosts")"
    launch "$dir/scheduler.pid" "$dir/scheduler.log" "${sched_cmd[@]}" \
      "$PY" -m distributed.cli.dask_scheduler --host "$sched_addr" --port "$port" --no-dashboard
    while read -r role addr cmd; do
      [[ -z "$role" || "$role" == \#* || "$role" == scheduler ]] && continue
      if [[ "$role" != worker || -z "$addr" ]]; then
        echo "cluster.sh: $hosts: '$role $addr $cmd': expected ROLE ADDRESS COMMAND..." >&2
        false
      fi
      k=$((k + 1))
      read -r -a wcmd <<<"$cmd"
      launch "$dir/worker-$k.pid" "$dir/worker-$k.log" "${wcmd[@]}" env PATH="$env_path" \
        "$PY" -m distributed.cli.dask_worker "tcp://$sched_addr:$port" --host "$addr" \
        --nthreads 1 --nworkers 1 --no-nanny --name "w$k-$addr" \
        --local-directory "$dir/w$k" --death-timeout 60
    done <"$hosts"
    workers=$k
  fi
  wait_workers "tcp://$sched_addr:$port" "$workers" "${sched_cmd[@]}"
  trap - ERR
  echo "tcp://$sched_addr:$port" | tee "$dir/address"
}

status() {
  local f
  shopt -s nullglob
  [[ -f "$dir/address" ]] && echo "scheduler $(cat "$dir/address")"
  for f in "$dir"/scheduler.pid "$dir"/worker-*.pid; do
    if alive "$f"; then echo "$(basename "$f" .pid) pid $(cat "$f") running"; else
      echo "$(basename "$f" .pid) stopped"; fi
  done
}

case "$action" in
  start) start ;;
  stop) stop ;;
  status) status ;;
  *) usage ;;
esac
