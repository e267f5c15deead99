"""Tests of python/auvsim_py/plot_run.py on a synthetic 3-vehicle run directory.

Run: /usr/bin/python3 -m unittest tests/python/test_plot_run.py
"""

import json
import math
import os
import subprocess
import sys
import tempfile
import unittest

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, os.pardir, "python",
                      "auvsim_py", "plot_run.py")
COLUMNS = ("x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r", "tauX", "tauM",
           "tauN", "xd", "yd", "zd")
VEHICLES = [{"id": 1, "leader": None, "offset_m": [0, 0, 0]},
            {"id": 2, "leader": 1, "offset_m": [8, 8, 0]},
            {"id": 3, "leader": 2, "offset_m": [0, -16, -3]}]
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def make_run(directory, with_desired=True, duration=60.0, rate=10.0, invalid_rows=()):
    """A fake run: the leader converges onto X = t, Y = 0.5 t, Z = 5 (eq. 36); each follower
    converges onto its leader + offset, with a steady error of a few decimetres; vehicle 3
    travels tail first (u < 0). Rows in `invalid_rows` leave vehicle 3's cells empty."""
    cols = ["t"]
    for v in VEHICLES:
        cols += [f"{v['id']}.{c}" for c in COLUMNS if with_desired or c not in ("xd", "yd", "zd")]
    lines = [",".join(cols)]
    n = int(duration * rate) + 1
    for k in range(n):
        t = k / rate
        decay = math.exp(-t / 8.0)
        pos = {}
        desired = {}
        desired[1] = (t, 0.5 * t, 5.0)
        pos[1] = (t - 3.0 * decay, 0.5 * t + 2.0 * decay, 5.0 - 5.0 * decay)
        for v in VEHICLES[1:]:
            lp = pos[v["leader"]]
            d = v["offset_m"]
            desired[v["id"]] = tuple(lp[j] + d[j] for j in range(3))
            steady = (0.3, -0.2, 0.1)
            pos[v["id"]] = tuple(desired[v["id"]][j] + steady[j] - (d[j] + steady[j]) * decay
                                 for j in range(3))
        row = [f"{t:.10g}"]
        for v in VEHICLES:
            vid = v["id"]
            if vid == 3 and k in invalid_rows:
                row += [""] * (len(COLUMNS) if with_desired else len(COLUMNS) - 3)
                continue
            u = -1.05 + decay if vid == 3 else 1.1 - decay
            state = list(pos[vid]) + [0.01 * math.sin(t), 0.0, 0.46, u, 0.0, 0.0, 0.0, 0.0,
                                      0.0, 5.0 * decay, 0.1, -0.2]
            if with_desired:
                state += list(desired[vid])
            row += [f"{x:.10g}" for x in state]
        lines.append(",".join(row))
    with open(os.path.join(directory, "trajectory.csv"), "w", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")
    summary = {"scenario": "synthetic_three", "complete": True, "vehicles": VEHICLES}
    with open(os.path.join(directory, "summary.json"), "w", encoding="utf-8") as f:
        json.dump(summary, f)


def run_script(*args):
    return subprocess.run([sys.executable, SCRIPT, *args], capture_output=True, text=True,
                          timeout=300, check=False)


EXPECTED = ["fig03_leader_trajectory", "fig04_leader_error", "fig05_pair1_error",
            "fig06_pair2_error", "fig10_trajectories", "fig11_formation", "formation_error",
            "speeds"]


class PlotRunTest(unittest.TestCase):
    def setUp(self):
        self._tmp = tempfile.TemporaryDirectory()
        self.dir = self._tmp.name

    def tearDown(self):
        self._tmp.cleanup()

    def assert_bad_input(self, result, fragment):
        self.assertEqual(result.returncode, 2, result.stderr)
        self.assertIn(fragment, result.stderr)
        self.assertNotIn("Traceback", result.stderr)

    def assert_pngs(self, stems):
        plots = os.path.join(self.dir, "plots")
        for stem in stems:
            path = os.path.join(plots, stem + ".png")
            self.assertTrue(os.path.isfile(path), path)
            with open(path, "rb") as f:
                head = f.read(8)
            self.assertEqual(head, PNG_MAGIC, path)
            self.assertGreater(os.path.getsize(path), 5000, path)  # a real figure, not a stub

    def test_all_figures_written(self):
        make_run(self.dir)
        result = run_script(self.dir)
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertNotIn("Traceback", result.stderr)
        self.assert_pngs(EXPECTED)
        self.assertEqual(sorted(os.listdir(os.path.join(self.dir, "plots"))),
                         sorted(s + ".png" for s in EXPECTED))

    def test_only_and_format(self):
        make_run(self.dir)
        result = run_script(self.dir, "--only", "fig03,fig05_pair1_error,speeds")
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertEqual(sorted(os.listdir(os.path.join(self.dir, "plots"))),
                         ["fig03_leader_trajectory.png", "fig05_pair1_error.png", "speeds.png"])
        result = run_script(self.dir, "--only", "fig11", "--format", "svg")
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertTrue(os.path.isfile(os.path.join(self.dir, "plots", "fig11_formation.svg")))

    def test_only_unknown_name(self):
        make_run(self.dir)
        self.assert_bad_input(run_script(self.dir, "--only", "fig99"), "fig99")

    def test_without_desired_columns(self):
        make_run(self.dir, with_desired=False)
        result = run_script(self.dir)
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertIn("xd", result.stderr)  # warns that Fig 4 needs the desired columns
        self.assert_pngs([s for s in EXPECTED if s != "fig04_leader_error"])

    def test_rows_with_empty_cells(self):
        make_run(self.dir, invalid_rows=range(100, 200))  # vehicle 3 invalid for 10 s
        result = run_script(self.dir)
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assert_pngs(EXPECTED)

    def test_malformed_csv_cell(self):
        make_run(self.dir)
        path = os.path.join(self.dir, "trajectory.csv")
        with open(path, encoding="utf-8") as f:
            lines = f.read().splitlines()
        cells = lines[5].split(",")
        cells[3] = "garbage"
        lines[5] = ",".join(cells)
        with open(path, "w", encoding="utf-8") as f:
            f.write("\n".join(lines) + "\n")
        result = run_script(self.dir)
        self.assert_bad_input(result, "trajectory.csv")
        self.assertIn("line 6", result.stderr)
        self.assertIn("garbage", result.stderr)

    def test_malformed_csv_shapes(self):
        make_run(self.dir)
        path = os.path.join(self.dir, "trajectory.csv")
        with open(path, encoding="utf-8") as f:
            text = f.read()
        cases = {"": "empty file", "t,1.x\n": "no data rows",
                 text.replace("t,", "time,", 1): "'t'",
                 text + "1.0,2.0\n": "fields"}
        for content, fragment in cases.items():
            with open(path, "w", encoding="utf-8") as f:
                f.write(content)
            self.assert_bad_input(run_script(self.dir), fragment)

    def test_csv_missing_vehicle_columns(self):
        make_run(self.dir)
        with open(os.path.join(self.dir, "summary.json"), "w", encoding="utf-8") as f:
            json.dump({"scenario": "x", "complete": True,
                       "vehicles": VEHICLES + [{"id": 7, "leader": 1, "offset_m": [1, 0, 0]}]},
                      f)
        self.assert_bad_input(run_script(self.dir), "vehicle 7")

    def test_missing_or_malformed_summary(self):
        make_run(self.dir)
        path = os.path.join(self.dir, "summary.json")
        os.remove(path)
        self.assert_bad_input(run_script(self.dir), "summary.json")
        bad = ["{not json", "[]", json.dumps({"vehicles": []}),
               json.dumps({"vehicles": [{"id": 1, "leader": 9}]}),
               json.dumps({"vehicles": [{"id": 1, "leader": 2}, {"id": 2, "leader": 1}]}),
               json.dumps({"vehicles": [{"id": 1, "leader": None, "offset_m": [1, 2]}]})]
        for content in bad:
            with open(path, "w", encoding="utf-8") as f:
                f.write(content)
            self.assert_bad_input(run_script(self.dir), "summary.json")

    def test_missing_run_dir(self):
        self.assert_bad_input(run_script(os.path.join(self.dir, "nope")), "nope")


if __name__ == "__main__":
    unittest.main()
