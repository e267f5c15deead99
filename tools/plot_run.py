#!/usr/bin/env python3
"""Plot one auvsim run directory: the paper's Figs 3-11 and two diagnostic figures.

Usage: plot_run.py RUN_DIR [--only NAME[,NAME...]] [--format png|svg|pdf]

Reads RUN_DIR/trajectory.csv and RUN_DIR/summary.json (the run-directory contract in
docs/design.md) and writes into RUN_DIR/plots/:

  fig03_leader_trajectory   the global leader's actual vs desired 3-D trajectory (paper Fig 3)
  fig04_leader_error        ex, ey, ez of the global leader vs t (Fig 4)
  fig05_pair1_error, ...    per follower k: eta1_f - eta1_leader - d vs t (Figs 5-9), one
                            figure per follower, numbered 05 + (k - 1)
  fig10_trajectories        3-D trajectories of all vehicles (Fig 10)
  fig11_formation           positions at six instants, followers joined to their leaders (Fig 11)
  formation_error           |pair error| and |shape error| of every follower vs t (log scale)
  speeds                    surge speed u of every vehicle vs t (u < 0: travelling tail first)

Positions are NED (x north, y east, z down); the depth axis is inverted so deeper is lower.
Pair errors are computed from the x, y, z columns with each follower's leader and offset from
summary.json; shape errors against the global leader with the offsets summed along the chain.
The leader's desired trajectory comes from its `<id>.xd/.yd/.zd` columns.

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
PROG = "plot_run.py"


class InputError(Exception):
    """Bad input: printed as 'plot_run.py: error: <file>: <message>', exit status 2."""

    def __init__(self, path, message):
        super().__init__(f"{path}: {message}")


def _import_plotting():
    try:
        import numpy as np  # noqa: F401
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from mpl_toolkits.mplot3d import Axes3D  # noqa: F401  (registers the 3-D projection)
    except ImportError as e:  # an environment problem, not bad input
        sys.stderr.write(f"{PROG}: error: needs numpy and matplotlib ({e}); on Debian: "
                         "apt-get install python3-numpy python3-matplotlib\n")
        sys.exit(1)
    return np, plt


np, plt = _import_plotting()

STATE_COLUMNS = ("x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r",
                 "tauX", "tauM", "tauN")


# ------------------------------------------------------------------------------------------
# Input


class Vehicle:
    def __init__(self, vid, leader, offset):
        self.id = vid          # int
        self.leader = leader   # int or None
        self.offset = offset   # numpy (3,) NED offset d w.r.t. its leader (m)


def load_summary(path):
    if not os.path.isfile(path):
        raise InputError(path, "file not found")
    try:
        with open(path, "r", encoding="utf-8") as f:
            doc = json.load(f)
    except (OSError, UnicodeDecodeError) as e:
        raise InputError(path, f"cannot read: {e}")
    except json.JSONDecodeError as e:
        raise InputError(path, f"not valid JSON: {e.msg} at line {e.lineno} column {e.colno}")
    if not isinstance(doc, dict):
        raise InputError(path, "top level must be a JSON object")
    scenario = doc.get("scenario", "")
    if not isinstance(scenario, str) or not scenario:
        scenario = "(unnamed scenario)"
    complete = doc.get("complete", True)
    vlist = doc.get("vehicles")
    if not isinstance(vlist, list) or not vlist:
        raise InputError(path, "'vehicles' must be a non-empty list")
    vehicles = []
    for i, v in enumerate(vlist):
        where = f"vehicles[{i}]"
        if not isinstance(v, dict):
            raise InputError(path, f"{where} must be an object")
        vid = v.get("id")
        if not isinstance(vid, int) or isinstance(vid, bool):
            raise InputError(path, f"{where}.id must be an integer")
        leader = v.get("leader")
        if leader is not None and (not isinstance(leader, int) or isinstance(leader, bool)):
            raise InputError(path, f"{where}.leader must be an integer or null")
        off = v.get("offset_m", [0.0, 0.0, 0.0])
        if (not isinstance(off, list) or len(off) != 3 or
                not all(isinstance(c, (int, float)) and not isinstance(c, bool) for c in off)):
            raise InputError(path, f"{where}.offset_m must be a list of 3 numbers")
        vehicles.append(Vehicle(vid, leader, np.array(off, dtype=float)))
    ids = [v.id for v in vehicles]
    if len(set(ids)) != len(ids):
        raise InputError(path, f"duplicate vehicle ids in {ids}")
    by_id = {v.id: v for v in vehicles}
    for v in vehicles:
        if v.leader is not None and v.leader not in by_id:
            raise InputError(path, f"vehicle {v.id} follows vehicle {v.leader}, which is not listed")
    roots = [v for v in vehicles if v.leader is None]
    if not roots:
        raise InputError(path, "no global leader (a vehicle with \"leader\": null)")
    # Every follower must reach a global leader without a cycle.
    for v in vehicles:
        seen = set()
        cur = v
        while cur.leader is not None:
            if cur.id in seen:
                raise InputError(path, f"the leader chain of vehicle {v.id} has a cycle")
            seen.add(cur.id)
            cur = by_id[cur.leader]
    return scenario, bool(complete), vehicles


def _parse_float(text):
    text = text.strip()
    if text == "" or text.lower() == "nan" or text.lower() == "null":
        return math.nan  # an empty cell: that vehicle has no valid state in that row
    return float(text)


def load_trajectory(path):
    """Returns (columns: dict name -> numpy array). Raises InputError for malformed files."""
    if not os.path.isfile(path):
        raise InputError(path, "file not found")
    try:
        with open(path, "r", encoding="utf-8", newline="") as f:
            reader = csv.reader(f)
            try:
                header = next(reader)
            except StopIteration:
                raise InputError(path, "empty file (no header row)")
            header = [h.strip() for h in header]
            if not header or header[0] != "t":
                raise InputError(path, "the first column of the header must be 't'")
            if len(set(header)) != len(header):
                dup = sorted({h for h in header if header.count(h) > 1})
                raise InputError(path, f"duplicate header columns {dup}")
            ncol = len(header)
            rows = []
            for row in reader:
                line = reader.line_num
                if not row or (len(row) == 1 and row[0].strip() == ""):
                    continue  # blank line
                if len(row) != ncol:
                    raise InputError(path, f"line {line}: {len(row)} fields, header has {ncol}")
                try:
                    rows.append([_parse_float(c) for c in row])
                except ValueError:
                    bad = next(c for c in row if not _is_number(c))
                    raise InputError(path, f"line {line}: not a number: {bad!r}")
    except (OSError, UnicodeDecodeError, csv.Error) as e:
        raise InputError(path, f"cannot read: {e}")
    if not rows:
        raise InputError(path, "no data rows")
    data = np.array(rows, dtype=float)
    if not np.all(np.isfinite(data[:, 0])):
        raise InputError(path, "column 't' has empty or non-finite values")
    return {name: data[:, j] for j, name in enumerate(header)}


def _is_number(text):
    try:
        _parse_float(text)
        return True
    except ValueError:
        return False


class Run:
    """Everything the plots need, checked."""

    def __init__(self, run_dir):
        self.dir = run_dir
        summary_path = os.path.join(run_dir, "summary.json")
        csv_path = os.path.join(run_dir, "trajectory.csv")
        self.scenario, self.complete, self.vehicles = load_summary(summary_path)
        cols = load_trajectory(csv_path)
        self.t = cols["t"]
        self.by_id = {v.id: v for v in self.vehicles}
        self.pos = {}
        self.desired = {}
        self.u = {}
        for v in self.vehicles:
            names = [f"{v.id}.{c}" for c in ("x", "y", "z")]
            missing = [n for n in names if n not in cols]
            if missing:
                raise InputError(csv_path, f"no columns {missing} for vehicle {v.id} "
                                           "listed in summary.json")
            self.pos[v.id] = np.column_stack([cols[n] for n in names])
            dnames = [f"{v.id}.{c}" for c in ("xd", "yd", "zd")]
            if all(n in cols for n in dnames):
                self.desired[v.id] = np.column_stack([cols[n] for n in dnames])
            if f"{v.id}.u" in cols:
                self.u[v.id] = cols[f"{v.id}.u"]
        self.leader = next(v for v in self.vehicles if v.leader is None)
        self.followers = [v for v in self.vehicles if v.leader is not None]
        if len([v for v in self.vehicles if v.leader is None]) > 1:
            warn(f"{summary_path}: several global leaders; Figs 3-4 show vehicle {self.leader.id}")

    def root_and_offset(self, v):
        """The global leader at the top of v's chain and the summed offset D (NED, m)."""
        total = np.zeros(3)
        cur = v
        while cur.leader is not None:
            total = total + cur.offset
            cur = self.by_id[cur.leader]
        return cur, total

    def pair_error(self, v):
        """eta1_f - eta1_leader - d, shape (n, 3)."""
        return self.pos[v.id] - self.pos[v.leader] - v.offset

    def shape_error(self, v):
        """eta1_f - eta1_gl - D, D the sum of the offsets along the chain."""
        root, total = self.root_and_offset(v)
        return self.pos[v.id] - self.pos[root.id] - total

    def title(self, what):
        suffix = "" if self.complete else " (incomplete run)"
        return f"{self.scenario}: {what}{suffix}"


def warn(message):
    sys.stderr.write(f"{PROG}: warning: {message}\n")


# ------------------------------------------------------------------------------------------
# Plots

def _axes3d(fig):
    ax = fig.add_subplot(projection="3d")
    ax.set_xlabel("x north (m)")
    ax.set_ylabel("y east (m)")
    ax.set_zlabel("z depth (m)")
    return ax


def _finish3d(ax):
    ax.invert_zaxis()  # NED: deeper is drawn lower
    ax.legend(loc="upper left", fontsize="small")


def _label(run, v):
    if v.leader is None:
        return f"AUV {v.id} (global leader)"
    k = run.followers.index(v) + 1
    return f"AUV {v.id} (follower {k})"


def _colors(n):
    cmap = plt.get_cmap("tab10" if n <= 10 else "tab20")
    return [cmap(i % cmap.N) for i in range(n)]


def fig_leader_trajectory(run):
    lid = run.leader.id
    fig = plt.figure(figsize=(8, 6.5))
    ax = _axes3d(fig)
    p = run.pos[lid]
    ax.plot(p[:, 0], p[:, 1], p[:, 2], "b-", lw=1.6, label=r"actual $\eta_{1gl}$")
    if lid in run.desired:
        d = run.desired[lid]
        ax.plot(d[:, 0], d[:, 1], d[:, 2], "r--", lw=1.4, label=r"desired $\eta_{1gld}$")
    else:
        warn(f"trajectory.csv has no {lid}.xd/yd/zd columns: Fig 3 shows the actual path only")
    ax.set_title(run.title(f"global leader (AUV {lid}) trajectory"))
    _finish3d(ax)
    return fig


def _error_axes(run, t, e, title, labels):
    fig, ax = plt.subplots(figsize=(8, 4.8))
    for j, (name, style) in enumerate(zip(labels, ("-", "--", "-."))):
        ax.plot(t, e[:, j], style, lw=1.4, label=name)
    ax.axhline(0.0, color="0.6", lw=0.8)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("error (m)")
    ax.set_title(run.title(title))
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    fig.tight_layout()
    return fig


def fig_leader_error(run):
    lid = run.leader.id
    if lid not in run.desired:
        return None  # warned by fig03 or below
    e = run.pos[lid] - run.desired[lid]
    return _error_axes(run, run.t, e, f"global leader (AUV {lid}) error "
                       r"$\eta_{1gl} - \eta_{1gld}$", ("ex", "ey", "ez"))


def fig_pair_error(run, v):
    k = run.followers.index(v) + 1
    e = run.pair_error(v)
    d = ", ".join(f"{c:g}" for c in v.offset)
    return _error_axes(run, run.t, e,
                       f"follower {k} (AUV {v.id}) w.r.t. AUV {v.leader}, d = [{d}] m",
                       (f"ex{k}", f"ey{k}", f"ez{k}"))


def fig_trajectories(run):
    fig = plt.figure(figsize=(8.5, 7))
    ax = _axes3d(fig)
    for v, c in zip(run.vehicles, _colors(len(run.vehicles))):
        p = run.pos[v.id]
        ax.plot(p[:, 0], p[:, 1], p[:, 2], "-", color=c, lw=1.3, label=_label(run, v))
        ok = np.flatnonzero(np.all(np.isfinite(p), axis=1))
        if ok.size:
            ax.scatter(*p[ok[0]], color=c, marker="o", s=18)
            ax.scatter(*p[ok[-1]], color=c, marker="^", s=28)
    ax.set_title(run.title("trajectories of all vehicles (o start, ^ end)"))
    _finish3d(ax)
    return fig


def snapshot_indices(t, count=6):
    """Sample indices of `count` instants spread evenly over the run (nearest samples)."""
    targets = np.linspace(t[0], t[-1], count)
    idx = sorted({int(np.argmin(np.abs(t - x))) for x in targets})
    return idx


def fig_formation(run):
    fig = plt.figure(figsize=(9, 7))
    ax = _axes3d(fig)
    idx = snapshot_indices(run.t)
    cmap = plt.get_cmap("viridis")
    for n, i in enumerate(idx):
        c = cmap(n / max(1, len(idx) - 1))
        pts = {v.id: run.pos[v.id][i] for v in run.vehicles}
        good = {k: p for k, p in pts.items() if np.all(np.isfinite(p))}
        if not good:
            continue
        arr = np.array(list(good.values()))
        ax.scatter(arr[:, 0], arr[:, 1], arr[:, 2], color=c, s=24, depthshade=False,
                   label=f"t = {run.t[i]:.4g} s")
        for v in run.followers:
            if v.id in good and v.leader in good:
                a, b = good[v.id], good[v.leader]
                ax.plot([a[0], b[0]], [a[1], b[1]], [a[2], b[2]], "--", color=c, lw=1.0)
        if n == len(idx) - 1:
            for vid, p in good.items():
                ax.text(p[0], p[1], p[2], f" {vid}", fontsize="x-small")
    ax.set_title(run.title("formation at several instants (dashed: follower to its leader)"))
    _finish3d(ax)
    return fig


def fig_formation_error(run):
    if not run.followers:
        return None
    fig, ax = plt.subplots(figsize=(8.5, 5))
    floor = 1e-6  # m: keeps exact zeros visible on the log axis
    for v, c in zip(run.followers, _colors(len(run.followers))):
        k = run.followers.index(v) + 1
        pe = np.linalg.norm(run.pair_error(v), axis=1)
        se = np.linalg.norm(run.shape_error(v), axis=1)
        ax.semilogy(run.t, np.maximum(pe, floor), "-", color=c, lw=1.3,
                    label=f"pair, follower {k} (AUV {v.id})")
        ax.semilogy(run.t, np.maximum(se, floor), ":", color=c, lw=1.3,
                    label=f"shape, follower {k}")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("error norm (m)")
    ax.set_title(run.title("|pair error| (solid) and |shape error| (dotted)"))
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize="x-small", ncol=2)
    fig.tight_layout()
    return fig


def fig_speeds(run):
    have = [v for v in run.vehicles if v.id in run.u]
    if not have:
        warn("trajectory.csv has no <id>.u columns: speeds plot skipped")
        return None
    fig, ax = plt.subplots(figsize=(8.5, 4.8))
    for v, c in zip(have, _colors(len(have))):
        ax.plot(run.t, run.u[v.id], "-", color=c, lw=1.2, label=_label(run, v))
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("surge speed u (m/s)")
    ax.set_title(run.title("surge speed u (u < 0: travelling tail first)"))
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="x-small", ncol=2)
    fig.tight_layout()
    return fig


def figure_list(run):
    """(file stem, builder) for every figure of this run, in order."""
    figs = [("fig03_leader_trajectory", lambda: fig_leader_trajectory(run)),
            ("fig04_leader_error", lambda: fig_leader_error(run))]
    for k, v in enumerate(run.followers):
        figs.append((f"fig{5 + k:02d}_pair{k + 1}_error", lambda v=v: fig_pair_error(run, v)))
    figs += [("fig10_trajectories", lambda: fig_trajectories(run)),
             ("fig11_formation", lambda: fig_formation(run)),
             ("formation_error", lambda: fig_formation_error(run)),
             ("speeds", lambda: fig_speeds(run))]
    return figs


def _selected(stem, only):
    if only is None:
        return True
    short = stem.split("_")[0]
    return any(name in (stem, short) or stem.startswith(name + "_") for name in only)


# ------------------------------------------------------------------------------------------


def parse_args(argv):
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n")[0])
    ap.add_argument("run_dir", help="run directory holding trajectory.csv and summary.json")
    ap.add_argument("--only", metavar="NAME[,NAME]",
                    help="only these figures, by file name without extension or its "
                         "prefix (fig03, fig05_pair1_error, formation_error, speeds)")
    ap.add_argument("--format", default="png", choices=("png", "svg", "pdf"),
                    help="image format (default png)")
    return ap.parse_args(argv)


def main(argv=None):
    args = parse_args(sys.argv[1:] if argv is None else argv)
    try:
        if not os.path.isdir(args.run_dir):
            raise InputError(args.run_dir, "not a directory")
        run = Run(args.run_dir)
        figs = figure_list(run)
        only = None
        if args.only is not None:
            only = [n.strip() for n in args.only.split(",") if n.strip()]
            unknown = [n for n in only if not any(_selected(s, [n]) for s, _ in figs)]
            if unknown:
                names = ", ".join(s for s, _ in figs)
                sys.stderr.write(f"{PROG}: error: --only: unknown figure(s) {unknown}; "
                                 f"this run has: {names}\n")
                return EXIT_BAD_INPUT
        if run.leader.id not in run.desired and _selected("fig04_leader_error", only):
            warn(f"trajectory.csv has no {run.leader.id}.xd/yd/zd columns: Fig 4 skipped")
        out_dir = os.path.join(args.run_dir, "plots")
        try:
            os.makedirs(out_dir, exist_ok=True)
        except OSError as e:
            raise InputError(out_dir, f"cannot create: {e}")
        written = []
        for stem, build in figs:
            if not _selected(stem, only):
                continue
            fig = build()
            if fig is None:
                continue
            path = os.path.join(out_dir, f"{stem}.{args.format}")
            try:
                fig.savefig(path, dpi=120)
            except OSError as e:
                raise InputError(path, f"cannot write: {e}")
            finally:
                plt.close(fig)
            written.append(path)
    except InputError as e:
        sys.stderr.write(f"{PROG}: error: {e}\n")
        return EXIT_BAD_INPUT
    for path in written:
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
