#!/usr/bin/env python3
"""Start-up time of `auvsim run` against the number of agents, DDS-Security on (the default)
and off (--insecure), with every other option at its default: per run the time until every
process was ready, how many participants each agent discovered (with security, each one a
handshake), the deadline misses and the mean CPU per agent. Prints a Markdown table.

Usage: startup_table.py AUVSIM OUT_DIR [--specs N:EXCHANGE_HZ:TRUTH_HZ ...] [--seconds S]
                        [--repeat K]
"""
import argparse
import glob
import json
import os
import subprocess
import sys
import time


def run_case(auvsim, out, n, rate, truth, seconds, secure, k):
    scen = os.path.join(out, f"scale_{n}_{rate}hz.yaml")
    if not os.path.exists(scen):
        subprocess.run([auvsim, "scenario", "scale", str(n), "--exchange-hz", str(rate),
                        "--truth-hz", str(truth), "--duration", str(seconds), "--out", scen],
                       check=True, stdout=subprocess.DEVNULL)
    tag = f"{n}_{rate}hz_{'secure' if secure else 'insecure'}_{k}"
    d = os.path.join(out, tag)
    args = [auvsim, "run", scen, "--out", d, "-q"] + ([] if secure else ["--insecure"])
    load = open("/proc/loadavg").read().split()[0]
    t0 = time.monotonic()
    with open(d + ".out", "w") as f:
        rc = subprocess.run(args, stdout=f, stderr=subprocess.STDOUT).returncode
    wall = time.monotonic() - t0
    row = {"n": n, "rate": rate, "secure": secure, "rc": rc, "wall_s": wall, "load": load}
    try:
        s = json.load(open(os.path.join(d, "summary.json")))
    except (OSError, ValueError):
        return row
    row["startup_s"] = s.get("launcher", {}).get("startup_s")
    row["restarts"] = len(s.get("launcher", {}).get("startup_restarts", [])) + \
        len(s.get("launcher", {}).get("startup_crash_restarts", []))
    row["rejoins"] = len(s.get("launcher", {}).get("startup_rejoins", []))
    row["miss"] = s.get("saturation", {}).get("miss_rate")
    cpu = [p["cpu_s"] for p in s.get("processes", []) if p["name"].startswith("auv_agent")]
    row["cpu_agent"] = sum(cpu) / len(cpu) / seconds if cpu else None
    disc = []
    for f in glob.glob(os.path.join(d, "logs", "agent_*_stats.json")):
        try:
            disc.append(json.load(open(f)).get("participants_discovered", 0))
        except (OSError, ValueError):
            pass
    row["discovered"] = (min(disc), max(disc)) if disc else None
    return row


def fmt(x, spec):
    return "-" if x is None else format(x, spec)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("auvsim")
    p.add_argument("out")
    p.add_argument("--specs", nargs="+",
                   default=["6:100:10", "24:100:10", "48:100:10", "100:10:2", "250:1:1"])
    p.add_argument("--seconds", type=float, default=20.0)
    p.add_argument("--repeat", type=int, default=1)
    p.add_argument("--kinds", default="secure,insecure")
    a = p.parse_args()
    os.makedirs(a.out, exist_ok=True)
    print("| agents | exchange | security | exit | ready after (s) | restarts | rejoins | participants "
          "an agent discovered | deadline misses | CPU per agent | load before |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    rows = []
    for spec in a.specs:
        n, rate, truth = (int(float(x)) if i == 0 else float(x) for i, x in enumerate(spec.split(":")))
        rate_s = f"{rate:g}"
        for kind in a.kinds.split(","):
            for k in range(a.repeat):
                r = run_case(a.auvsim, a.out, n, rate_s, f"{truth:g}", a.seconds, kind == "secure", k)
                rows.append(r)
                disc = r.get("discovered")
                disc_s = "-" if disc is None else "%d..%d" % disc
                miss = r.get("miss")
                miss_s = "-" if miss is None else "%.3f %%" % (100 * miss)
                cpu = r.get("cpu_agent")
                cpu_s = "-" if cpu is None else "%.1f %%" % (100 * cpu)
                print("| %d | %s Hz | %s | %d | %s | %s | %s | %s | %s | %s | %s |" % (
                    n, rate_s, "on" if r["secure"] else "off", r["rc"],
                    fmt(r.get("startup_s"), ".1f"), fmt(r.get("restarts"), "d"),
                    fmt(r.get("rejoins"), "d"), disc_s, miss_s,
                    cpu_s, r["load"]), flush=True)
    json.dump(rows, open(os.path.join(a.out, "startup.json"), "w"), indent=1)
    return 0 if all(r["rc"] == 0 for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
