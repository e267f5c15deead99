"""Runs the tasks of a sweep on a Dask cluster (`auvsim sweep|design ... --cluster ADDR`).

`auvsim` writes the sweep's tasks to a file (tools/sweep_tasks.hpp: a header line with the
kind, the expected `auvsim --version` and the common part, the scenario and profile text, then
one line per run) and starts this module; it prints one line per finished run on stdout, the
run-store line of tools/run_store.hpp, `{"i": N, "key": K, "record": {...}}`, in the order the
runs finish, and errors as `{"error": "..."}`. Every task carries its whole text (scenario,
profile, the run's parameters): a worker needs `auvsim` (on its PATH or at --worker-auvsim),
not the client's files. Each worker thread keeps one `auvsim task --serve` process for its
tasks (one start and one scenario parse for many runs), started again if it dies.

  python3 -m auvsim_py.cluster --scheduler tcp://HOST:8786 --tasks FILE [--worker-auvsim PATH]

Before the runs, every worker is asked for `auvsim --version` and must print exactly the
client's (the same build); each task checks it again on the worker that runs it (a worker that
joined later). A worker lost in the middle of the sweep has its runs redone elsewhere (Dask
reschedules them); a task whose `auvsim task` fails or is killed stops the sweep with its
message, and so does a cluster left without a worker for WORKER_WAIT_S. Exit status: 0 every
run done, 2 the scheduler could not be reached or no worker passed the version check, 1 a task
failed or the workers are gone.
"""

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import threading
import time

CONNECT_TIMEOUT_S = 10.0
WORKER_WAIT_S = 30.0
TASK_TIMEOUT_S = 3600.0



def _state():
    """What a worker process keeps between tasks: the versions asked and the `auvsim task
    --serve` processes. Kept in `sys`, which every task of the process sees (this module's
    functions arrive by value, each call possibly with globals of its own)."""
    return sys.__dict__.setdefault("_auvsim_cluster_state", {"versions": {}, "servers": {}})


def _identity(auvsim):
    """The executable as found now (path, inode, size, mtime): a rebuilt one is another."""
    path = shutil.which(auvsim)
    if path is None:
        return (auvsim,)
    st = os.stat(path)
    return (path, st.st_ino, st.st_size, st.st_mtime_ns)


def auvsim_version(auvsim):
    """`auvsim --version` on this machine, or raises RuntimeError naming the executable."""
    versions = _state()["versions"]
    ident = _identity(auvsim)
    if ident in versions:
        return versions[ident]
    try:
        out = subprocess.run([auvsim, "--version"], capture_output=True, text=True, timeout=60,
                             stdin=subprocess.DEVNULL, check=False)
    except (OSError, subprocess.TimeoutExpired) as e:
        raise RuntimeError(f"cannot run '{auvsim}' on this worker: {e}") from None
    if out.returncode != 0:
        raise RuntimeError(f"'{auvsim} --version' failed on this worker (status "
                           f"{out.returncode}): {out.stderr.strip()}")
    versions[ident] = out.stdout.strip()
    return versions[ident]


def worker_version(auvsim):
    """For Client.run: the version text, or the error, never an exception."""
    try:
        return {"version": auvsim_version(auvsim)}
    except RuntimeError as e:
        return {"error": str(e)}


class TaskFailed(RuntimeError):
    pass


def _cpu_s(pid):
    """User + system CPU of a process (Linux /proc), in seconds."""
    with open(f"/proc/{pid}/stat", encoding="ascii") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def run_task(text, auvsim, expected):
    """One run by this worker's `auvsim task --serve` (started on its first task, one per
    thread): the task's text a line in, its record a line out. Returns (record JSON text,
    wall s, CPU s of the server for it)."""
    version = auvsim_version(auvsim)
    if version != expected:
        raise TaskFailed(f"worker has '{version}', the sweep needs '{expected}'")
    servers = _state()["servers"]
    key = (_identity(auvsim), threading.get_ident())
    for other in [k for k in servers if k[1] == key[1] and k != key]:
        servers.pop(other)[0].stdin.close()  # an earlier build's server: it ends at EOF
    server = servers.get(key)
    if server is None or server[0].poll() is not None:
        errors = tempfile.TemporaryFile(mode="w+")
        try:
            proc = subprocess.Popen([auvsim, "task", "--serve"], stdin=subprocess.PIPE,
                                    stdout=subprocess.PIPE, stderr=errors, text=True, bufsize=1)
        except OSError as e:
            raise TaskFailed(f"auvsim task: {e}") from None
        server = servers[key] = (proc, errors)
    proc, errors = server
    t0 = time.monotonic()
    cpu0 = _cpu_s(proc.pid)
    try:
        proc.stdin.write(text + "\n")
        proc.stdin.flush()
        line = proc.stdout.readline()
    except OSError:
        line = ""
    if not line:  # the server died on this task
        del servers[key]
        rc = proc.wait()
        errors.seek(0)
        how = f"killed by signal {-rc}" if rc < 0 else f"exit status {rc}"
        raise TaskFailed(f"auvsim task {how}: {errors.read().strip()[-2000:]}")
    cpu = _cpu_s(proc.pid) - cpu0
    out = json.loads(line)
    if "task_error" in out:
        raise TaskFailed(f"auvsim task: {out['task_error']}")
    return json.dumps(out["record"]), time.monotonic() - t0, cpu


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


def watch_workers(client, address):
    """Ends the client (exit 1) when the cluster has had no worker for WORKER_WAIT_S: the runs
    left would wait for ever."""
    last_seen = time.monotonic()
    while True:
        time.sleep(1.0)
        if client.scheduler_info().get("workers"):
            last_seen = time.monotonic()
        elif time.monotonic() - last_seen > WORKER_WAIT_S:
            emit({"error": f"scheduler {address}: no worker left for {WORKER_WAIT_S:.0f} s"})
            os._exit(1)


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
    threading.Thread(target=watch_workers, args=(client, a.scheduler), daemon=True).start()
    t0 = time.monotonic()
    futures = {}
    for r in runs:
        text = json.dumps(dict(common, run=r["run"]), separators=(",", ":"))
        f = client.submit(run_task, text, a.worker_auvsim, expected, pure=False,
                          key=f"auvsim-task-{r['i']}-{r['key']}-{os.getpid()}")
        futures[f] = r
    busy = cpu = 0.0
    for f in as_completed(list(futures)):
        r = futures[f]
        try:
            record, seconds, seconds_cpu = f.result()
        except Exception as e:  # noqa: BLE001 - a task's own failure, or Dask's KilledWorker
            client.cancel(list(futures))
            fail(f"run {r['i']} failed: {type(e).__name__}: {e}", 1)
        busy += seconds
        cpu += seconds_cpu
        emit({"i": r["i"], "key": r["key"], "record": json.loads(record)})
    wall = time.monotonic() - t0
    n = max(len(runs), 1)
    print(f"cluster: {len(runs)} tasks on {workers} workers in {wall:.2f} s; per task "
          f"{1e3 * busy / n:.1f} ms wall in `auvsim task --serve` ({1e3 * cpu / n:.1f} ms CPU), "
          f"{1e3 * (wall * workers - busy) / n:.1f} ms wall beyond it (scheduling, transfer)",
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
