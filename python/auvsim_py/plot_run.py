#!/usr/bin/env python3
"""Plot one auvsim run directory: the paper's Figs 3-11 and two diagnostic figures.

Usage: plot_run.py RUN_DIR [--only NAME[,NAME...]] [--format png|svg|pdf]

Reads RUN_DIR/trajectory.csv and RUN_DIR/summary.json (docs/design.md "The run directory")
and writes into RUN_DIR/plots/:

  fig03_leader_trajectory   the global leader's actual vs desired 3-D trajectory (paper Fig 3)
  fig04_leader_error        ex, ey, ez of the global leader vs t (Fig 4)
  fig05_pair1_error, ...    per follower k: eta1_f - eta1_leader - d vs t (Figs 5-9), one
                            figure per follower, numbered 05 + (k - 1)
  fig10_trajectories        3-D trajectories of all vehicles (Fig 10)
  fig11_formation           positions at six instants, followers joined to their leaders (Fig 11)
  formation_error           |pair error| and |shape error| of every follower vs t (log scale)
  speeds                    surge speed u of every vehicle vs t (u < 0: travelling tail first)

The figures are drawn by python/auvsim_py/figures.py. Bad or missing input prints one line
naming the file and exits with status 2.
"""

import argparse
import os
import sys

# Run as a script (share/auvsim/auvsim_py/NAME.py): the package is the folder above.
sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from auvsim_py import rundir  # noqa: E402

PROG = "plot_run.py"


def _selected(stem, only):
    if only is None:
        return True
    short = stem.split("_")[0]
    return any(name in (stem, short) or stem.startswith(name + "_") for name in only)


def parse_args(argv):
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n")[0])
    ap.add_argument("run_dir", help="run directory holding trajectory.csv and summary.json")
    ap.add_argument("--only", metavar="NAME[,NAME]",
                    help="only these figures, by file name without extension or its "
                         "prefix (fig03, fig05_pair1_error, formation_error, speeds)")
    ap.add_argument("--format", default="png", choices=("png", "svg", "pdf"),
                    help="image format (default png)")
    return ap.parse_args(argv)


def write_figures(run, only, fmt):
    """Writes the selected figures into RUN_DIR/plots/; returns their paths."""
    from auvsim_py import figures
    plt = figures.pyplot(PROG)
    tr = run.traj
    if tr.leader.id not in tr.desired:
        rundir.warn(PROG, f"trajectory.csv has no {tr.leader.id}.xd/yd/zd columns: Fig 3 shows "
                          "the actual path only, Fig 4 is skipped")
    if not tr.u:
        rundir.warn(PROG, "trajectory.csv has no <id>.u columns: speeds plot skipped")
    out_dir = os.path.join(run.dir, "plots")
    try:
        os.makedirs(out_dir, exist_ok=True)
    except OSError as e:
        raise rundir.InputError(out_dir, f"cannot create: {e}")
    written = []
    for stem, build in figures.paper_figures(run):
        if not _selected(stem, only):
            continue
        fig = build()
        if fig is None:
            continue
        path = os.path.join(out_dir, f"{stem}.{fmt}")
        try:
            fig.savefig(path, dpi=120)
        except OSError as e:
            raise rundir.InputError(path, f"cannot write: {e}")
        finally:
            plt.close(fig)
        written.append(path)
    return written


def main(argv=None):
    args = parse_args(sys.argv[1:] if argv is None else argv)
    try:
        run = rundir.RunDir(args.run_dir)
        only = None
        if args.only is not None:
            from auvsim_py import figures
            stems = [s for s, _ in figures.paper_figures(run)]
            only = [n.strip() for n in args.only.split(",") if n.strip()]
            unknown = [n for n in only if not any(_selected(s, [n]) for s in stems)]
            if unknown:
                sys.stderr.write(f"{PROG}: error: --only: unknown figure(s) {unknown}; this run "
                                 f"has: {', '.join(stems)}\n")
                return rundir.EXIT_BAD_INPUT
        written = write_figures(run, only, args.format)
    except rundir.InputError as e:
        sys.stderr.write(f"{PROG}: error: {e}\n")
        return rundir.EXIT_BAD_INPUT
    for path in written:
        print(path)
    return rundir.EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
