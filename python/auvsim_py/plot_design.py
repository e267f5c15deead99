#!/usr/bin/env python3
"""Plot of a communication-design search (`auvsim design`): for each modem, the worst pair
error max against the fleet size of every design searched, the hold limit as a line, and the
largest fleet that holds marked.

Usage: /usr/bin/python3 plot_design.py DIR   (DIR holds points.csv and frontier.json; writes
DIR/frontier.png).
"""
import csv
import json
import os
import sys
from collections import defaultdict


def main(argv):
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    d = argv[1]
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    with open(os.path.join(d, "points.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    with open(os.path.join(d, "frontier.json")) as f:
        frontier = {m["modem"]: m for m in json.load(f).get("modems", [])}
    modems = sorted({r["modem"] for r in rows})
    if not modems:
        print("plot_design.py: no points", file=sys.stderr)
        return 1
    fig, axes = plt.subplots(1, len(modems), figsize=(5 * len(modems), 4), squeeze=False)
    for ax, modem in zip(axes[0], modems):
        series = defaultdict(list)
        for r in rows:
            if r["modem"] == modem and not r["error"]:
                series[r["design"]].append((int(r["vehicles"]), float(r["worst_pair_max_m"])))
        # The six frontier designs with the shortest update interval, drawn out; the rest faint.
        best = {p["design"] for p in frontier.get(modem, {}).get("designs", [])[:6]}
        for name, pts in sorted(series.items()):
            pts.sort()
            xs, ys = zip(*pts)
            on = name in best
            ax.plot(xs, ys, marker="o" if on else None, lw=2 if on else 0.6,
                    alpha=1.0 if on else 0.35, label=name if on else None)
        ax.axhline(2.0, color="k", ls="--", lw=0.8)
        largest = frontier.get(modem, {}).get("largest", 0)
        ax.set_title(f"{modem}: largest fleet that holds {largest}")
        ax.set_xlabel("vehicles")
        ax.set_ylabel("worst pair error max (m)")
        ax.set_yscale("log")
        ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "frontier.png"), dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
