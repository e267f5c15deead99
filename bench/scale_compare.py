#!/usr/bin/env python3
"""One line of `deploy/bench.sh scale`: a distributed run directory against the in-process run
of the same scenario (`auvsim sim`). Prints start-up, deadline misses, CPU per process kind,
rows of trajectory.csv with an empty cell, and the pairs' RMS error against in-process.

Usage: scale_compare.py RUN_DIR SIM_DIR
"""
import csv
import json
import os
import sys


def load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        sys.exit("scale_compare: %s: %s" % (path, e))


def pair_rms(summary):
    return {v["id"]: v["pair_error"]["rms_m"] for v in summary.get("vehicles", [])
            if v.get("role") == "follower" and v.get("pair_error", {}).get("rms_m") is not None}


def empty_rows(path):
    if not os.path.exists(path):
        return None
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return sum(1 for r in rows[1:] if r and any(c == "" for c in r))


def main(argv):
    if len(argv) != 3:
        sys.exit(__doc__)
    run_dir, sim_dir = argv[1], argv[2]
    run = load(os.path.join(run_dir, "summary.json"))
    sim = load(os.path.join(sim_dir, "summary.json"))
    cpu = {p["name"]: p["cpu_s"] for p in run.get("processes", [])}
    agents = sorted(c for n, c in cpu.items() if n.startswith("auv_agent") and c is not None)
    sat = run.get("saturation", {})
    got, want = pair_rms(run), pair_rms(sim)
    diffs = {i: got[i] - want[i] for i in want if i in got}
    worst = max(diffs, key=lambda i: abs(diffs[i])) if diffs else None
    within = sum(1 for d in diffs.values() if abs(d) <= 0.03)
    launcher = run.get("launcher", {})
    print("   complete %s, %d agents, %s, start-up %.1f s; deadline misses %.3f %% (%d of %d)%s" % (
        run.get("complete"), len(agents),
        "DDS-Security on" if launcher.get("secure") else "insecure",
        launcher.get("startup_s", float("nan")),
        100.0 * sat.get("miss_rate", float("nan")), sat.get("overruns", -1),
        sat.get("deadlines", -1),
        "; problems: " + "; ".join(launcher["problems"]) if launcher.get("problems") else ""))
    if agents and "duration_s" in run:
        print("   CPU over %.0f s of real time: agent mean %.2f s (%.2f .. %.2f), emulator %.2f s, "
              "monitor %.2f s, discovery server %s" % (
                  run["duration_s"] / run["launcher"]["time_scale"], sum(agents) / len(agents),
                  agents[0], agents[-1], cpu.get("link_emulator") or float("nan"),
                  cpu.get("formation_monitor") or float("nan"),
                  "%.2f s" % cpu["discovery_server"] if cpu.get("discovery_server") is not None
                  else "none"))
    truth = run.get("truth", {})
    print("   truth recorded %s of %s (lost %s); rows of trajectory.csv with an empty cell: %s" % (
        truth.get("recorded"), truth.get("published"), truth.get("lost"),
        empty_rows(os.path.join(run_dir, "trajectory.csv"))))
    if worst is None:
        print("   no pair to compare (%d pairs distributed, %d in-process)" % (len(got), len(want)))
        return 0
    f_run, f_sim = run.get("formation", {}), sim.get("formation", {})
    print("   pair RMS against in-process: %d of %d within 3 cm, largest difference %+.4f m "
          "(vehicle %d: %.4f vs %.4f m); worst pair RMS %.3f m vs %.3f m in-process" % (
              within, len(diffs), diffs[worst], worst, got[worst], want[worst],
              f_run.get("worst_pair_rms_m", float("nan")),
              f_sim.get("worst_pair_rms_m", float("nan"))))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
