#!/usr/bin/env python3
"""Write a self-contained HTML report of one auvsim run directory.

Usage: make_report.py RUN_DIR [--out FILE]

Reads the run directory (docs/design.md "The run directory"): summary.json (every number of
the report: computed by auvsim in C++), trajectory.csv, plots/, and for distributed runs
recording.sqlite (link counters, information age and the per-sample event log over time).
Writes RUN_DIR/report.html (or FILE): one page with every image embedded and inline CSS, from
the template python/auvsim_py/templates/report.html.

A killed run that left only recording.sqlite: `auvsim report RUN_DIR` rebuilds its
trajectory.csv and summary.json first (marked INCOMPLETE), then runs this script.

Bad input prints one line naming the file and exits with status 2.
"""

import argparse
import os
import sys

# Run as a script (share/auvsim/auvsim_py/NAME.py): the package is the folder above.
sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from auvsim_py import rundir  # noqa: E402

PROG = "make_report.py"


def main(argv=None):
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n")[0])
    ap.add_argument("run_dir", help="run directory (summary.json, trajectory.csv, "
                                    "scenario.yaml, recording.sqlite)")
    ap.add_argument("--out", metavar="FILE", help="output file (default RUN_DIR/report.html)")
    args = ap.parse_args(sys.argv[1:] if argv is None else argv)
    out = args.out or os.path.join(args.run_dir, "report.html")
    try:
        run = rundir.RunDir(args.run_dir, with_extras=True)
        from auvsim_py import figures, report
        figures.pyplot(PROG)
        text = report.render(run, lambda m: rundir.warn(PROG, m))
        try:
            with open(out, "w", encoding="utf-8") as f:
                f.write(text)
        except OSError as e:
            raise rundir.InputError(out, f"cannot write: {e}")
    except rundir.InputError as e:
        sys.stderr.write(f"{PROG}: error: {e}\n")
        return rundir.EXIT_BAD_INPUT
    print(out + (" (INCOMPLETE run)" if not run.complete else ""))
    return rundir.EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
