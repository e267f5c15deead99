#!/usr/bin/env python3
"""Plots of the shared-medium sweep (docs/medium/README.md) from its CSV files.

Usage: /usr/bin/python3 docs/medium/plot_medium.py [DIR]   (DIR: where the sweep_*.csv are and
the PNGs go; default this file's directory). Reads the sweep_medium.csv format written by
`auvsim sweep SCENARIO --medium ...` (one row per run) and averages over seeds.
"""
import csv
import os
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def mean_by(rows, key, value):
    """{key tuple: mean of value over the rows with that key}."""
    acc = defaultdict(list)
    for r in rows:
        acc[key(r)].append(float(r[value]))
    return {k: sum(v) / len(v) for k, v in acc.items()}


def plot_axis(rows, axis, xlabel, out, title):
    profiles = sorted({r["profile"] for r in rows})
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2))
    rms = mean_by(rows, lambda r: (r["profile"], r["policy"], float(r[axis])), "worst_pair_rms_m")
    upd = mean_by(rows, lambda r: (r["profile"], float(r[axis])), "update_interval_mean_s")
    for i, p in enumerate(profiles):
        color = f"C{i}"
        for policy, style in (("hold", "-"), ("predict", "--")):
            pts = sorted((x, y) for (pp, pol, x), y in rms.items() if pp == p and pol == policy)
            if pts:
                ax1.plot(*zip(*pts), style, marker="o", color=color, label=f"{p} {policy}")
        pts = sorted((x, y) for (pp, x), y in upd.items() if pp == p)
        ax2.plot(*zip(*pts), marker="o", color=color, label=p)
    ax1.axhline(2.0, color="k", lw=0.8, ls=":")
    ax1.set_yscale("log")
    ax1.set_xlabel(xlabel)
    ax1.set_ylabel("worst pair error RMS (m), t >= 30 s")
    ax1.legend(fontsize=7)
    ax2.axhline(1.75, color="k", lw=0.8, ls=":", label="hold fails above 1.75 s (ideal link)")
    ax2.set_xlabel(xlabel)
    ax2.set_ylabel("per-follower update interval (s)")
    ax2.set_yscale("log")
    ax2.legend(fontsize=7)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def main():
    d = sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.abspath(__file__))
    vehicles = read(os.path.join(d, "sweep_vehicles.csv"))
    plot_axis(vehicles, "vehicles", "vehicles sharing the channel",
              os.path.join(d, "medium_vehicles.png"),
              "prism_forward, shared medium: more vehicles, longer turns")
    slots = [r for r in read(os.path.join(d, "sweep_slots.csv")) if float(r["slot_s"]) > 0]
    plot_axis(slots, "slot_s", "TDMA slot length (s), 6 vehicles",
              os.path.join(d, "medium_slots.png"),
              "prism_forward, TDMA: slot = airtime + guard")
    print("wrote", os.path.join(d, "medium_vehicles.png"), os.path.join(d, "medium_slots.png"))


if __name__ == "__main__":
    main()
