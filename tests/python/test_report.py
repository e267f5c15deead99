"""Tests of python/auvsim_py/make_report.py: an in-process style run directory, a killed
distributed run that left only recording.sqlite, and malformed inputs.

Run: /usr/bin/python3 -m unittest tests/python/test_report.py
"""

import base64
import json
import math
import os
import re
import sqlite3
import subprocess
import sys
import tempfile
import unittest

TOOLS = os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, os.pardir, "python")
SCRIPT = os.path.join(TOOLS, "auvsim_py", "make_report.py")
COLUMNS = ("x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r", "tauX", "tauM",
           "tauN", "xd", "yd", "zd")
VEHICLES = [{"id": 1, "leader": None, "offset_m": [0, 0, 0]},
            {"id": 2, "leader": 1, "offset_m": [8, 8, 0]},
            {"id": 3, "leader": 2, "offset_m": [0, -16, -3]}]
STEADY = (0.3, -0.2, 0.1)  # m: each follower's steady pair error

ROOT = os.path.normpath(os.path.join(TOOLS, os.pardir))
VEHICLE_FILE = os.path.join(ROOT, "deploy", "vehicles", "remus100.yaml")
# `auvsim report` (the C++ front end) rebuilds a killed run's summary.json from its recording.
AUVSIM = os.environ.get("AUVSIM_BIN", os.path.join(ROOT, "build", "bin", "auvsim"))

SCENARIO_YAML = """# Resolved scenario (synthetic, for the report test).
name: synth_chain
seed: 7
duration_s: {duration}
step_ms: 10
record_hz: 10
vehicle_file: """ + VEHICLE_FILE + """
leader_trajectory: {{type: line, origin_m: [0, 0, 5], velocity_mps: [1, 0.5, 0]}}
communication:
  mode: sampled
  rate_hz: 2
  link_profile: ideal
metrics:
  transient_s: 10
  settle_threshold_m: 1
  tolerance_m: 2
link_schedule:
  - {{at_s: 20, duration_s: 10, links: 1-2, profile: harsh}}
vehicles:
  - id: 1
    initial:
      position_m: [0, 0, 0]
  - id: 2
    leader: 1
    offset_m: [8, 8, 0]     # NED
    initial: {{position_m: [0, 1, 0]}}
  - id: 3
    leader: 2
    offset_m: [0, -16, -3]
    initial: {{position_m: [0, -1, 0]}}
"""


def states(t):
    """Positions, desired positions and surge speeds of the fake chain at time t: the leader
    converges onto X = t, Y = 0.5 t, Z = 5; each follower onto its leader + offset + STEADY;
    during the degraded phase (20-30 s) follower 2's error grows by up to 2 m, and decays."""
    decay = math.exp(-t / 3.0)
    bump = 0.0
    if 20.0 <= t < 30.0:
        bump = 0.2 * (t - 20.0)
    elif t >= 30.0:
        bump = 2.0 * math.exp(-(t - 30.0) / 1.5)
    pos, desired, u = {}, {}, {}
    desired[1] = (t, 0.5 * t, 5.0)
    pos[1] = (t - 3.0 * decay, 0.5 * t + 2.0 * decay, 5.0 - 5.0 * decay)
    u[1] = 1.1 - decay
    for v in VEHICLES[1:]:
        lp = pos[v["leader"]]
        d = v["offset_m"]
        desired[v["id"]] = tuple(lp[j] + d[j] for j in range(3))
        extra = (bump, 0.0, 0.0) if v["id"] == 2 else (0.0, 0.0, 0.0)
        pos[v["id"]] = tuple(desired[v["id"]][j] + STEADY[j] + extra[j] -
                             (d[j] + STEADY[j]) * decay for j in range(3))
        u[v["id"]] = -1.05 + decay if v["id"] == 3 else 1.1 - decay
    return pos, desired, u


def make_in_process_run(directory, duration=60.0, rate=10.0):
    cols = ["t"] + [f"{v['id']}.{c}" for v in VEHICLES for c in COLUMNS]
    lines = [",".join(cols)]
    n = int(duration * rate) + 1
    for k in range(n):
        t = k / rate
        pos, desired, u = states(t)
        row = [f"{t:.10g}"]
        for v in VEHICLES:
            vid = v["id"]
            row += [f"{x:.10g}" for x in list(pos[vid]) + [0.0, 0.0, 0.46, u[vid], 0, 0, 0, 0, 0,
                                                            1.0, 0.1, -0.2] + list(desired[vid])]
        lines.append(",".join(row))
    with open(os.path.join(directory, "trajectory.csv"), "w", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")
    with open(os.path.join(directory, "scenario.yaml"), "w", encoding="utf-8") as f:
        f.write(SCENARIO_YAML.format(duration=duration))

    def stats(rms, p95, mx, settle):
        return {"rms_m": rms, "p95_m": p95, "max_m": mx, "mean_m": rms, "final_m": rms,
                "settle_time_s": settle, "within_tolerance": 1.0,
                "mean_vector_m": [0.3, -0.2, 0.1], "samples": 500}
    summary = {
        "scenario": "synth_chain", "mode": "in_process", "complete": True, "diverged": False,
        "failure": None, "seed": 7, "duration_s": duration, "simulated_s": duration,
        "step_s": 0.01,
        "communication": {"mode": "sampled", "rate_hz": 2.0, "link_profile": "ideal"},
        "metrics_window": {"transient_s": 10.0, "settle_threshold_m": 1.0, "tolerance_m": 2.0},
        "vehicles": [
            {"id": 1, "leader": None, "role": "global_leader", "offset_m": [0, 0, 0],
             "mean_u_mps": 1.09, "travel": "forward",
             "tracking_error": stats(0.0123, 0.0234, 0.0345, 4.5)},
            {"id": 2, "leader": 1, "role": "follower", "offset_m": [8, 8, 0],
             "mean_u_mps": 1.09, "travel": "forward",
             "pair_error": stats(0.4567, 1.2345, 2.3456, 33.3),
             "shape_error": stats(0.4568, 1.2, 2.3, 33.3),
             "info_age_s": {"mean": 0.25, "max": 0.5}},
            {"id": 3, "leader": 2, "role": "follower", "offset_m": [0, -16, -3],
             "mean_u_mps": -1.04, "travel": "tail_first",
             "pair_error": stats(0.3742, 0.3743, 0.3744, None),
             "shape_error": stats(0.7891, 0.8, 0.9, None),
             "info_age_s": {"mean": 0.25, "max": 0.5}}],
        "formation": {"leader_rms_m": 0.0123, "worst_pair_rms_m": 0.4567, "worst_pair_id": 2,
                      "worst_pair_max_m": 2.3456, "shape_rms_m": 0.6543, "shape_max_m": 2.3,
                      "converged": False},
        "links": [{"src": 1, "dst": 2, "sent": 120, "delivered": 90, "dropped": 30,
                   "in_flight": 0, "duplicated": 0, "unintended_gaps": 0,
                   "delivery_ratio": 0.75,
                   "delay_s": {"mean": 0.3, "p50": 0.2718, "p99": 0.9876, "max": 1.2},
                   "dropped_by_reason": {"bernoulli": 25, "blackout": 5}},
                  {"src": 2, "dst": 3, "sent": 120, "delivered": 120, "dropped": 0,
                   "in_flight": 0, "duplicated": 0, "unintended_gaps": 0,
                   "delivery_ratio": 1.0,
                   "delay_s": {"mean": 0.1, "p50": 0.1, "p99": 0.1, "max": 0.1},
                   "dropped_by_reason": {}}],
        "events": [
            {"t": 20.0, "kind": "link_profile", "link": "1-2", "from": "ideal", "to": "harsh",
             "t_end": None, "issuer": "link_schedule[0]", "text": "1-2 -> harsh"},
            {"t": 30.0, "kind": "link_profile", "link": "1-2", "from": "harsh", "to": "ideal",
             "t_end": None, "issuer": "link_schedule[0]", "text": "1-2 -> ideal"}],
        "phases": [
            {"t": 0.0, "t_end": 20.0, "profile": "baseline", "links": None, "degraded": False,
             "worst_pair_rms_m": 0.37, "worst_pair_max_m": 0.4, "samples": 100,
             "recovery_s": None, "recovered": True},
            {"t": 20.0, "t_end": 30.0, "profile": "harsh", "links": "1-2", "degraded": True,
             "worst_pair_rms_m": 1.2, "worst_pair_max_m": 2.3456, "samples": 100,
             "recovery_s": 1.7, "recovered": True},
            {"t": 30.0, "t_end": duration, "profile": "baseline", "links": None,
             "degraded": False, "worst_pair_rms_m": 0.4, "worst_pair_max_m": 2.0,
             "samples": 300, "recovery_s": None, "recovered": True}],
        "numbers": {"real_time_factor": 1500.0, "wall_time_s": 0.04},
    }
    with open(os.path.join(directory, "summary.json"), "w", encoding="utf-8") as f:
        json.dump(summary, f, indent=2)


def make_medium_run(directory):
    """The in-process run on a shared medium: summary.json carries "medium" (nodes, pairs)."""
    make_in_process_run(directory)
    path = os.path.join(directory, "summary.json")
    with open(path, encoding="utf-8") as f:
        summary = json.load(f)
    def node(vid, emissions, received, overheard):
        return {"id": vid, "sender": {"emissions": emissions, "no_fit": 0, "airtime_s": 12.5},
                "received": received, "overheard": overheard}
    summary["medium"] = {
        "profile": "medium_tdma_synth", "mac": "tdma", "mode": "physics", "airtime_s": 0.5,
        "cycle_s": 2.5,
        "nodes": [node(1, 25, {"delivered": 31, "collision": 19}, 31),
                  node(2, 25, {"delivered": 44, "noise": 6}, 23),
                  node(3, 25, {"delivered": 38, "half_duplex": 12}, 17)],
        "pairs": [{"src": 1, "dst": 2, "listened": True, "outcomes": {"delivered": 21}},
                  {"src": 2, "dst": 3, "listened": True, "outcomes": {"delivered": 21}}]}
    with open(path, "w", encoding="utf-8") as f:
        json.dump(summary, f, indent=2)


def recording_schema():
    """The formation monitor's recording schema, as recording/recording.cpp creates it."""
    with open(os.path.join(ROOT, "recording", "recording.cpp"), encoding="utf-8") as f:
        return re.search(r'R"sql\((.*?)\)sql"', f.read(), re.S).group(1)


RECORDING_SCHEMA = recording_schema()
# The truth columns a killed recording fills (without the estimate and delivered-force ones).
TRUTH_COLUMNS = ("t", "id", *COLUMNS, "ticks", "overruns", "worst_tick", "accepted", "stale",
                 "rejected", "info_age", "leader_id")


def make_killed_recording(directory, t_killed=45.0, hz=10.0):
    """A recording as the formation monitor leaves it when SIGKILLed at t_killed: truth and
    link_stats up to then, meta complete = 0, no end_reason; plus scenario.yaml."""
    with open(os.path.join(directory, "scenario.yaml"), "w", encoding="utf-8") as f:
        f.write(SCENARIO_YAML.format(duration=60.0))
    db = sqlite3.connect(os.path.join(directory, "recording.sqlite"))
    db.executescript(RECORDING_SCHEMA)
    rows = []
    for k in range(int(t_killed * hz) + 1):
        t = k / hz
        pos, desired, u = states(t)
        for v in VEHICLES:
            vid = v["id"]
            if vid == 3 and k % 17 == 5:
                continue  # a lost best-effort truth sample
            age = -1.0 if v["leader"] is None else (0.5 * (t % 2.0) if not 20 <= t < 30
                                                    else t - 20.0)
            rows.append((t, vid, *pos[vid], 0, 0, 0.46, u[vid], 0, 0, 0, 0, 0, 1, 0.1, -0.2,
                         *desired[vid], k, 0, 0.001, k, 0, 0, age,
                         v["leader"] if v["leader"] is not None else -1))
    db.executemany(f"INSERT INTO truth({','.join(TRUTH_COLUMNS)}) VALUES("
                   + ",".join("?" * len(TRUTH_COLUMNS)) + ")", rows)
    lrows = []
    for k in range(int(t_killed) + 1):
        t = float(k)
        for src, dst in ((1, 2), (2, 3)):
            sent = 2 * k
            dropped = 0 if src == 2 else (k - 20 if 20 <= k < 30 else (10 if k >= 30 else 0))
            dropped = 2 * dropped
            profile = "harsh" if src == 1 and 20 <= k < 30 else "ideal"
            lrows.append((t, src, dst, sent, sent - dropped, dropped, 0, 0, 0.1, 0.1, 0.2, 0.3,
                          json.dumps({"bernoulli": dropped} if dropped else {}), profile))
    db.executemany("INSERT INTO link_stats VALUES(" + ",".join("?" * 14) + ")", lrows)
    db.executemany("INSERT INTO events VALUES(?,?,?,?,?,?,?,?)",
                   [(-2.0, "monitor_start", "recording started", None, None, None, None, None),
                    (20.0, "link_command", "links 1-2: profile harsh, duration 10 s", "1-2",
                     None, "harsh", 30.0, "link_command #1 from 'cli'"),
                    # the monitor's record of each switch (common/base/run_record.hpp RunEvent)
                    (20.0, "link_profile", "1-2: ideal -> harsh", "1-2", "ideal", "harsh", None,
                     "link_stats"),
                    (30.0, "link_profile", "1-2: harsh -> ideal", "1-2", "harsh", "ideal", None,
                     "link_stats")])
    db.executemany("INSERT INTO meta VALUES(?,?)",
                   [("scenario", "synth_chain"), ("time_scale", "5.000000"),
                    ("record_hz", "10.000"), ("duration_s", "60.000"), ("complete", "0")])
    db.commit()
    db.close()


def read(path):
    if not os.path.isfile(path):
        return ""
    with open(path, encoding="utf-8") as f:
        return f.read()


def run_report(*args):
    return subprocess.run([sys.executable, SCRIPT, *args], capture_output=True, text=True,
                          timeout=120)


def run_auvsim_report(*args):
    """`auvsim report`: rebuilds summary.json and trajectory.csv of a run that left only its
    recording (with the C++ metrics), then runs report.py."""
    if not os.access(AUVSIM, os.X_OK):
        raise unittest.SkipTest(f"{AUVSIM} not built (set AUVSIM_BIN)")
    return subprocess.run([AUVSIM, "report", *args], capture_output=True, text=True,
                          timeout=120)


def text_of(html_text):
    t = re.sub(r"<img[^>]*>", " ", html_text)
    t = re.sub(r"<style>.*?</style>", " ", t, flags=re.S)
    return re.sub(r"\s+", " ", re.sub(r"<[^>]+>", " ", t))


class SelfContained:
    def assert_self_contained(self, page):
        self.assertNotIn("http://", page)
        self.assertNotIn("https://", page)
        self.assertNotIn('src="file', page)
        self.assertNotIn("src='file", page)
        self.assertNotRegex(page, r"<link\b")
        self.assertNotRegex(page, r"<script\b[^>]*\bsrc=")
        # every image is an embedded PNG
        for src in re.findall(r"<img[^>]*\bsrc=['\"]([^'\"]*)", page):
            self.assertTrue(src.startswith("data:image/png;base64,"), src[:40])


class ReportedRun(SelfContained):
    """A run directory made once per class by `make(directory)`, and its report: cls.dir,
    cls.result (the report.py process), cls.page (report.html)."""

    @staticmethod
    def make(directory):
        raise NotImplementedError

    report = staticmethod(run_report)

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.dir = cls.tmp.name
        cls.make(cls.dir)
        cls.result = cls.report(cls.dir)
        cls.page = read(os.path.join(cls.dir, "report.html"))

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()


class InProcessRunTest(ReportedRun, unittest.TestCase):
    make = staticmethod(make_in_process_run)

    def test_written_and_self_contained(self):
        self.assertEqual(self.result.returncode, 0, self.result.stderr)
        self.assertTrue(self.page.startswith("<!DOCTYPE html>"))
        self.assert_self_contained(self.page)
        # the formation error, per-axis, Fig 10, Fig 11 plots at least
        self.assertGreaterEqual(self.page.count("data:image/png;base64,"), 4)
        # plot_run.py was run because plots/ was missing
        self.assertTrue(os.path.isfile(os.path.join(self.dir, "plots", "fig10_trajectories.png")))

    def test_header(self):
        text = text_of(self.page)
        self.assertIn("synth_chain", text)
        self.assertIn("in_process", text)
        self.assertIn("complete", text)
        self.assertNotIn("INCOMPLETE", text)
        self.assertIn("seed 7", text)

    def test_key_table_values(self):
        text = text_of(self.page)
        for value in ("0.457", "1.23", "2.35", "33.3 s", "0.374", "0.789", "0.654",
                      "0.0123"):
            self.assertIn(value, text)
        self.assertIn("tail first", text)   # vehicle 3
        self.assertIn("never", text)        # vehicle 3 never settles
        self.assertIn("AUV 2", text)        # worst pair

    def test_no_medium_section(self):
        self.assertNotIn("Shared medium", text_of(self.page))

    def test_link_table(self):
        text = text_of(self.page)
        self.assertIn("1→2", text)
        self.assertIn("0.75", text)
        self.assertIn("bernoulli 25", text)
        self.assertIn("blackout 5", text)
        self.assertIn("0.272 s", text)
        self.assertIn("0.988 s", text)
        self.assertIn("in-process run", text)  # no link time series: a note

    def test_phase_shaded_and_described(self):
        text = text_of(self.page)
        # schedule entry and its event coincide: one phase, 20 -> 30 s
        self.assertIn("20.0–30.0 s", text)
        self.assertRegex(text, r"recovered \d+(\.\d)? s after it ended")

    def test_out_option(self):
        with tempfile.TemporaryDirectory() as d:
            make_in_process_run(d, duration=3.0)
            os.makedirs(os.path.join(d, "plots"))  # Figs 10-11 present: embedded as they are
            for name in ("fig10_trajectories", "fig11_formation"):
                with open(os.path.join(d, "plots", name + ".png"), "wb") as f:
                    f.write(b"\x89PNG\r\n\x1a\n" + name.encode())
            out = os.path.join(d, "other.html")
            r = run_report(d, "--out", out)
            self.assertEqual(r.returncode, 0, r.stderr)
            page = read(out)
            self.assertFalse(os.path.exists(os.path.join(d, "report.html")))
            self.assertIn(base64.b64encode(b"\x89PNG\r\n\x1a\nfig11_formation").decode(), page)


def add_event_log(directory, t_end=45.0, rate=2.0):
    """The link_events rows `auvsim run --event-log` leaves: link 1->2 loses every third
    sample at random and every seventh to a busy modem and delivers the rest 0.25 s later
    (handed over 1 ms late), with one duplicate; link 2->3 delivers everything."""
    db = sqlite3.connect(os.path.join(directory, "recording.sqlite"))
    rows = []
    for k in range(1, int(t_end * rate) + 1):
        t = k / rate
        for src, dst in ((1, 2), (2, 3)):
            if src == 1 and k % 3 == 0:
                rows.append((src, dst, k, t, t, "dropped", "loss_random", None, None))
            elif src == 1 and k % 7 == 0:
                rows.append((src, dst, k, t, t, "dropped", "busy", None, None))
            else:
                rows.append((src, dst, k, t, t, "delivered", None, t + 0.25, t + 0.251))
    rows.append((1, 2, 1, 0.5, 0.5, "duplicate", None, 1.5, 1.5015))
    db.executemany("INSERT INTO link_events VALUES(?,?,?,?,?,?,?,?,?)", rows)
    db.commit()
    db.close()



class MediumRunTest(ReportedRun, unittest.TestCase):
    make = staticmethod(make_medium_run)

    def test_medium_table(self):
        self.assertEqual(self.result.returncode, 0, self.result.stderr)
        text = text_of(self.page)
        self.assertIn("Shared medium", text)
        self.assertIn("medium_tdma_synth", text)
        self.assertIn("MAC tdma", text)
        self.assertIn("delivered noise collision half duplex out of range not detected link "
                      "loss from leader overheard", text)
        # vehicle, emissions, airtime, no fit, the 7 outcomes, from leader, overheard
        self.assertIn("1 25 12.5 s 0 31 0 19 0 0 0 0 0 31 ", text)
        self.assertIn("2 25 12.5 s 0 44 6 0 0 0 0 0 21 23 ", text)
        self.assertIn("3 25 12.5 s 0 38 0 0 12 0 0 0 21 17 ", text)

class EventLogTest(ReportedRun, unittest.TestCase):
    report = staticmethod(run_auvsim_report)

    @staticmethod
    def make(directory):
        make_killed_recording(directory)
        add_event_log(directory)

    def test_section_with_exact_counts(self):
        self.assertEqual(self.result.returncode, 0, self.result.stderr)
        self.assert_self_contained(self.page)
        text = text_of(self.page)
        self.assertIn("Per-sample event log", text)
        n = 90  # samples 1..90 at 2 Hz over 45 s
        lost = len([k for k in range(1, n + 1) if k % 3 == 0])
        busy = len([k for k in range(1, n + 1) if k % 3 != 0 and k % 7 == 0])
        self.assertIn(f"1→2 {n} {n - lost - busy} 1 busy {busy}, loss_random {lost}", text)
        self.assertIn(f"2→3 {n} {n} 0 —", text)
        # lateness t_out - t_rx (ms): 1 ms for every sample, 1.5 ms for the duplicate
        self.assertRegex(text, r"loss_random \d+ 1\.00 / 1\.\d\d / 1\.5 2→3")
        self.assertIn("2→3 90 90 0 — 1.00 / 1.00 / 1.0", text)

    def test_without_event_log_no_section(self):
        with tempfile.TemporaryDirectory() as d:
            make_killed_recording(d)
            r = run_auvsim_report(d)
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertNotIn("Per-sample event log", text_of(read(os.path.join(d, "report.html"))))


def add_estimate_and_delivered(directory, drift_mps=0.01, limited_until_s=30.0):
    """Adds the columns a run with navigation error and real actuators writes: AUV 2's
    estimate drifts north at drift_mps, the others know their truth; AUV 3's propeller gives
    half the asked tauX (0.5 of 1.0 N) until limited_until_s, everything else is delivered."""
    path = os.path.join(directory, "trajectory.csv")
    with open(path, encoding="utf-8") as f:
        lines = f.read().split()
    header = lines[0].split(",")
    out = [",".join(header + [f"{v['id']}.{c}" for v in VEHICLES
                              for c in ("xe", "ye", "ze", "tauX_dlv", "tauM_dlv", "tauN_dlv")])]
    for line in lines[1:]:
        cells = line.split(",")
        t = float(cells[0])
        row = dict(zip(header, cells))
        for v in VEHICLES:
            vid = v["id"]
            est = [float(row[f"{vid}.{c}"]) for c in "xyz"]
            if vid == 2:
                est[0] += drift_mps * t
            tau = [float(row[f"{vid}.{c}"]) for c in ("tauX", "tauM", "tauN")]
            if vid == 3 and t < limited_until_s:
                tau[0] *= 0.5
            cells += [f"{x:.10g}" for x in est + tau]
        out.append(",".join(cells))
    with open(path, "w", encoding="utf-8") as f:
        f.write("\n".join(out) + "\n")


class EstimateAndActuatorsTest(ReportedRun, unittest.TestCase):
    @staticmethod
    def make(directory):
        make_in_process_run(directory)
        add_estimate_and_delivered(directory)

    def test_navigation_error_drawn_and_measured(self):
        self.assertEqual(self.result.returncode, 0, self.result.stderr)
        text = text_of(self.page)
        self.assertIn("Navigation: estimate against truth", text)
        # 0.01 m/s over 60 s: 0.6 m at the end, the others exact
        self.assertIn("the largest navigation error is 0.6 m (AUV 2)", text)
        self.assertIn("off by 0 to 0.6 m", text)

    def test_actuator_shortfall_drawn_and_measured(self):
        text = text_of(self.page)
        self.assertIn("Actuators: control asked and delivered", text)
        self.assertIn("fell short by up to 0.5, 0, 0 (X N, M N m, N N m)", text)
        # samples 0..29.9 s of 0..60 s at 10 Hz are limited: 300 of 601
        self.assertIn(f"AUV 3 got less than asked (by more than 1 %) in {100 * 300 / 601:.0f} %",
                      text)

    def test_plain_run_says_what_it_lacks(self):
        with tempfile.TemporaryDirectory() as d:
            make_in_process_run(d, duration=3.0)
            r = run_report(d)
            self.assertEqual(r.returncode, 0, r.stderr)
            text = text_of(read(os.path.join(d, "report.html")))
            self.assertIn("has no position estimates (xe ye ze)", text)
            self.assertIn("has no delivered control", text)

    def test_ideal_run_says_estimate_is_truth(self):
        with tempfile.TemporaryDirectory() as d:
            make_in_process_run(d, duration=3.0)
            add_estimate_and_delivered(d, drift_mps=0.0, limited_until_s=-1.0)
            r = run_report(d)
            self.assertEqual(r.returncode, 0, r.stderr)
            text = text_of(read(os.path.join(d, "report.html")))
            self.assertIn("equals its true position", text)
            self.assertIn("delivered exactly the control asked", text)


class KilledRunTest(ReportedRun, unittest.TestCase):
    make = staticmethod(make_killed_recording)
    report = staticmethod(run_auvsim_report)

    def test_built_and_marked_incomplete(self):
        self.assertEqual(self.result.returncode, 0, self.result.stderr)
        self.assert_self_contained(self.page)
        text = text_of(self.page)
        self.assertIn("INCOMPLETE", text)
        self.assertIn("not closed", text)
        self.assertIn("recording.sqlite", text)
        self.assertIn("distributed", text)
        self.assertIn("5 sim s per real s", text)
        # formation error, axes, Figs 10-11, links, information age
        self.assertGreaterEqual(self.page.count("data:image/png;base64,"), 6)

    def test_pair_errors_rebuilt_from_truth(self):
        text = text_of(self.page)
        # vehicle 3's pair error is exactly |STEADY| after the transient
        self.assertIn(f"{math.sqrt(sum(c * c for c in STEADY)):.3g}", text)
        self.assertIn("(computed)", text)

    def test_links_and_info_age_from_recording(self):
        text = text_of(self.page)
        self.assertIn("1→2", text)
        self.assertIn("bernoulli 20", text)
        self.assertRegex(text, r"lowest delivery ratio in one interval 0\.00 on link 1→2")
        self.assertIn("information age", text)

    def test_degradation_phase_from_event_and_profile_column(self):
        text = text_of(self.page)
        # the link_command event (20 s + 10 s), the link_profile switches there and back and
        # the profile column (harsh 20-30 s) are one phase
        self.assertIn("20.0–30.0 s", text)
        self.assertIn("phase 1 (", text)
        self.assertNotIn("phase 2 (", text)
        self.assertRegex(text, r"recovered \d+(\.\d)? s after it ended")


class BadInputTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = self.tmp.name

    def tearDown(self):
        self.tmp.cleanup()

    def assert_bad(self, run_dir, fragment):
        r = run_report(run_dir)
        self.assertEqual(r.returncode, 2, r.stdout + r.stderr)
        self.assertNotIn("Traceback", r.stderr)
        lines = r.stderr.strip().splitlines()
        self.assertEqual(len(lines), 1, r.stderr)
        self.assertIn(fragment, lines[0])
        self.assertTrue(lines[0].startswith("make_report.py: error: "), lines[0])

    def test_missing_directory(self):
        self.assert_bad(os.path.join(self.dir, "nope"), "nope: not a directory")

    def test_empty_directory(self):
        self.assert_bad(self.dir, "no trajectory.csv and no recording.sqlite")

    def test_malformed_summary(self):
        make_in_process_run(self.dir, duration=5.0)
        with open(os.path.join(self.dir, "summary.json"), "w", encoding="utf-8") as f:
            f.write('{"scenario": "x", "vehicles": [')
        self.assert_bad(self.dir, "summary.json: not valid JSON")

    def test_corrupt_recording(self):
        with open(os.path.join(self.dir, "recording.sqlite"), "wb") as f:
            f.write(b"this is not an sqlite file" * 100)
        self.assert_bad(self.dir, "recording.sqlite: not a readable SQLite recording")

    def test_recording_without_scenario(self):
        make_killed_recording(self.dir, t_killed=3.0)
        os.remove(os.path.join(self.dir, "scenario.yaml"))
        self.assert_bad(self.dir, "scenario.yaml: missing")

    def test_malformed_scenario_for_recording(self):
        make_killed_recording(self.dir, t_killed=3.0)
        with open(os.path.join(self.dir, "scenario.yaml"), "w", encoding="utf-8") as f:
            f.write("vehicles:\n  - id: [1, 2\n")
        self.assert_bad(self.dir, "scenario.yaml: not valid YAML")


class ScenarioYamlTest(unittest.TestCase):
    def test_scenario_read_with_python3_yaml(self):
        sys.path.insert(0, TOOLS)
        from auvsim_py import rundir
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "scenario.yaml")
            with open(path, "w", encoding="utf-8") as f:
                f.write(SCENARIO_YAML.format(duration=60.0))
            doc = rundir.load_yaml(path)
            self.assertEqual(doc["vehicles"][1], {"id": 2, "leader": 1, "offset_m": [8, 8, 0],
                                                  "initial": {"position_m": [0, 1, 0]}})
            self.assertEqual(doc["link_schedule"], [{"at_s": 20, "duration_s": 10,
                                                     "links": "1-2", "profile": "harsh"}])
            with open(path, "w", encoding="utf-8") as f:
                f.write("description: a [60 s, 90 s) window # c\n")
            self.assertEqual(rundir.load_yaml(path), {"description": "a [60 s, 90 s) window"})


if __name__ == "__main__":
    unittest.main()
