#!/usr/bin/env python3
"""`deploy/bench.sh sim`: the whole-process time of `auvsim sim` on a scenario (output
included) against the numpy reference of the same equations (bench/numpy_reference.py), side
by side. Each command runs as its own process, RUNS times (default 9 for auvsim, 3 for numpy):
the median wall time (time.perf_counter around fork to exit) and the median CPU time of the
process (user + sys from wait4), the ratio, and the load average before and after (wall time
is noisy on a shared machine; CPU time less so). Then auvsim's trajectory is checked against
the reference's (numpy_reference.py --compare).

Usage: sim_vs_numpy.py AUVSIM SCENARIO OUT_DIR [--runs N] [--numpy-runs N] [--no-numpy]
"""
import argparse
import os
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))


def load():
    with open("/proc/loadavg", encoding="ascii") as f:
        return " ".join(f.read().split()[:3])


def run_once(argv):
    """(wall s, cpu s) of one run of argv as a child process; exits on failure."""
    t0 = time.perf_counter()
    with open(os.devnull, "wb") as null:
        pid = os.posix_spawn(argv[0], argv, os.environ,
                             file_actions=[(os.POSIX_SPAWN_DUP2, null.fileno(), 1)])
        _, status, ru = os.wait4(pid, 0)
    wall = time.perf_counter() - t0
    if os.waitstatus_to_exitcode(status) != 0:
        sys.exit("sim_vs_numpy: %s exited %d" % (" ".join(argv), os.waitstatus_to_exitcode(status)))
    return wall, ru.ru_utime + ru.ru_stime


def measure(argv, runs):
    samples = [run_once(argv) for _ in range(runs)]
    return statistics.median(w for w, _ in samples), statistics.median(c for _, c in samples)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("auvsim")
    ap.add_argument("scenario")
    ap.add_argument("out_dir")
    ap.add_argument("--runs", type=int, default=9)
    ap.add_argument("--numpy-runs", type=int, default=3)
    ap.add_argument("--no-numpy", action="store_true", help="time auvsim sim only")
    a = ap.parse_args()
    python = "/usr/bin/python3" if os.access("/usr/bin/python3", os.X_OK) else sys.executable
    sim_dir = os.path.join(a.out_dir, "sim")
    sim = [os.path.abspath(a.auvsim), "sim", a.scenario, "--out", sim_dir, "-q"]
    ref = [python, os.path.join(HERE, "numpy_reference.py"), a.scenario]
    print("load average before: %s" % load())
    run_once(sim)  # warm the page cache
    sim_wall, sim_cpu = measure(sim, a.runs)
    validate_wall, validate_cpu = measure(sim[:3] + ["--validate-only"], a.runs)
    print("auvsim sim %s (whole process, output included), median of %d: wall %.1f ms, "
          "cpu %.1f ms; --validate-only: wall %.1f ms, cpu %.1f ms" % (
              os.path.basename(a.scenario), a.runs, 1e3 * sim_wall, 1e3 * sim_cpu,
              1e3 * validate_wall, 1e3 * validate_cpu))
    if a.no_numpy:
        print("load average after: %s" % load())
        return 0
    ref_wall, ref_cpu = measure(ref, a.numpy_runs)
    print("numpy reference, median of %d: wall %.2f s, cpu %.2f s" % (
        a.numpy_runs, ref_wall, ref_cpu))
    print("ratio (numpy / auvsim sim): wall %.0fx, cpu %.0fx" % (
        ref_wall / sim_wall, ref_cpu / sim_cpu))
    print("load average after: %s" % load())
    check = ref + ["--compare", os.path.join(sim_dir, "trajectory.csv")]
    return subprocess.call(check)


if __name__ == "__main__":
    sys.exit(main())
