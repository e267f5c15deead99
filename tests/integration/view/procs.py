"""The formation monitor of a run, seen from /proc: its pid (by its run directory), resident
memory and CPU time (view_test.py and bench/view_bench.py)."""

import os

TICK = os.sysconf("SC_CLK_TCK")


def monitor_pid(run_dir):
    """The pid of the formation_monitor writing `run_dir`, or None."""
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            with open("/proc/%s/cmdline" % pid, "rb") as f:
                cmd = f.read().split(b"\0")
        except OSError:
            continue
        if cmd and cmd[0].endswith(b"formation_monitor") and run_dir.encode() in b" ".join(cmd):
            return int(pid)
    return None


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
