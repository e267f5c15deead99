"""Runs the tasks of a sweep on a Dask cluster (`auvsim sweep|design ... --cluster ADDR`).

`auvsim` writes the sweep's tasks to a file (tools/sweep_tasks.hpp: a header line with the
kind, the expected `auvsim --version` and the common part, the scenario and profile text, then
one line per run) and starts this module; it prints one line per finished run on stdout, the
run-store line of tools/run_store.hpp, `{"i": N, "key": K, "record": {...}}`, in the order the
runs finish, and errors as `{"error": "..."}`. Every task carries its whole text (scenario,
profile, the run's parameters): a worker needs `auvsim` (on its PATH or at --worker-auvsim),
not the client's files.

  python3 -m auvsim_py.cluster --scheduler tcp://HOST:8786 --tasks FILE [--worker-auvsim PATH]

Before the runs, every worker is asked for `auvsim --version` and must print exactly the
client's (the same build); each task checks it again on the worker that runs it (a worker that
joined later). A worker lost in the middle of the sweep has its runs redone elsewhere (Dask
reschedules them); a task whose `auvsim task` fails or is killed stops the sweep with its
message. Exit status: 0 every run done, 2 the scheduler could not be reached or no worker
passed the version check, 1 a task failed.
"""

import argparse
import json
import os
import subprocess
import sys
import time

CONNECT_TIMEOUT_S = 10.0
WORKER_WAIT_S = 30.0
TASK_TIMEOUT_S = 3600.0

_checked = {}  # on a worker: auvsim path -> its --version text, asked once per worker process


def auvsim_version(auvsim):
    """`auvsim --version` on this machine, or raises RuntimeError naming the executable."""
    if auvsim in _checked:
        return _checked[auvsim]
    try:
        out = subprocess.run([auvsim, "--version"], capture_output=True, text=True, timeout=60,
                             stdin=subprocess.DEVNULL, check=False)
    except (OSError, subprocess.TimeoutExpired) as e:
        raise RuntimeError(f"cannot run '{auvsim}' on this worker: {e}") from None
    if out.returncode != 0:
        raise RuntimeError(f"'{auvsim} --version' failed on this worker (status "
                           f"{out.returncode}): {out.stderr.strip()}")
    _checked[auvsim] = out.stdout.strip()
    return _checked[auvsim]


def worker_version(auvsim):
    """For Client.run: the version text, or the error, never an exception."""
    try:
        return {"version": auvsim_version(auvsim)}
    except RuntimeError as e:
        return {"error": str(e)}


class TaskFailed(RuntimeError):
    pass


def run_task(text, auvsim, expected):
    """One run: `auvsim task` on the task's text (stdin); returns its record (JSON text)."""
    version = auvsim_version(auvsim)
    if version != expected:
        raise TaskFailed(f"worker has '{version}', the sweep needs '{expected}'")
    t0 = time.monotonic()
    try:
        out = subprocess.run([auvsim, "task"], input=text, capture_output=True, text=True,
                             timeout=TASK_TIMEOUT_S, check=False)
    except (OSError, subprocess.TimeoutExpired) as e:
        raise TaskFailed(f"auvsim task: {e}") from None
    if out.returncode != 0:
        how = (f"killed by signal {-out.returncode}" if out.returncode < 0
               else f"exit status {out.returncode}")
        raise TaskFailed(f"auvsim task {how}: {out.stderr.strip()[-2000:]}")
    return out.stdout.strip(), time.monotonic() - t0


def emit(obj):
    sys.stdout.write(json.dumps(obj, separators=(",", ":")) + "\n")
    sys.stdout.flush()


def fail(message, status):
    emit({"error": message})
    sys.exit(status)


def read_tasks(path):
    with open(path, encoding="utf-8") as f:
        header = json.loads(f.readline())
        runs = [json.loads(line) for line in f if line.strip()]
    return header, runs


def check_workers(client, auvsim, expected, address):
    """Waits for a worker, then asks each its version; refuses (exit 2) unless all match."""
    deadline = time.monotonic() + WORKER_WAIT_S
    while not client.scheduler_info().get("workers"):
        if time.monotonic() > deadline:
            fail(f"scheduler {address}: no worker joined within {WORKER_WAIT_S:.0f} s", 2)
        time.sleep(0.2)
    answers = client.run(worker_version, auvsim)
    bad = []
    for worker, a in sorted(answers.items()):
        if "error" in a:
            bad.append(f"{worker}: {a['error']}")
        elif a["version"] != expected:
            bad.append(f"{worker}: '{a['version']}' (another build)")
    if bad:
        fail(f"scheduler {address}: refused, every worker must run '{expected}': " +
             "; ".join(bad), 2)
    return len(answers)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scheduler", required=True, help="tcp://HOST:PORT of the Dask scheduler")
    p.add_argument("--tasks", required=True, help="the task file written by auvsim")
    p.add_argument("--worker-auvsim", default="auvsim",
                   help="the auvsim executable on the workers (default: on their PATH)")
    p.add_argument("--connect-timeout", type=float, default=CONNECT_TIMEOUT_S)
    a = p.parse_args(argv)
    try:
        import cloudpickle
        from distributed import Client, as_completed
    except ImportError as e:
        fail(f"the Dask client is not installed ({e}): apt-get install python3-distributed", 2)
    # The workers need not import this module: its functions travel by value.
    if __name__ != "__main__":
        cloudpickle.register_pickle_by_value(sys.modules[__name__])
    header, runs = read_tasks(a.tasks)
    expected = header["version"]
    common = {"kind": header["kind"], "common": header["common"]}
    try:
        client = Client(a.scheduler, timeout=a.connect_timeout)
    except (OSError, TimeoutError) as e:
        fail(f"cannot reach the Dask scheduler at {a.scheduler} within "
             f"{a.connect_timeout:g} s: {e}", 2)
    workers = check_workers(client, a.worker_auvsim, expected, a.scheduler)
    t0 = time.monotonic()
    futures = {}
    for r in runs:
        text = json.dumps(dict(common, run=r["run"]), separators=(",", ":"))
        f = client.submit(run_task, text, a.worker_auvsim, expected, pure=False,
                          key=f"auvsim-task-{r['i']}-{r['key']}-{os.getpid()}")
        futures[f] = r
    busy = 0.0
    for f in as_completed(list(futures)):
        r = futures[f]
        try:
            record, seconds = f.result()
        except Exception as e:  # noqa: BLE001 - a task's own failure, or Dask's KilledWorker
            client.cancel(list(futures))
            fail(f"run {r['i']} failed: {type(e).__name__}: {e}", 1)
        busy += seconds
        emit({"i": r["i"], "key": r["key"], "record": json.loads(record)})
    wall = time.monotonic() - t0
    n = max(len(runs), 1)
    print(f"cluster: {len(runs)} tasks on {workers} workers in {wall:.2f} s; `auvsim task` "
          f"{1e3 * busy / n:.1f} ms per task (process, parse, run); per task "
          f"{1e3 * (wall * workers - busy) / n:.1f} ms beyond it (scheduling, transfer)",
          file=sys.stderr)
    client.close()
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except (KeyboardInterrupt, BrokenPipeError):
        sys.exit(1)
    except Exception as e:  # noqa: BLE001 - reported to auvsim, which names it
        fail(f"the cluster client failed: {type(e).__name__}: {e}", 1)
