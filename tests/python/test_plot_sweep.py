"""Tests of python/auvsim_py/plot_sweep.py on a synthetic sweep directory.

Run: /usr/bin/python3 -m unittest tests/python/test_plot_sweep.py
"""

import json
import os
import subprocess
import sys
import tempfile
import unittest

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, os.pardir, "python",
                      "auvsim_py", "plot_sweep.py")
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
POLICIES = ("hold", "predict")
SEEDS = (1, 2, 3)


def fake_run(axis, value, policy, seed):
    """(rms, max, diverged): errors grow with the value; hold is worse; hold diverges at the
    last loss value for seed 3."""
    growth = {"loss": 1.0 + 8.0 * value ** 3, "delay_ms": 1.0 + value / 400.0}[axis]
    factor = 1.3 if policy == "hold" else 1.0
    rms = 0.6 * growth * factor * (1.0 + 0.05 * seed)
    diverged = axis == "loss" and policy == "hold" and value >= 0.9 and seed == 3
    return rms, 1.5 * rms, diverged


def make_sweep(directory, axes=None):
    axes = axes or {"loss": [0.0, 0.3, 0.6, 0.9], "delay_ms": [0.0, 500.0, 1000.0]}
    rows = ["axis,value,policy,seed,worst_pair_rms_m,worst_pair_p95_m,worst_pair_max_m,"
            "settle_time_s,diverged,converged,loss,delay_ms,period_s,burst"]
    doc_axes = {}
    for axis, values in axes.items():
        policies = {}
        for policy in POLICIES:
            stats = {k: {"rms": [], "p95": [], "max": []} for k in ("mean", "worst", "min")}
            converged, diverged_counts = [], []
            frontier = None
            for v in values:
                runs = [fake_run(axis, v, policy, s) for s in SEEDS]
                for s, (rms, mx, div) in zip(SEEDS, runs):
                    conv = not div and mx < 2.0
                    rows.append(f"{axis},{v},{policy},{s},{rms},{rms},{mx},"
                                f"{'' if not conv else 10.0},{int(div)},{int(conv)},"
                                f"{v if axis == 'loss' else 0},{v if axis == 'delay_ms' else 0},"
                                "0.1,")
                ok = [(rms, mx) for rms, mx, div in runs if not div]
                for key, metric in (("rms", 0), ("p95", 0), ("max", 1)):
                    xs = [r[metric] for r in ok]
                    stats["mean"][key].append(sum(xs) / len(xs) if xs else None)
                    stats["worst"][key].append(max(xs) if xs else None)
                    stats["min"][key].append(min(xs) if xs else None)
                n_conv = sum(1 for rms, mx, div in runs if not div and mx < 2.0)
                converged.append(n_conv)
                diverged_counts.append(sum(1 for r in runs if r[2]))
                if frontier is None and n_conv < len(SEEDS):
                    frontier = v
            policies[policy] = dict(stats, converged=converged, diverged=diverged_counts,
                                    frontier=frontier)
        doc_axes[axis] = {"unit": "", "label": axis, "values": values, "policies": policies}
    doc = {"scenario": "synthetic", "mode": "one_at_a_time", "seeds": list(SEEDS),
           "baseline": {"period_s": 0.1}, "criterion": {"limit_m": 2.0}, "axes": doc_axes}
    with open(os.path.join(directory, "sweep.json"), "w", encoding="utf-8") as f:
        json.dump(doc, f)
    with open(os.path.join(directory, "sweep.csv"), "w", encoding="utf-8") as f:
        f.write("\n".join(rows) + "\n")
    return doc


def run(*args):
    return subprocess.run([sys.executable, SCRIPT, *args], capture_output=True, text=True,
                          timeout=120)


class PlotSweepTest(unittest.TestCase):
    def test_writes_one_png_per_axis(self):
        with tempfile.TemporaryDirectory() as d:
            doc = make_sweep(d)
            # The synthetic data has what the figure must show: a divergence and frontiers.
            self.assertEqual(doc["axes"]["loss"]["policies"]["hold"]["diverged"][-1], 1)
            self.assertIsNotNone(doc["axes"]["loss"]["policies"]["hold"]["frontier"])
            r = run(d)
            self.assertEqual(r.returncode, 0, r.stderr)
            for axis in ("loss", "delay_ms"):
                path = os.path.join(d, "plots", f"sweep_{axis}.png")
                self.assertTrue(os.path.isfile(path), path)
                with open(path, "rb") as f:
                    self.assertEqual(f.read(8), PNG_MAGIC)
                self.assertGreater(os.path.getsize(path), 10000)
            self.assertEqual(sorted(os.listdir(os.path.join(d, "plots"))),
                             ["sweep_delay_ms.png", "sweep_loss.png"])

    def test_csv_is_optional(self):
        with tempfile.TemporaryDirectory() as d:
            make_sweep(d)
            os.remove(os.path.join(d, "sweep.csv"))
            r = run(d)
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertTrue(os.path.isfile(os.path.join(d, "plots", "sweep_loss.png")))

    def assert_bad_input(self, r, needle):
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertNotIn("Traceback", r.stderr)
        self.assertTrue(r.stderr.startswith("plot_sweep.py: error: "), r.stderr)
        self.assertIn(needle, r.stderr)
        self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)

    def test_missing_directory_and_file(self):
        with tempfile.TemporaryDirectory() as d:
            self.assert_bad_input(run(os.path.join(d, "nope")), "not a directory")
            self.assert_bad_input(run(d), "sweep.json: not found")

    def test_malformed_json(self):
        with tempfile.TemporaryDirectory() as d:
            with open(os.path.join(d, "sweep.json"), "w", encoding="utf-8") as f:
                f.write("{not json")
            self.assert_bad_input(run(d), "not JSON")
            with open(os.path.join(d, "sweep.json"), "w", encoding="utf-8") as f:
                json.dump({"axes": {}}, f)
            self.assert_bad_input(run(d), "no 'axes'")

    def test_inconsistent_curves(self):
        with tempfile.TemporaryDirectory() as d:
            doc = make_sweep(d)
            doc["axes"]["loss"]["policies"]["hold"]["mean"]["rms"].pop()
            with open(os.path.join(d, "sweep.json"), "w", encoding="utf-8") as f:
                json.dump(doc, f)
            self.assert_bad_input(run(d), "axes.loss.policies.hold.mean.rms")

    def test_malformed_csv(self):
        with tempfile.TemporaryDirectory() as d:
            make_sweep(d)
            with open(os.path.join(d, "sweep.csv"), "w", encoding="utf-8") as f:
                f.write("axis,value\nloss,0\n")
            self.assert_bad_input(run(d), "missing columns")
            make_sweep(d)
            with open(os.path.join(d, "sweep.csv"), "a", encoding="utf-8") as f:
                f.write("loss,abc,hold,1,1,1,1,,0,1,0,0,0.1,\n")
            self.assert_bad_input(run(d), "bad number")


if __name__ == "__main__":
    unittest.main()
