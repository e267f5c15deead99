"""The Python side of auvsim: reads a run directory and draws and renders it.

The metrics of a run are computed once, in C++ (common/experiments/metrics.hpp, common/experiments/soak.hpp), and
written to summary.json; this package only reads them, draws figures and renders the HTML
report. Modules:

  rundir    the run directory (docs/design.md "The run directory"): summary.json,
            trajectory.csv, scenario.yaml, recording.sqlite, checked, with one error type
  figures   matplotlib figures: the paper's Figs 3-11 and the report's diagnostics
  report    the HTML report, rendered from templates/report.html (Jinja2)
  cluster   the Dask client of `auvsim sweep|design --cluster` (docs/cluster/README.md): runs a
            sweep's tasks on the workers and prints each record; started by auvsim

Debian packages: python3-numpy, python3-matplotlib, python3-yaml, python3-jinja2, and for
cluster python3-distributed.
"""
