"""What the live view costs (deploy/bench.sh view; docs/view/README.md "Measured"): real
`auvsim run`s (--insecure, real time) without --view, with --view and no client, with --view
and one client subscribed to every channel (tests/integration/view/foxglove_client.py), and,
at 6 vehicles, with that client and the hostile clients of the test besides
(hostile_clients.py). Per run: the formation monitor's CPU time and the view thread's (the
server's thread is named auvsim-view), both from /proc sampled every 0.1 s until the process
ends; the monitor's peak resident memory; the agents' deadline-miss rate (summary.json); what
the client received. CPU time, not wall time, so it holds on a busy machine.

  /usr/bin/python3 bench/view_bench.py AUVSIM OUT_DIR [--seconds S] [--vehicles 6,100]
"""

import argparse
import asyncio
import json
import os
import subprocess
import sys

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir))
sys.path.insert(0, os.path.join(ROOT, "tests", "integration", "view"))
import hostile_clients  # noqa: E402
import procs  # noqa: E402
from foxglove_client import FoxgloveClient  # noqa: E402

async def sample(proc, run_dir, out):
    """The monitor's and the view thread's CPU, and the monitor's peak RSS, until it ends."""
    pid = None
    while proc.returncode is None:
        pid = pid or procs.monitor_pid(run_dir)
        if pid:
            total = procs.cpu_s("/proc/%d/stat" % pid)
            if total is not None:
                out["monitor_cpu_s"] = total
            try:
                for tid in os.listdir("/proc/%d/task" % pid):
                    with open("/proc/%d/task/%s/comm" % (pid, tid)) as f:
                        if f.read().strip() == "auvsim-view":
                            v = procs.cpu_s("/proc/%d/task/%s/stat" % (pid, tid))
                            out["view_thread_cpu_s"] = v if v is not None else out.get(
                                "view_thread_cpu_s")
                with open("/proc/%d/status" % pid) as f:
                    for line in f:
                        if line.startswith("VmRSS:"):
                            out["monitor_rss_max_mb"] = max(out.get("monitor_rss_max_mb", 0),
                                                            int(line.split()[1]) / 1024)
            except OSError:
                pass
        await asyncio.sleep(0.1)


async def one_run(auvsim, scenario, run_dir, seconds, mode):
    args = [auvsim, "run", scenario, "--duration", str(seconds), "--insecure", "-q", "--out",
            run_dir, "--startup-timeout", "300"]
    if mode != "no view":
        args += ["--view", "0"]
    log = open(run_dir + ".log", "w")
    proc = await asyncio.create_subprocess_exec(*args, stdout=log, stderr=subprocess.STDOUT)
    numbers = {"mode": mode}
    sampler = asyncio.ensure_future(sample(proc, run_dir, numbers))
    client = task = None
    if mode in ("one client", "client + hostile"):
        info = os.path.join(run_dir, "view.json")
        while not os.path.exists(info) and proc.returncode is None:
            await asyncio.sleep(0.1)
        with open(info) as f:
            port = json.load(f)["port"]
        client = FoxgloveClient("ws://127.0.0.1:%d/" % port, validate=False)
        task = asyncio.ensure_future(client.run())
        if mode == "client + hostile":
            while (client.time_ns or 0) < 5e9 and proc.returncode is None:
                await asyncio.sleep(0.1)
            attack = await hostile_clients.attack(port, client)
            attack.pop("never_reads", None)
            numbers["hostile"] = attack
    numbers["rc"] = await proc.wait()
    log.close()
    await sampler
    if task is not None:
        await asyncio.wait_for(task, 30)
        numbers["client_messages"] = len(client.messages)
        numbers["client_mb"] = round(client.bytes / 1e6, 2)
    with open(os.path.join(run_dir, "summary.json")) as f:
        s = json.load(f)
    numbers["miss_rate_pct"] = round(100 * s["saturation"]["miss_rate"], 3)
    numbers["complete"] = s.get("complete")
    return numbers


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("auvsim")
    ap.add_argument("out")
    ap.add_argument("--seconds", type=float, default=60.0)
    ap.add_argument("--vehicles", default="6,100")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    rows = []
    for n in [int(v) for v in a.vehicles.split(",")]:
        if n == 6:
            scenario = os.path.join(ROOT, "deploy", "scenarios", "prism_forward.yaml")
            modes = ["no view", "view, no client", "one client", "client + hostile"]
        else:
            scenario = os.path.join(a.out, "scale_%d.yaml" % n)
            subprocess.run([a.auvsim, "scenario", "scale", str(n), "--exchange-hz", "10",
                            "--truth-hz", "2", "--duration", str(a.seconds), "--out", scenario],
                           check=True, stdout=subprocess.DEVNULL)
            modes = ["no view", "view, no client", "one client"]
        for mode in modes:
            with open("/proc/loadavg") as f:
                load = " ".join(f.read().split()[:3])
            run_dir = os.path.join(a.out, "view_%d_%s" % (n, mode.replace(" ", "_").replace(",", "")))
            r = asyncio.run(one_run(a.auvsim, scenario, run_dir, a.seconds, mode))
            r.update({"vehicles": n, "load_before": load})
            rows.append(r)
            print(json.dumps(r), flush=True)
    with open(os.path.join(a.out, "view_bench.json"), "w") as f:
        json.dump(rows, f, indent=2)
    print("\n%-9s %-18s %10s %10s %9s %9s %10s %s" % ("vehicles", "mode", "monitor s", "view s",
                                                     "RSS MB", "misses %", "messages", "load"))
    for r in rows:
        print("%-9d %-18s %10.2f %10s %9.1f %9.3f %10s %s" % (
            r["vehicles"], r["mode"], r.get("monitor_cpu_s", float("nan")),
            "%.2f" % r["view_thread_cpu_s"] if "view_thread_cpu_s" in r else "-",
            r.get("monitor_rss_max_mb", float("nan")), r["miss_rate_pct"],
            r.get("client_messages", "-"), r["load_before"]))


if __name__ == "__main__":
    main()
