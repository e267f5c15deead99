"""The sweeps on a Dask cluster (deploy/cluster.sh: a scheduler and 2 workers on this machine)
against the local pool: the same files; --resume; bad input (docs/cluster/README.md).

Run: AUVSIM_BIN=build/bin/auvsim /usr/bin/python3 -m unittest tests/python/test_cluster.py
Skipped where Debian's python3-distributed is missing.
"""

import json
import os
import socket
import stat
import subprocess
import tempfile
import unittest

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, os.pardir)
BIN = os.environ.get("AUVSIM_BIN", os.path.join(ROOT, "build", "bin", "auvsim"))
SCENARIO = os.path.join(ROOT, "deploy", "scenarios", "prism_forward.yaml")
CLUSTER_SH = os.path.join(ROOT, "deploy", "cluster.sh")
SLURM_ARRAY = os.path.join(ROOT, "deploy", "slurm", "sweep_array.sh")
# 24 runs: 4 + 2 points x 2 policies x 2 seeds, 32 s each (the metrics window starts at 30 s).
SWEEP = ["sweep", SCENARIO, "--duration", "32", "--loss", "0:0.6:0.2", "--delay-ms",
         "0:500:500", "--seeds", "2", "-q"]
MEDIUM = ["sweep", SCENARIO, "--duration", "32", "--medium", "medium_tdma_evologics",
          "--vehicles", "2,3", "-q"]
DESIGN = ["design", SCENARIO, "--modem", "medium_tdma_evologics", "--vehicles", "2-3",
          "--topologies", "chain,star", "--transmitters", "all", "--schedules", "order",
          "--encodings", "fixed", "--estimators", "predict", "--seeds", "1", "--no-plot", "-q"]

try:
    import distributed  # noqa: F401
    HAVE_DASK = True
except ImportError:
    HAVE_DASK = False


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def auvsim(*args, timeout=180):
    return subprocess.run([BIN, *args], capture_output=True, text=True, timeout=timeout,
                          stdin=subprocess.DEVNULL, check=False)


def read(path):
    with open(path, encoding="utf-8") as f:
        return f.read()


def sweep_json(d):
    doc = json.loads(read(os.path.join(d, "sweep.json")))
    doc.pop("wall_time_s")  # the one figure that is not the runs'
    return doc


def records(d):
    lines = read(os.path.join(d, "runs.jsonl")).splitlines()
    return lines[0], sorted(lines[1:])


def fake_auvsim(directory, body):
    path = os.path.join(directory, "fake-auvsim")
    with open(path, "w", encoding="utf-8") as f:
        f.write("#!/bin/sh\n" + body + "\n")
    os.chmod(path, os.stat(path).st_mode | stat.S_IXUSR)
    return path


@unittest.skipUnless(HAVE_DASK, "python3-distributed is not installed")
class ClusterTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.port = free_port()
        cls.state = os.path.join(cls.tmp.name, "cluster")
        out = subprocess.run([CLUSTER_SH, "start", "--workers", "2", "--port", str(cls.port),
                              "--dir", cls.state, "--path", os.path.dirname(BIN)],
                             capture_output=True, text=True, timeout=120, check=False)
        if out.returncode != 0:
            subprocess.run([CLUSTER_SH, "stop", "--dir", cls.state], check=False)
            raise RuntimeError("cluster.sh start failed: " + out.stderr)
        cls.address = out.stdout.strip().splitlines()[-1]
        cls.local = os.path.join(cls.tmp.name, "local")
        r = auvsim(*SWEEP, "--jobs", "2", "--out", cls.local)
        assert r.returncode == 0, r.stderr

    @classmethod
    def tearDownClass(cls):
        out = subprocess.run([CLUSTER_SH, "stop", "--dir", cls.state], capture_output=True,
                             text=True, timeout=60, check=False)
        status = subprocess.run([CLUSTER_SH, "status", "--dir", cls.state], capture_output=True,
                                text=True, timeout=60, check=False)
        cls.tmp.cleanup()
        assert out.returncode == 0 and "running" not in status.stdout, status.stdout

    def cluster(self, *args, **kw):
        return auvsim(*args, "--cluster", self.address, "--worker-auvsim", BIN, **kw)

    def assertSameSweep(self, a, b):
        for name in ("sweep.csv", "scenario.yaml"):
            self.assertEqual(read(os.path.join(a, name)), read(os.path.join(b, name)), name)
        self.assertEqual(sweep_json(a), sweep_json(b))
        self.assertEqual(records(a), records(b))

    def test_sweep_on_the_cluster_gives_the_local_files(self):
        d = os.path.join(self.tmp.name, "cluster_sweep")
        r = self.cluster(*SWEEP, "--out", d)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("cluster: 24 tasks on 2 workers", r.stderr)
        self.assertSameSweep(self.local, d)

    def test_medium_and_design_on_the_cluster_give_the_local_files(self):
        ml, mc = (os.path.join(self.tmp.name, n) for n in ("medium_local", "medium_cluster"))
        self.assertEqual(auvsim(*MEDIUM, "--out", ml).returncode, 0)
        r = self.cluster(*MEDIUM, "--out", mc)
        self.assertEqual(r.returncode, 0, r.stderr)
        for name in ("sweep_medium.csv", "sweep_medium_table.txt"):
            self.assertEqual(read(os.path.join(ml, name)), read(os.path.join(mc, name)), name)
        dl, dc = (os.path.join(self.tmp.name, n) for n in ("design_local", "design_cluster"))
        self.assertEqual(auvsim(*DESIGN, "--out", dl).returncode, 0)
        r = self.cluster(*DESIGN, "--out", dc)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(read(os.path.join(dl, "frontier.md")), read(os.path.join(dc, "frontier.md")))

        def points(d):  # without cpu_s (column 11), in a fixed order
            rows = read(os.path.join(d, "points.csv")).splitlines()[1:]
            return sorted(",".join(c[:10] + c[11:]) for c in (row.split(",") for row in rows))
        self.assertEqual(points(dl), points(dc))
        self.assertEqual(len(points(dc)), 4)

    def test_resume_redoes_nothing_and_refuses_another_sweep(self):
        for where in ("local", "cluster"):
            d = os.path.join(self.tmp.name, "resume_" + where)
            self.assertEqual(auvsim(*SWEEP, "--out", d).returncode, 0)
            path = os.path.join(d, "runs.jsonl")
            lines = read(path).splitlines(keepends=True)
            with open(path, "w", encoding="utf-8") as f:  # 10 runs kept, the 11th cut short
                f.write("".join(lines[:11]) + lines[11][:25])
            os.remove(os.path.join(d, "sweep.csv"))
            args = [*SWEEP, "--out", d, "--resume"]
            r = auvsim(*args) if where == "local" else self.cluster(*args)
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertIn("10 of 24 runs already done", r.stderr + r.stdout)
            if where == "cluster":
                self.assertIn("cluster: 14 tasks", r.stderr)
            self.assertSameSweep(self.local, d)
        r = auvsim(*SWEEP[:-2], "3", "-q", "--out", d, "--resume")  # --seeds 3: another sweep
        self.assertEqual(r.returncode, 2)
        self.assertIn("is not this sweep's", r.stderr)
        r = auvsim(*SWEEP, "--out", os.path.join(self.tmp.name, "nothing"), "--resume")
        self.assertEqual(r.returncode, 2)
        self.assertIn("nothing to resume", r.stderr)

    def test_bad_input_is_named(self):
        d = os.path.join(self.tmp.name, "bad")
        port = free_port()  # nothing listens there
        r = auvsim(*SWEEP, "--out", d, "--cluster", f"tcp://127.0.0.1:{port}",
                   "--cluster-timeout", "2", timeout=60)
        self.assertEqual(r.returncode, 2)
        self.assertIn(f"cannot reach the Dask scheduler at tcp://127.0.0.1:{port}", r.stderr)
        r = auvsim(*SWEEP, "--out", d, "--cluster", "no address")
        self.assertEqual(r.returncode, 2)
        self.assertIn("--cluster 'no address'", r.stderr)
        r = auvsim(*SWEEP, "--out", d, "--cluster", self.address, "--worker-auvsim",
                   os.path.join(self.tmp.name, "no-such-auvsim"))
        self.assertEqual(r.returncode, 2)
        self.assertIn("cannot run", r.stderr)
        self.assertIn("no-such-auvsim", r.stderr)
        other = fake_auvsim(self.tmp.name, 'echo "auvsim 0.0.1 build 0000000000000000"')
        r = auvsim(*SWEEP, "--out", d, "--cluster", self.address, "--worker-auvsim", other)
        self.assertEqual(r.returncode, 2)
        self.assertIn("another build", r.stderr)

    def test_a_crashing_task_stops_the_sweep_and_resume_finishes_it(self):
        d = os.path.join(self.tmp.name, "crash")
        crash = fake_auvsim(tempfile.mkdtemp(dir=self.tmp.name),
                            f'[ "$1" = --version ] && exec "{BIN}" --version\nkill -SEGV $$')
        r = auvsim(*SWEEP, "--out", d, "--cluster", self.address, "--worker-auvsim", crash)
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn("killed by signal 11", r.stderr)
        self.assertIn("--resume", r.stderr)
        self.assertFalse(os.path.exists(os.path.join(d, "sweep.csv")))
        header = json.loads(read(os.path.join(d, "runs.jsonl")).splitlines()[0])
        self.assertEqual(header["runs"], 24)
        r = self.cluster(*SWEEP, "--out", d, "--resume")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertSameSweep(self.local, d)


class DesignDirectoryTest(unittest.TestCase):
    """The design search goes on from its points.csv only for the same search (search.json)."""

    def test_another_search_in_the_directory_is_refused(self):
        with tempfile.TemporaryDirectory() as d:
            args = [a for a in DESIGN if a != "chain,star"]
            args[args.index("--topologies") + 1:args.index("--topologies") + 1] = ["chain"]
            self.assertEqual(auvsim(*args, "--out", d).returncode, 0)
            again = auvsim(*args, "--out", d)  # the same search: every point kept
            self.assertEqual(again.returncode, 0, again.stderr)
            self.assertIn("2 points", again.stdout)
            seeds = args.index("--seeds") + 1
            r = auvsim(*args[:seeds], "2", *args[seeds + 1:], "--out", d)
            self.assertEqual(r.returncode, 2)
            self.assertIn("search.json: its points are of another base scenario or another "
                          "--seeds", r.stderr)


class SlurmArrayTest(unittest.TestCase):
    """deploy/slurm/sweep_array.sh without Slurm: each array task by hand (SLURM_ARRAY_TASK_ID),
    then --resume makes the tables from their records."""

    def test_array_jobs_then_resume_give_the_local_files(self):
        with tempfile.TemporaryDirectory() as tmp:
            local, d = os.path.join(tmp, "local"), os.path.join(tmp, "slurm")
            self.assertEqual(auvsim(*SWEEP, "--out", local).returncode, 0)
            r = auvsim(*SWEEP, "--out", d, "--export-tasks")
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertIn("24 tasks in", r.stdout)
            env = dict(os.environ, AUVSIM=BIN)
            for k in range(4):  # 10 runs per job: 3 jobs, and one past the end
                out = subprocess.run([SLURM_ARRAY, d, "10"], env=dict(env, SLURM_ARRAY_TASK_ID=str(k)),
                                     capture_output=True, text=True, timeout=120, check=False)
                self.assertEqual(out.returncode, 0, out.stderr)
            records = sorted(os.listdir(os.path.join(d, "records")))
            self.assertEqual(records, ["000000.jsonl", "000001.jsonl", "000002.jsonl"])
            with open(os.path.join(d, "runs.jsonl"), "a", encoding="utf-8") as f:
                for name in records:
                    f.write(read(os.path.join(d, "records", name)))
            r = auvsim(*SWEEP, "--out", d, "--resume")
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertIn("24 of 24 runs already done", r.stderr)
            self.assertEqual(read(os.path.join(local, "sweep.csv")),
                             read(os.path.join(d, "sweep.csv")))
            self.assertEqual(sweep_json(local), sweep_json(d))


if __name__ == "__main__":
    unittest.main()
