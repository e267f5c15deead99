"""Tests of python/auvsim_py/plot_design.py on a synthetic design-search directory.

Run: /usr/bin/python3 -m unittest tests/python/test_plot_design.py
"""

import json
import os
import subprocess
import sys
import tempfile
import unittest

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, os.pardir, "python",
                      "auvsim_py", "plot_design.py")
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
HEADER = ("modem,design,vehicles,seeds,held,worst_pair_max_m,update_interval_s,airtime_share,"
          "cycle_s,payload_bits,cpu_s,error")


def make_search(directory, with_points=True):
    rows = [HEADER]
    if with_points:
        for modem in ("fsk", "psk"):
            for design, limit in (("star+listened", 24), ("chain+all", 3)):
                for n in range(2, 25):
                    held = 3 if n <= limit else 1
                    err = 0.7 if n <= limit else 5.0
                    rows.append(f"{modem},{design},{n},{3 if held == 3 else 1},{held},{err},"
                                f"1.0,0.5,1.0,56,0.01,")
                    if held != 3:
                        break
    with open(os.path.join(directory, "points.csv"), "w") as f:
        f.write("\n".join(rows) + "\n")
    frontier = {"modems": [{"modem": m, "largest": 24,
                            "designs": [{"design": "star+listened", "vehicles": 24}]}
                           for m in ("fsk", "psk")]}
    with open(os.path.join(directory, "frontier.json"), "w") as f:
        json.dump(frontier, f)


def run(directory):
    return subprocess.run([sys.executable, SCRIPT, directory], capture_output=True, text=True,
                          check=False)


class PlotDesignTest(unittest.TestCase):
    def test_writes_a_png(self):
        with tempfile.TemporaryDirectory() as d:
            make_search(d)
            r = run(d)
            self.assertEqual(r.returncode, 0, r.stderr)
            with open(os.path.join(d, "frontier.png"), "rb") as f:
                self.assertEqual(f.read(8), PNG_MAGIC)

    def test_no_points_is_an_error(self):
        with tempfile.TemporaryDirectory() as d:
            make_search(d, with_points=False)
            r = run(d)
            self.assertNotEqual(r.returncode, 0)
            self.assertFalse(os.path.exists(os.path.join(d, "frontier.png")))

    def test_usage_without_a_directory(self):
        r = subprocess.run([sys.executable, SCRIPT], capture_output=True, text=True, check=False)
        self.assertEqual(r.returncode, 2)


if __name__ == "__main__":
    unittest.main()
