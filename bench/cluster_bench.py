"""`deploy/bench.sh cluster`: one sweep of more than 1000 runs locally (2 jobs) and on Dask
clusters of 2 workers (on this machine; in two network namespaces; one worker killed halfway),
each result set compared with the local one (docs/cluster/README.md has the numbers).

  /usr/bin/python3 bench/cluster_bench.py BUILD_BIN OUT_DIR [--no-netns]

Prints, per case, the wall time, the overhead per task against the local pool, and whether
sweep.csv, scenario.yaml and sweep.json (less its wall_time_s) are identical to the local ones.
The namespaces (deploy/netns.sh, prefix auvsimcl) need root; they are removed at the end.
"""

import argparse
import glob
import json
import os
import re
import resource
import socket
import subprocess
import sys
import threading
import time

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir)
CLUSTER_SH = os.path.join(ROOT, "deploy", "cluster.sh")
NETNS_SH = os.path.join(ROOT, "deploy", "netns.sh")
SCENARIO = os.path.join(ROOT, "deploy", "scenarios", "prism_forward.yaml")
# 133 points (50 + 25 + 24 + 34) x 2 policies x 4 seeds = 1064 runs of the scenario's 100 s.
AXES = ["--loss", "0:0.98:0.02", "--delay-ms", "0:6000:250", "--period-s", "0.25:6:0.25",
        "--burst", "1:100:3", "--seeds", "4"]
PREFIX = "auvsimcl"


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def read(path):
    with open(path, encoding="utf-8") as f:
        return f.read()


def same_as(local, other):
    def doc(d):
        j = json.loads(read(os.path.join(d, "sweep.json")))
        j.pop("wall_time_s")
        return j
    return (read(os.path.join(local, "sweep.csv")) == read(os.path.join(other, "sweep.csv"))
            and read(os.path.join(local, "scenario.yaml")) ==
            read(os.path.join(other, "scenario.yaml")) and doc(local) == doc(other))


def children_cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def cluster_cpu(state):
    """User + system CPU (s) of the scheduler and the workers themselves (not their children)."""
    total = 0.0
    for f in glob.glob(os.path.join(state, "*.pid")):
        try:
            with open(f"/proc/{read(f).strip()}/stat", encoding="ascii") as st:
                fields = st.read().rsplit(")", 1)[1].split()
            total += (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
        except OSError:
            pass
    return total


def sweep(binary, out, extra=(), prefix=(), on_start=None):
    """Runs the sweep; returns (wall s, runs, the cluster client's summary line, CPU s of the
    sweep command and everything it waited for: the local pool, or the client)."""
    cmd = [*prefix, binary, "sweep", SCENARIO, *AXES, "--out", out, "-q", *extra]
    cpu0 = children_cpu()
    t0 = time.monotonic()
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if on_start:
        on_start(p)
    stdout, stderr = p.communicate()
    wall = time.monotonic() - t0
    if p.returncode != 0:
        sys.exit(f"sweep failed ({p.returncode}): {' '.join(cmd)}\n{stderr}")
    runs = int(re.search(r"^(\d+) runs of", stdout, re.M).group(1))
    client = re.search(r"^cluster: .*$", stderr, re.M)
    return wall, runs, client.group(0) if client else "", children_cpu() - cpu0


def cluster(action, state, *extra):
    out = subprocess.run([CLUSTER_SH, action, "--dir", state, *extra], capture_output=True,
                         text=True, timeout=300, check=False)
    if out.returncode != 0:
        sys.exit(f"cluster.sh {action} failed: {out.stderr}")
    return out.stdout.strip().splitlines()[-1] if out.stdout.strip() else ""


def kill_worker_halfway(out_dir, state, total, report):
    """Waits until half the runs are in the store, then SIGKILLs worker 1."""
    def watch():
        path = os.path.join(out_dir, "runs.jsonl")
        while True:
            try:
                done = len(read(path).splitlines()) - 1
            except OSError:
                done = 0
            if done >= total // 2:
                pid = int(read(os.path.join(state, "worker-1.pid")))
                os.kill(pid, 9)
                report.update(killed_at=done, pid=pid)
                return
            time.sleep(0.05)
    t = threading.Thread(target=watch, daemon=True)
    t.start()
    return t


def main():
    p = argparse.ArgumentParser()
    p.add_argument("bin")
    p.add_argument("out")
    p.add_argument("--no-netns", action="store_true")
    a = p.parse_args()
    binary = os.path.abspath(os.path.join(a.bin, "auvsim"))
    out = os.path.abspath(a.out)
    os.makedirs(out, exist_ok=True)
    lines = []

    def say(text):
        print(text, flush=True)
        lines.append(text)

    say(f"load average before: {read('/proc/loadavg').split()[:3]}")
    local = os.path.join(out, "local")
    wall_l, runs, _, cpu_l = sweep(binary, local, ["--jobs", "2"])
    say(f"local, 2 jobs: {runs} runs in {wall_l:.1f} s wall ({1e3 * wall_l * 2 / runs:.1f} ms "
        f"per run per job), {1e3 * cpu_l / runs:.1f} ms CPU per run")

    def report(name, wall, client, d, cpu_client=None, cpu_dask=None):
        line = (f"{name}: {runs} runs in {wall:.1f} s wall "
                f"({1e3 * (wall - wall_l) * 2 / runs:+.1f} ms per task against the local pool)")
        if cpu_dask is not None:
            served = float(re.search(r"\(([0-9.]+) ms CPU\)", client).group(1))
            total = cpu_client + cpu_dask + served * runs / 1e3
            line += (f"; CPU per task {1e3 * total / runs:.1f} ms (auvsim task --serve "
                     f"{served:.1f}, Dask scheduler and workers {1e3 * cpu_dask / runs:.1f}, "
                     f"sweep command and client {1e3 * cpu_client / runs:.1f}) against "
                     f"{1e3 * cpu_l / runs:.1f} ms a run in the local pool: "
                     f"{1e3 * (total - cpu_l) / runs:+.1f} ms")
        say(line + f"; identical to local: {same_as(local, d)}\n  {client}")

    port = free_port()
    state = os.path.join(out, "cluster-state")
    addr = cluster("start", state, "--workers", "2", "--port", str(port), "--path", a.bin)
    try:
        d = os.path.join(out, "cluster")
        dask0 = cluster_cpu(state)
        wall, _, client, cpu_c = sweep(binary, d, ["--cluster", addr, "--worker-auvsim", binary])
        report("Dask, 2 workers on this machine", wall, client, d, cpu_c,
               cluster_cpu(state) - dask0)
    finally:
        cluster("stop", state)

    port = free_port()
    addr = cluster("start", state, "--workers", "2", "--port", str(port), "--path", a.bin)
    killed = {}
    try:
        d = os.path.join(out, "cluster_killed")
        wall, _, client, _ = sweep(
            binary, d, ["--cluster", addr, "--worker-auvsim", binary],
            on_start=lambda proc: kill_worker_halfway(d, state, runs, killed))
        report(f"Dask, 2 workers, worker 1 (pid {killed.get('pid')}) SIGKILLed after "
               f"{killed.get('killed_at')} of {runs} runs", wall, client, d)
        log = read(os.path.join(state, "scheduler.log"))
        say("  scheduler log: " + "; ".join(
            sorted({m.group(0) for m in re.finditer(r"Remove worker[^\n]*", log)})[:2]))
    finally:
        cluster("stop", state)

    if a.no_netns:
        return 0
    subprocess.run([NETNS_SH, "up", "3", PREFIX], check=True, capture_output=True)
    try:
        hosts = os.path.join(out, "hosts.txt")
        with open(hosts, "w", encoding="utf-8") as f:
            f.write(f"scheduler 10.251.0.1 ip netns exec {PREFIX}-h1\n"
                    f"worker 10.251.0.2 ip netns exec {PREFIX}-h2\n"
                    f"worker 10.251.0.3 ip netns exec {PREFIX}-h3\n")
        addr = cluster("start", state, "--hosts", hosts, "--port", "8786", "--path", a.bin)
        try:
            d = os.path.join(out, "cluster_netns")
            dask0 = cluster_cpu(state)
            wall, _, client, cpu_c = sweep(binary, d,
                                           ["--cluster", addr, "--worker-auvsim", binary],
                                           prefix=["ip", "netns", "exec", f"{PREFIX}-h1"])
            report(f"Dask, scheduler and client in {PREFIX}-h1, a worker in each of "
                   f"{PREFIX}-h2 and -h3 (veth + bridge)", wall, client, d, cpu_c,
                   cluster_cpu(state) - dask0)
        finally:
            cluster("stop", state)
    finally:
        subprocess.run([NETNS_SH, "down", "3", PREFIX], check=False)
    say(f"load average after: {read('/proc/loadavg').split()[:3]}")
    with open(os.path.join(out, "cluster.txt"), "w", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
