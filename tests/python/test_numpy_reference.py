"""bench/numpy_reference.py, the independent numpy implementation of the paper scenario that
`deploy/bench.sh sim` times `auvsim sim` against, agrees with `auvsim sim`: the paper
scenario shortened to 10 s, every recorded position within 1e-9 m (they agree to about 1e-14
m: the same equations, rounded differently).

Run: /usr/bin/python3 -m unittest tests/python/test_numpy_reference.py
"""

import os
import re
import shutil
import subprocess
import sys
import tempfile
import unittest

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir,
                                     os.pardir))
REFERENCE = os.path.join(ROOT, "bench", "numpy_reference.py")
PAPER = os.path.join(ROOT, "deploy", "scenarios", "paper_prism.yaml")
AUVSIM = os.environ.get("AUVSIM_BIN", os.path.join(ROOT, "build", "bin", "auvsim"))


class NumpyReferenceTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="numpy_reference_")
        with open(PAPER, encoding="utf-8") as f:
            text = f.read()
        text = re.sub(r"(?m)^duration_s: .*$", "duration_s: 10", text)
        text = re.sub(r"(?m)^  transient_s: \S+", "  transient_s: 5", text)
        vehicles = os.path.join(ROOT, "deploy", "vehicles")
        text = text.replace("vehicle_file: ../vehicles", "vehicle_file: " + vehicles)
        self.scenario = os.path.join(self.dir, "paper_10s.yaml")
        with open(self.scenario, "w", encoding="utf-8") as f:
            f.write(text)

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def test_positions_agree_with_auvsim_sim(self):
        if not os.access(AUVSIM, os.X_OK):
            self.skipTest(AUVSIM + " not built")
        out = os.path.join(self.dir, "run")
        subprocess.run([AUVSIM, "sim", self.scenario, "--out", out, "-q"], check=True,
                       stdout=subprocess.DEVNULL)
        r = subprocess.run([sys.executable, REFERENCE, self.scenario, "--compare",
                            os.path.join(out, "trajectory.csv"), "--tolerance", "1e-9"],
                           capture_output=True, text=True, check=False)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertIn("largest position difference", r.stdout)

    def test_a_wrong_trajectory_is_caught(self):
        csv_path = os.path.join(self.dir, "trajectory.csv")
        with open(csv_path, "w", encoding="utf-8") as f:
            f.write("t," + ",".join("%d.%s" % (i, c) for i in range(1, 7) for c in "xyz") + "\n")
            for k in range(101):
                f.write("%r," % (k * 0.1) + ",".join(["0"] * 18) + "\n")
        r = subprocess.run([sys.executable, REFERENCE, self.scenario, "--compare", csv_path],
                           capture_output=True, text=True, check=False)
        self.assertEqual(r.returncode, 1, r.stdout + r.stderr)
        self.assertIn("FAILED", r.stdout)


if __name__ == "__main__":
    unittest.main()
