#!/usr/bin/env python3
"""Plot an `auvsim sweep` directory: the formation error against each swept channel parameter.

Usage: plot_sweep.py SWEEP_DIR [--format png|svg|pdf]

Reads SWEEP_DIR/sweep.json (required: the curves, per axis and policy) and SWEEP_DIR/sweep.csv
(optional: one dot per run) and writes SWEEP_DIR/plots/sweep_<axis>.png, one figure per swept
axis with two panels, the worst pair error RMS and the worst pair error max over the metrics
window, both on a log scale:

  * hold and predict in two colours: the mean over the seeds as a line, the spread over the
    seeds (min to worst) as a band, each run as a small dot;
  * the sweep's convergence limit (2 m, on the max) as a dashed line;
  * an x at the top of the panel where some seed diverged (diverged runs are not in the line);
  * the frontier (the smallest value at which some seed does not converge) as a dotted
    vertical line in the policy's colour.

Bad or missing input prints one line naming the file and exits with status 2.
Only the standard library, numpy and matplotlib (Agg backend) are used.
"""

import argparse
import csv
import json
import math
import os
import sys

EXIT_BAD_INPUT = 2
PROG = "plot_sweep.py"
COLOURS = {"hold": "tab:blue", "predict": "tab:orange"}
FALLBACK_COLOURS = ["tab:green", "tab:red", "tab:purple"]
CSV_COLUMNS = ("axis", "value", "policy", "seed", "worst_pair_rms_m", "worst_pair_p95_m",
               "worst_pair_max_m", "settle_time_s", "diverged", "converged")


class InputError(Exception):
    """Bad input: printed as 'plot_sweep.py: error: <file>: <message>', exit status 2."""

    def __init__(self, path, message):
        super().__init__(f"{path}: {message}")


def _import_plotting():
    try:
        import numpy as np  # noqa: F401
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        import matplotlib.ticker as ticker
    except ImportError as e:  # an environment problem, not bad input
        sys.stderr.write(f"{PROG}: error: needs numpy and matplotlib ({e}); on Debian: "
                         "apt-get install python3-numpy python3-matplotlib\n")
        sys.exit(1)
    return np, plt, ticker


np, plt, ticker = _import_plotting()


def _number_or_none(path, where, x):
    if x is None:
        return None
    if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
        raise InputError(path, f"{where}: expected a finite number or null, got {x!r}")
    return float(x)


def load_json(path):
    """sweep.json, checked: {axes: {name: {values, policies: {p: {mean, worst, min, ...}}}}}."""
    try:
        with open(path, encoding="utf-8") as f:
            doc = json.load(f)
    except FileNotFoundError:
        raise InputError(path, "not found (is this an `auvsim sweep` directory?)") from None
    except (OSError, UnicodeDecodeError) as e:
        raise InputError(path, f"cannot read: {e}") from None
    except json.JSONDecodeError as e:
        raise InputError(path, f"not JSON: {e}") from None
    if not isinstance(doc, dict) or not isinstance(doc.get("axes"), dict) or not doc["axes"]:
        raise InputError(path, "no 'axes' object (expected the sweep's curves)")
    axes = {}
    for name, axis in doc["axes"].items():
        where = f"axes.{name}"
        if not isinstance(axis, dict) or not isinstance(axis.get("values"), list):
            raise InputError(path, f"{where}.values: missing or not a list")
        values = [_number_or_none(path, f"{where}.values", v) for v in axis["values"]]
        if not values or any(v is None for v in values):
            raise InputError(path, f"{where}.values: expected a non-empty list of numbers")
        policies = axis.get("policies")
        if not isinstance(policies, dict) or not policies:
            raise InputError(path, f"{where}.policies: missing or empty")
        curves = {}
        for pol, c in policies.items():
            pw = f"{where}.policies.{pol}"
            if not isinstance(c, dict):
                raise InputError(path, f"{pw}: not an object")
            curve = {}
            for stat in ("mean", "worst", "min"):
                block = c.get(stat)
                if not isinstance(block, dict):
                    raise InputError(path, f"{pw}.{stat}: missing")
                for metric in ("rms", "max"):
                    series = block.get(metric)
                    if not isinstance(series, list) or len(series) != len(values):
                        raise InputError(path, f"{pw}.{stat}.{metric}: expected a list of "
                                         f"{len(values)} numbers or nulls")
                    curve[(stat, metric)] = [_number_or_none(path, f"{pw}.{stat}.{metric}", v)
                                             for v in series]
            for count in ("diverged", "converged"):
                series = c.get(count)
                if not isinstance(series, list) or len(series) != len(values) or not all(
                        isinstance(n, int) and not isinstance(n, bool) for n in series):
                    raise InputError(path, f"{pw}.{count}: expected a list of {len(values)} "
                                     "integers")
                curve[count] = series
            curve["frontier"] = _number_or_none(path, f"{pw}.frontier", c.get("frontier"))
            curves[pol] = curve
        axes[name] = {"values": values, "curves": curves,
                      "label": axis.get("label") if isinstance(axis.get("label"), str) else name}
    limit = doc.get("criterion", {}).get("limit_m", 2.0) if isinstance(
        doc.get("criterion"), dict) else 2.0
    limit = _number_or_none(path, "criterion.limit_m", limit) or 2.0
    return doc, axes, limit


def load_csv(path):
    """sweep.csv rows as {(axis, policy): [(value, rms, max, diverged)]}; {} if absent."""
    if not os.path.exists(path):
        return {}
    runs = {}
    try:
        with open(path, encoding="utf-8", newline="") as f:
            reader = csv.DictReader(f)
            header = reader.fieldnames or []
            missing = [c for c in CSV_COLUMNS if c not in header]
            if missing:
                raise InputError(path, f"missing columns: {', '.join(missing)}")
            for line, row in enumerate(reader, start=2):
                if row["axis"] == "grid":
                    continue  # grid runs have no single axis value; the JSON slices carry them
                try:
                    value = float(row["value"])
                    rms = float(row["worst_pair_rms_m"])
                    mx = float(row["worst_pair_max_m"])
                    diverged = int(row["diverged"]) != 0
                except (TypeError, ValueError):
                    raise InputError(path, f"line {line}: bad number") from None
                runs.setdefault((row["axis"], row["policy"]), []).append(
                    (value, rms, mx, diverged))
    except (OSError, UnicodeDecodeError, csv.Error) as e:
        raise InputError(path, f"cannot read: {e}") from None
    return runs


def _colour(policy, index):
    return COLOURS.get(policy, FALLBACK_COLOURS[index % len(FALLBACK_COLOURS)])


def _positive(series):
    """None and non-positive values (impossible on a log axis) as NaN."""
    return np.array([v if v is not None and v > 0 else np.nan for v in series], dtype=float)


def _log_label(y, _pos=None):
    """Plain numbers on a log axis: every decade, and 2 and 5 times it."""
    if not y > 0:
        return ""
    lead = y / 10 ** math.floor(math.log10(y) + 1e-9)
    return f"{y:g}" if round(lead) in (1, 2, 5) and abs(lead - round(lead)) < 1e-6 else ""


def plot_axis(doc, name, axis, runs, limit, out_path):
    values = np.array(axis["values"], dtype=float)
    fig, panels = plt.subplots(1, 2, figsize=(12, 4.8), sharex=True)
    for panel, (metric, title) in zip(panels, (("rms", "worst pair error RMS"),
                                               ("max", "worst pair error max"))):
        top = panel.get_xaxis_transform()  # x in data, y in axes fraction
        for k, (pol, c) in enumerate(axis["curves"].items()):
            colour = _colour(pol, k)
            mean = _positive(c[("mean", metric)])
            low = _positive(c[("min", metric)])
            high = _positive(c[("worst", metric)])
            panel.fill_between(values, low, high, color=colour, alpha=0.2, linewidth=0)
            panel.plot(values, mean, "-o", color=colour, markersize=3.5,
                       label=f"{pol} (mean; band: seed min-worst)")
            dots = [(v, rms if metric == "rms" else mx)
                    for v, rms, mx, div in runs.get((name, pol), []) if not div]
            dots = [(v, y) for v, y in dots if y > 0]
            if dots:
                panel.plot([d[0] for d in dots], [d[1] for d in dots], ".", color=colour,
                           markersize=2.5, alpha=0.6)
            div_x = [v for v, n in zip(axis["values"], c["diverged"]) if n > 0]
            if div_x:
                panel.plot(div_x, [0.96 - 0.05 * k] * len(div_x), "x", color=colour,
                           markersize=8, mew=2, transform=top, clip_on=False,
                           label=f"{pol}: a seed diverged")
            if c["frontier"] is not None:
                panel.axvline(c["frontier"], color=colour, linestyle=":", linewidth=1.6,
                              label=f"{pol} frontier {c['frontier']:.6g}")
        panel.axhline(limit, color="k", linestyle="--", linewidth=1.0,
                      label=f"{limit:g} m convergence limit (on max)")
        panel.set_yscale("log")
        panel.yaxis.set_major_formatter(ticker.FuncFormatter(_log_label))
        panel.yaxis.set_minor_formatter(ticker.FuncFormatter(_log_label))
        panel.set_xlabel(axis["label"])
        panel.set_ylabel(f"{title} (m)")
        panel.set_title(title)
        panel.grid(True, which="both", alpha=0.3)
    panels[0].legend(fontsize=8, loc="upper left")
    seeds = doc.get("seeds")
    nseeds = len(seeds) if isinstance(seeds, list) else "?"
    base = doc.get("baseline") if isinstance(doc.get("baseline"), dict) else {}
    period = base.get("period_s")
    channel = base.get("channel") if isinstance(base.get("channel"), str) else "ideal"
    subtitle = f"{nseeds} seeds per point; baseline: {channel} channel"
    if isinstance(period, (int, float)):
        subtitle += f", leader update every {period:g} s"
    if doc.get("mode") == "grid":
        subtitle += "; grid slice at the other axes' first values"
    fig.suptitle(f"{doc.get('scenario', '?')}: sweep of {name}\n{subtitle}", fontsize=11)
    fig.tight_layout()
    fig.savefig(out_path, dpi=110)
    plt.close(fig)


def main(argv=None):
    parser = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n")[0])
    parser.add_argument("sweep_dir", help="directory written by `auvsim sweep`")
    parser.add_argument("--format", default="png", choices=("png", "svg", "pdf"))
    args = parser.parse_args(argv)
    try:
        if not os.path.isdir(args.sweep_dir):
            raise InputError(args.sweep_dir, "not a directory")
        doc, axes, limit = load_json(os.path.join(args.sweep_dir, "sweep.json"))
        runs = load_csv(os.path.join(args.sweep_dir, "sweep.csv"))
        out_dir = os.path.join(args.sweep_dir, "plots")
        try:
            os.makedirs(out_dir, exist_ok=True)
        except OSError as e:
            raise InputError(out_dir, f"cannot create: {e}") from None
        for name, axis in axes.items():
            out = os.path.join(out_dir, f"sweep_{name}.{args.format}")
            try:
                plot_axis(doc, name, axis, runs, limit, out)
            except OSError as e:
                raise InputError(out, f"cannot write: {e}") from None
            print(out)
    except InputError as e:
        sys.stderr.write(f"{PROG}: error: {e}\n")
        return EXIT_BAD_INPUT
    return 0


if __name__ == "__main__":
    sys.exit(main())
