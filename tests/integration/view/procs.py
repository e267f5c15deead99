"""The formation monitor of a run, seen from /proc: its pid (by its run directory), resident
memory and CPU time (view_test.py and bench/view_bench.py)."""

import os

TICK = os.sysconf("SC_CLK_TCK")


def process_pid(run_dir, program, args=()):
    """The pid of the run process `program` of `run_dir` whose arguments include `args` in a
    row (("--id", "6")), or None."""
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            with open("/proc/%s/cmdline" % pid, "rb") as f:
                cmd = f.read().split(b"\0")
        except OSError:
            continue
        want = [a.encode() for a in args]
        in_a_row = not want or any(cmd[i:i + len(want)] == want for i in range(len(cmd)))
        if (cmd and cmd[0].endswith(program.encode()) and run_dir.encode() in b" ".join(cmd)
                and in_a_row):
            return int(pid)
    return None


def monitor_pid(run_dir):
    """The pid of the formation_monitor writing `run_dir`, or None."""
    return process_pid(run_dir, "formation_monitor")


def rss_kb(pid):
    """VmRSS of `pid` (kB), or None once it is gone."""
    try:
        with open("/proc/%d/status" % pid) as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
    except OSError:
        pass
    return None


def cpu_s(stat_path):
    """utime + stime (s) of a /proc/<pid>/stat or /proc/<pid>/task/<tid>/stat, or None."""
    try:
        with open(stat_path) as f:
            fields = f.read().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / TICK
    except (OSError, IndexError, ValueError):
        return None
