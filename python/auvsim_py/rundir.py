"""The run directory (docs/design.md "The run directory"), read and checked.

summary.json and trajectory.csv are written by C++ (common/experiments/run_output.hpp), for every run and,
by `auvsim report`, also for a killed one (rebuilt from recording.sqlite). Nothing here
computes a metric: the numbers come from summary.json. What is computed here is only what a
figure draws: error vectors over time from the positions, and the recording's raw series.

Bad input raises InputError(path, message); the tools print it as one line and exit 2.
"""

import csv
import json
import math
import os
import sqlite3
import sys
import warnings

import numpy as np
import yaml

# All-NaN slices (a vehicle without data for a while) are expected: callers check for them.
warnings.filterwarnings("ignore", category=RuntimeWarning)

EXIT_OK = 0
EXIT_BAD_INPUT = 2


class InputError(Exception):
    """Bad input: printed as '<prog>: error: <file>: <message>', exit status 2."""

    def __init__(self, path, message):
        super().__init__(f"{path}: {message}")


def warn(prog, message):
    sys.stderr.write(f"{prog}: warning: {message}\n")


def number(x, default=math.nan):
    """x as a float if it is a JSON/YAML number (not a bool), else `default`."""
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        return default
    return float(x)


def parse_number(text):
    """A finite float from text (the recording's meta values), else None."""
    try:
        x = float(text)
        return x if math.isfinite(x) else None
    except (TypeError, ValueError):
        return None


def _load(path, parse, what):
    """parse(open file) of an existing file, which must hold a mapping (`what`)."""
    if not os.path.isfile(path):
        raise InputError(path, "file not found")
    try:
        with open(path, "r", encoding="utf-8") as f:
            doc = parse(f)
    except (OSError, UnicodeDecodeError) as e:
        raise InputError(path, f"cannot read: {e}")
    except json.JSONDecodeError as e:
        raise InputError(path, f"not valid JSON: {e.msg} at line {e.lineno} column {e.colno}")
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f"line {mark.line + 1}: " if mark is not None else ""
        raise InputError(path, f"not valid YAML: {where}{getattr(e, 'problem', None) or e}")
    if not isinstance(doc, dict):
        raise InputError(path, f"top level must be {what}")
    return doc


def load_json(path):
    return _load(path, json.load, "a JSON object")


def load_yaml(path):
    """A YAML mapping (python3-yaml, safe loader)."""
    return _load(path, yaml.safe_load, "a mapping")


class Vehicle:
    def __init__(self, vid, leader, offset):
        self.id = vid          # int
        self.leader = leader   # int or None
        self.offset = offset   # numpy (3,) NED offset d w.r.t. its leader (m)


def vehicles_from(doc, path):
    """The vehicles (id, leader, offset_m) of summary.json, checked: unique ids, known
    leaders, no cycle, at least one global leader."""
    vlist = doc.get("vehicles")
    if not isinstance(vlist, list) or not vlist:
        raise InputError(path, "'vehicles' must be a non-empty list")
    vehicles = []
    for i, v in enumerate(vlist):
        where = f"vehicles[{i}]"
        if not isinstance(v, dict):
            raise InputError(path, f"{where} must be an object")
        vid = v.get("id")
        if not isinstance(vid, int) or isinstance(vid, bool):
            raise InputError(path, f"{where}.id must be an integer")
        leader = v.get("leader")
        if leader is not None and (not isinstance(leader, int) or isinstance(leader, bool)):
            raise InputError(path, f"{where}.leader must be an integer or null")
        off = v.get("offset_m", [0.0, 0.0, 0.0])
        if (not isinstance(off, list) or len(off) != 3 or
                not all(isinstance(c, (int, float)) and not isinstance(c, bool) for c in off)):
            raise InputError(path, f"{where}.offset_m must be a list of 3 numbers")
        vehicles.append(Vehicle(vid, leader, np.array(off, dtype=float)))
    ids = [v.id for v in vehicles]
    if len(set(ids)) != len(ids):
        raise InputError(path, f"duplicate vehicle ids in {ids}")
    by_id = {v.id: v for v in vehicles}
    for v in vehicles:
        if v.leader is not None and v.leader not in by_id:
            raise InputError(path, f"vehicle {v.id} follows vehicle {v.leader}, which is not listed")
    if not any(v.leader is None for v in vehicles):
        raise InputError(path, "no global leader (a vehicle with \"leader\": null)")
    for v in vehicles:
        seen, cur = set(), v
        while cur.leader is not None:
            if cur.id in seen:
                raise InputError(path, f"the leader chain of vehicle {v.id} has a cycle")
            seen.add(cur.id)
            cur = by_id[cur.leader]
    return vehicles


def _parse_float(text):
    text = text.strip()
    if text == "" or text.lower() in ("nan", "null"):
        return math.nan  # an empty cell: that vehicle has no valid state in that row
    return float(text)


def load_trajectory(path):
    """trajectory.csv -> {column: numpy array}; empty cells are NaN."""
    if not os.path.isfile(path):
        raise InputError(path, "file not found")
    try:
        with open(path, "r", encoding="utf-8", newline="") as f:
            reader = csv.reader(f)
            header = next(reader, None)
            if not header:
                raise InputError(path, "empty file (no header row)")
            header = [h.strip() for h in header]
            if header[0] != "t":
                raise InputError(path, "the first column of the header must be 't'")
            if len(set(header)) != len(header):
                dup = sorted({h for h in header if header.count(h) > 1})
                raise InputError(path, f"duplicate header columns {dup}")
            rows = []
            for row in reader:
                if not row or (len(row) == 1 and not row[0].strip()):
                    continue  # blank line
                if len(row) != len(header):
                    raise InputError(path, f"line {reader.line_num}: {len(row)} fields, "
                                           f"header has {len(header)}")
                try:
                    rows.append([_parse_float(c) for c in row])
                except ValueError:
                    bad = next(c for c in row if not _is_number(c))
                    raise InputError(path, f"line {reader.line_num}: not a number: {bad!r}")
    except (OSError, UnicodeDecodeError, csv.Error) as e:
        raise InputError(path, f"cannot read: {e}")
    if not rows:
        raise InputError(path, "no data rows")
    data = np.array(rows, dtype=float)
    if not np.all(np.isfinite(data[:, 0])):
        raise InputError(path, "column 't' has empty or non-finite values")
    return {name: data[:, j] for j, name in enumerate(header)}


def _is_number(text):
    try:
        _parse_float(text)
        return True
    except ValueError:
        return False


class Trajectory:
    """Positions, desired positions and surge speeds of every vehicle on trajectory.csv's
    time base, and the error vectors the figures draw."""

    def __init__(self, path, vehicles):
        cols = load_trajectory(path)
        self.t = cols["t"]
        self.vehicles = vehicles
        self.by_id = {v.id: v for v in vehicles}
        self.leader = next(v for v in vehicles if v.leader is None)
        self.followers = [v for v in vehicles if v.leader is not None]
        self.pos, self.desired, self.u = {}, {}, {}
        # The vehicle's own position estimate and the asked / delivered control, where the
        # run reports them (older runs and foreign files may lack the columns).
        self.estimate, self.tau, self.tau_delivered = {}, {}, {}
        for v in vehicles:
            names = [f"{v.id}.{c}" for c in "xyz"]
            missing = [n for n in names if n not in cols]
            if missing:
                raise InputError(path, f"no columns {missing} for vehicle {v.id} "
                                       "listed in summary.json")
            self.pos[v.id] = np.column_stack([cols[n] for n in names])
            dn = [f"{v.id}.{c}" for c in ("xd", "yd", "zd")]
            if all(n in cols for n in dn):
                self.desired[v.id] = np.column_stack([cols[n] for n in dn])
            if f"{v.id}.u" in cols:
                self.u[v.id] = cols[f"{v.id}.u"]
            for store, names in ((self.estimate, ("xe", "ye", "ze")),
                                 (self.tau, ("tauX", "tauM", "tauN")),
                                 (self.tau_delivered, ("tauX_dlv", "tauM_dlv", "tauN_dlv"))):
                full = [f"{v.id}.{c}" for c in names]
                if all(n in cols for n in full):
                    store[v.id] = np.column_stack([cols[n] for n in full])
        self.t_end = float(np.nanmax(self.t)) if self.t.size else 0.0

    def root_and_offset(self, v):
        """The global leader at the top of v's chain and the summed offset D (NED, m)."""
        total, cur = np.zeros(3), v
        while cur.leader is not None:
            total = total + cur.offset
            cur = self.by_id[cur.leader]
        return cur, total

    def pair_error(self, v):
        """eta1_f - eta1_leader - d, shape (n, 3), from the positions."""
        return self.pos[v.id] - self.pos[v.leader] - v.offset

    def shape_error(self, v):
        """eta1_f - eta1_gl - D, D the sum of the offsets along the chain."""
        root, total = self.root_and_offset(v)
        return self.pos[v.id] - self.pos[root.id] - total

    def worst_pair(self):
        """|pair error| of the worst follower at every sample (NaN where none is known)."""
        if not self.followers:
            return np.full(self.t.size, np.nan)
        return np.nanmax(np.column_stack([np.linalg.norm(self.pair_error(v), axis=1)
                                          for v in self.followers]), axis=1)


EVENT_LOG_POINTS = 20000  # per link and kind, at most, for the plot


class Recording:
    """recording.sqlite (recording/recording.hpp), the raw series the report
    draws: truth per vehicle, link_stats per link, events and the per-sample event log."""

    def __init__(self, path):
        self.path = path
        db, tables = self._open(path)
        try:
            self.meta = {str(k): str(v) for k, v in db.execute("SELECT key, value FROM meta")}
            self.truth = self._truth(db)
            self.links = self._links(db) if "link_stats" in tables else {}
            self.event_log = self._event_log(db) if "link_events" in tables else None
        except sqlite3.Error as e:
            raise InputError(path, f"cannot read the recording: {e}")
        finally:
            db.close()

    @property
    def complete(self):
        return self.meta.get("complete") == "1"

    @staticmethod
    def _open(path):
        """Read-write first, so SQLite can recover a killed writer's WAL."""
        try:
            try:
                db = sqlite3.connect(path)
                db.execute("SELECT count(*) FROM sqlite_master").fetchone()
            except sqlite3.OperationalError:
                db = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
                db.execute("SELECT count(*) FROM sqlite_master").fetchone()
            tables = {r[0] for r in db.execute("SELECT name FROM sqlite_master WHERE "
                                               "type='table'")}
        except sqlite3.Error as e:
            raise InputError(path, f"not a readable SQLite recording: {e}")
        missing = {"truth", "meta"} - tables
        if missing:
            raise InputError(path, "not an auvsim recording (no table "
                                   f"{', '.join(sorted(missing))})")
        return db, tables

    @staticmethod
    def _columns(db, table):
        return [r[1] for r in db.execute(f"PRAGMA table_info({table})")]

    def _truth(self, db):
        cols = self._columns(db, "truth")
        want = [c for c in ("t", "id", "info_age") if c in cols]
        if "t" not in want or "id" not in want:
            raise InputError(self.path, "table truth lacks columns t, id")
        rows = db.execute(f"SELECT {', '.join(want)} FROM truth ORDER BY id, t").fetchall()
        out = {}
        if rows:
            arr = np.array(rows, dtype=float)
            ids = arr[:, 1].astype(int)
            for vid in np.unique(ids):
                sel = arr[ids == vid]
                out[int(vid)] = {c: sel[:, j] for j, c in enumerate(want)}
        return out

    def _links(self, db):
        cols = self._columns(db, "link_stats")
        want = [c for c in ("t", "src", "dst", "sent", "delivered", "dropped", "delay_p50",
                            "delay_p99", "unintended_gaps") if c in cols]
        out = {}
        for row in db.execute(f"SELECT {', '.join(want)} FROM link_stats ORDER BY src, dst, t"):
            r = dict(zip(want, row))
            out.setdefault((int(r["src"]), int(r["dst"])), []).append(r)
        return out

    def _event_log(self, db):
        """Counts by link, fate and reason (exact), lateness t_out - t_rx quantiles, and per
        link a subsample of (t_in, delay) for delivered samples and (t_in, reason) for
        dropped ones; None if the table is empty."""
        counts = db.execute("SELECT src, dst, fate, coalesce(reason, ''), count(*) FROM "
                            "link_events GROUP BY src, dst, fate, reason ORDER BY src, dst")
        counts = counts.fetchall()
        if not counts:
            return None
        log = {"counts": {}, "points": {}, "lateness": {}}
        for src, dst, fate, reason, n in counts:
            log["counts"].setdefault((int(src), int(dst)), {})[(str(fate), str(reason))] = int(n)
        for key in log["counts"]:
            n = sum(c for (f, _), c in log["counts"][key].items() if f != "dropped")
            step = max(1, n // EVENT_LOG_POINTS)
            rows = db.execute("SELECT t_in, t_out - t_tx, t_out - t_rx FROM link_events WHERE "
                              "src = ? AND dst = ? AND fate != 'dropped' AND t_in IS NOT NULL",
                              key).fetchall()
            arr = np.array(rows, dtype=float).reshape(-1, 3)
            late = arr[:, 2]
            log["lateness"][key] = (
                {"p50": float(np.quantile(late, 0.5)), "p99": float(np.quantile(late, 0.99)),
                 "max": float(late.max())} if late.size else None)
            drops = db.execute("SELECT t_in, reason FROM link_events WHERE src = ? AND dst = ? "
                               "AND fate = 'dropped' AND t_in IS NOT NULL", key).fetchall()
            dstep = max(1, len(drops) // EVENT_LOG_POINTS)
            log["points"][key] = {"delivered": arr[::step, :2], "dropped": drops[::dstep]}
        return log

    def link_series(self):
        """{(src, dst): arrays}: per-interval delivery ratio from the differenced counters,
        send rate, delay p50 / p99, for the links figure."""
        out = {}
        for key, rows in self.links.items():
            g = lambda c: np.array([number(r.get(c)) for r in rows])  # noqa: E731
            t, sent, deliv, drop = g("t"), g("sent"), g("delivered"), g("dropped")
            d_del, d_drop = np.diff(deliv), np.diff(drop)
            with np.errstate(invalid="ignore", divide="ignore"):
                ratio = np.where(d_del + d_drop > 0, d_del / (d_del + d_drop), np.nan)
                rate = np.diff(sent) / np.diff(t)
            out[key] = {"t": t, "tm": t[1:], "ratio": ratio, "sent_rate": rate,
                        "p50": g("delay_p50"), "p99": g("delay_p99")}
        return out


class RunDir:
    """A run directory as the report and the plots read it: summary.json (the metrics),
    trajectory.csv (what the figures draw), scenario.yaml and recording.sqlite if present."""

    def __init__(self, run_dir, with_extras=False):
        if not os.path.isdir(run_dir):
            raise InputError(run_dir, "not a directory")
        self.dir = run_dir
        p = lambda name: os.path.join(run_dir, name)  # noqa: E731
        have = {n: os.path.isfile(p(n)) for n in ("summary.json", "trajectory.csv",
                                                  "scenario.yaml", "recording.sqlite")}
        self.summary = load_json(p("summary.json")) if have["summary.json"] or \
            not with_extras else None
        self.scenario = self.recording = None
        if with_extras:
            if have["scenario.yaml"]:
                self.scenario = load_yaml(p("scenario.yaml"))
            if have["recording.sqlite"]:
                self.recording = Recording(p("recording.sqlite"))
            if not have["trajectory.csv"] and self.recording is None:
                raise InputError(run_dir, "no trajectory.csv and no recording.sqlite: nothing "
                                          "to report")
            if self.recording is not None and self.scenario is None:
                raise InputError(p("scenario.yaml"), "missing: needed with recording.sqlite")
            if self.summary is None or not have["trajectory.csv"]:
                raise InputError(p("summary.json" if self.summary is None else
                                   "trajectory.csv"),
                                 "missing: `auvsim report RUN_DIR` rebuilds it from "
                                 "recording.sqlite")
        self.vehicles = vehicles_from(self.summary, p("summary.json"))
        self.traj = Trajectory(p("trajectory.csv"), self.vehicles)
        self.complete = self.summary.get("complete", True) is not False

    @property
    def name(self):
        s = self.summary.get("scenario")
        return s if isinstance(s, str) and s else "(unnamed scenario)"

    def vehicle_summary(self, vid):
        """summary.json's entry of vehicle `vid` ({} if absent)."""
        for v in self.summary.get("vehicles") or []:
            if isinstance(v, dict) and v.get("id") == vid:
                return v
        return {}

    def phases(self):
        """The degraded phases of summary.json ('phases', common/experiments/soak.hpp), each a dict with
        t, t_end, label, worst_pair_max_m, recovery_s, recovered."""
        out = []
        for ph in self.summary.get("phases") or []:
            if not isinstance(ph, dict) or not ph.get("degraded"):
                continue
            a, b = number(ph.get("t")), number(ph.get("t_end"))
            if not (math.isfinite(a) and math.isfinite(b) and b > a):
                continue
            label = str(ph.get("profile") or "degraded")
            if ph.get("links"):
                label += f" on {ph['links']}"
            out.append(dict(ph, t=a, t_end=b, label=label))
        return out
