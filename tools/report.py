#!/usr/bin/env python3
"""Write a self-contained HTML report of one auvsim run directory.

Usage: report.py RUN_DIR [--out FILE]

Reads what the run directory holds (docs/design.md, "The run directory"): summary.json,
trajectory.csv, scenario.yaml, plots/ and, for distributed runs, recording.sqlite. Writes
RUN_DIR/report.html (or FILE): one page with every image embedded (base64 PNG) and inline CSS,
no external resource, for a control engineer to read:

  * header: scenario, mode, complete / INCOMPLETE (and why), seed, duration, time scale;
  * key table per vehicle (role, leader, travel direction, pair error RMS / p95 / max /
    settle time, shape error RMS) and the formation summary;
  * link table (sent, delivered, delivery ratio, drops by reason, unintended gaps, delay);
  * process table (distributed runs);
  * plots, each with a sentence computed from the data: formation error over time with the
    degradation phases shaded, pair errors per axis, 3-D trajectories and formation snapshots
    (plot_run.py's Figs 10-11), delivery ratio and delay per link over time, information age
    per follower over time.

A run that was killed (no trajectory.csv / summary.json, or recording.sqlite with meta
complete = 0) is rebuilt from the recording (truth table; pair errors from scenario.yaml's
leaders and offsets) and marked INCOMPLETE.

Bad input prints one line naming the file and exits with status 2. Only the standard library,
numpy and matplotlib (Agg) are used; scenario.yaml is read by a small parser of the YAML
subset the scenarios use (block maps and lists, flow [..] / {..}, plain or quoted scalars).
"""

import argparse
import base64
import csv
import html
import io
import json
import math
import os
import re
import sqlite3
import subprocess
import sys
import warnings

PROG = "report.py"
EXIT_OK = 0
EXIT_BAD_INPUT = 2
HERE = os.path.dirname(os.path.abspath(__file__))


class InputError(Exception):
    """Bad input: printed as 'report.py: error: <file>: <message>', exit status 2."""

    def __init__(self, path, message):
        super().__init__(f"{path}: {message}")


def _environment_error(e):  # not bad input: exit status 1
    sys.stderr.write(f"{PROG}: error: needs numpy and matplotlib ({e}); on Debian: "
                     "apt-get install python3-numpy python3-matplotlib\n")
    sys.exit(1)


try:
    import numpy as np
except ImportError as _e:
    _environment_error(_e)
plt = None  # matplotlib.pyplot, imported once the input is known to be good (it is slow)


def _import_pyplot():
    global plt
    if plt is None:
        try:
            import matplotlib

            matplotlib.use("Agg")
            import matplotlib.pyplot
        except ImportError as e:
            _environment_error(e)
        plt = matplotlib.pyplot
    return plt
# All-NaN slices (a vehicle without data for a while) are expected: the code checks for them.
warnings.filterwarnings("ignore", category=RuntimeWarning)


def warn(message):
    sys.stderr.write(f"{PROG}: warning: {message}\n")


# ------------------------------------------------------------------------------------------
# A small YAML reader (the subset scenario files use)


class YamlError(Exception):
    def __init__(self, line, message):
        super().__init__(f"line {line}: {message}")


def _strip_comment(text):
    quote = None
    for i, c in enumerate(text):
        if quote:
            if c == quote:
                quote = None
        elif c in "'\"":
            quote = c
        elif c == "#" and (i == 0 or text[i - 1] in " \t"):
            return text[:i]
    return text


def _plain_scalar(text):
    s = text.strip()
    if s in ("", "~", "null", "Null", "NULL"):
        return None
    if s in ("true", "True", "TRUE"):
        return True
    if s in ("false", "False", "FALSE"):
        return False
    if len(s) >= 2 and s[0] == s[-1] and s[0] in "'\"":
        return s[1:-1]
    try:
        if re.fullmatch(r"[-+]?\d+", s):
            return int(s)
        if re.fullmatch(r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?|[-+]?\.(inf|Inf)|\.nan", s):
            return float(s.replace(".inf", "inf").replace(".Inf", "inf"))
    except ValueError:
        pass
    return s


class _Flow:
    """Recursive descent over a flow collection: [a, b], {k: v}, nested."""

    def __init__(self, text, line):
        self.s, self.i, self.line = text, 0, line

    def error(self, msg):
        raise YamlError(self.line, msg)

    def ws(self):
        while self.i < len(self.s) and self.s[self.i] in " \t\n":
            self.i += 1

    def value(self):
        self.ws()
        if self.i >= len(self.s):
            self.error("unexpected end of a flow collection")
        c = self.s[self.i]
        if c == "[":
            self.i += 1
            out = []
            self.ws()
            if self.s[self.i:self.i + 1] == "]":
                self.i += 1
                return out
            while True:
                out.append(self.value())
                self.ws()
                c = self.s[self.i:self.i + 1]
                self.i += 1
                if c == "]":
                    return out
                if c != ",":
                    self.error("expected ',' or ']' in a flow list")
        if c == "{":
            self.i += 1
            out = {}
            self.ws()
            if self.s[self.i:self.i + 1] == "}":
                self.i += 1
                return out
            while True:
                key = self.scalar(stop=":}")
                self.ws()
                if self.s[self.i:self.i + 1] != ":":
                    self.error("expected ':' in a flow map")
                self.i += 1
                out[str(key)] = self.value()
                self.ws()
                c = self.s[self.i:self.i + 1]
                self.i += 1
                if c == "}":
                    return out
                if c != ",":
                    self.error("expected ',' or '}' in a flow map")
        return self.scalar(stop=",]}")

    def scalar(self, stop):
        self.ws()
        if self.s[self.i:self.i + 1] in ("'", '"'):
            q = self.s[self.i]
            j = self.s.find(q, self.i + 1)
            if j < 0:
                self.error("unterminated quoted string")
            out = self.s[self.i + 1:j]
            self.i = j + 1
            return out
        j = self.i
        while j < len(self.s) and self.s[j] not in stop:
            if self.s[j] == ":" and ":" in stop and j + 1 < len(self.s) and self.s[j + 1] not in " \t":
                j += 1  # a colon inside a plain scalar (e.g. 10:30)
                continue
            j += 1
        out = self.s[self.i:j]
        self.i = j
        return _plain_scalar(out)


def _inline(text, line):
    t = text.strip()
    if t.startswith("[") or t.startswith("{"):
        f = _Flow(t, line)
        v = f.value()
        f.ws()
        if f.i != len(t):
            raise YamlError(line, f"unexpected text after a flow collection: {t[f.i:]!r}")
        return v
    if t in ("|", ">", "|-", ">-"):
        raise YamlError(line, "block scalars are not supported")
    return _plain_scalar(t)


_KEY = re.compile(r"^((?:\"[^\"]*\"|'[^']*'|[^\s'\"#\[\]{}][^:#]*?))\s*:(?:\s+(.*)|\s*)$")


def parse_yaml(text):
    """Parses the YAML subset of scenario files into dicts, lists and scalars."""
    lines = []
    pending = None  # (indent, text, line) of a flow collection continued on the next lines
    for n, raw in enumerate(text.splitlines(), start=1):
        if "\t" in raw[:len(raw) - len(raw.lstrip())]:
            raise YamlError(n, "tab in indentation")
        body = _strip_comment(raw).rstrip()
        if pending is not None:
            pending = (pending[0], pending[1] + " " + body.strip(), pending[2])
            if _balanced(pending[1]):
                lines.append(pending)
                pending = None
            continue
        if not body.strip() or body.strip() in ("---", "..."):
            continue
        indent = len(body) - len(body.lstrip(" "))
        entry = (indent, body.strip(), n)
        if _opens_flow(entry[1]) and not _balanced(entry[1]):
            pending = entry
            continue
        lines.append(entry)
    if pending is not None:
        raise YamlError(pending[2], "unclosed flow collection")
    if not lines:
        return None
    value, i = _block(lines, 0, lines[0][0])
    if i != len(lines):
        raise YamlError(lines[i][2], "unexpected indentation")
    return value


def _opens_flow(text):
    """Whether the value on this line starts a flow collection ([..] or {..})."""
    t = text
    while t.startswith("- "):
        t = t[2:].lstrip()
    if t.startswith(("[", "{")):
        return True
    m = _KEY.match(t)
    return bool(m and m.group(2) and m.group(2).lstrip().startswith(("[", "{")))


def _balanced(text):
    depth, quote = 0, None
    for c in text:
        if quote:
            if c == quote:
                quote = None
        elif c in "'\"":
            quote = c
        elif c in "[{":
            depth += 1
        elif c in "]}":
            depth -= 1
    return depth <= 0


def _block(lines, i, indent):
    if lines[i][1] == "-" or lines[i][1].startswith("- "):
        return _sequence(lines, i, indent)
    return _mapping(lines, i, indent)


def _sequence(lines, i, indent):
    out = []
    while i < len(lines) and lines[i][0] == indent and (lines[i][1] == "-" or
                                                         lines[i][1].startswith("- ")):
        ind, text, n = lines[i]
        rest = text[1:].lstrip()
        if not rest:
            if i + 1 < len(lines) and lines[i + 1][0] > indent:
                v, i = _block(lines, i + 1, lines[i + 1][0])
            else:
                v, i = None, i + 1
            out.append(v)
            continue
        if _KEY.match(rest) and not rest.startswith(("[", "{", "'", '"')):
            # "- key: value": a mapping whose first line starts after the dash
            inner = ind + (len(text) - len(rest))
            sub = [(inner, rest, n)] + lines[i + 1:]
            v, j = _mapping(sub, 0, inner)
            out.append(v)
            i = i + j  # j counts the replaced first line as one
            continue
        out.append(_inline(rest, n))
        i += 1
    if i < len(lines) and lines[i][0] > indent:
        raise YamlError(lines[i][2], "unexpected indentation")
    return out, i


def _mapping(lines, i, indent):
    out = {}
    while i < len(lines) and lines[i][0] == indent:
        _, text, n = lines[i]
        if text == "-" or text.startswith("- "):
            break
        m = _KEY.match(text)
        if not m:
            raise YamlError(n, f"expected 'key: value', got {text!r}")
        key = m.group(1).strip()
        if len(key) >= 2 and key[0] == key[-1] and key[0] in "'\"":
            key = key[1:-1]
        rest = m.group(2)
        if rest is None or rest.strip() == "":
            if i + 1 < len(lines) and lines[i + 1][0] > indent:
                v, i = _block(lines, i + 1, lines[i + 1][0])
            elif (i + 1 < len(lines) and lines[i + 1][0] == indent and
                  (lines[i + 1][1] == "-" or lines[i + 1][1].startswith("- "))):
                v, i = _sequence(lines, i + 1, indent)
            else:
                v, i = None, i + 1
        else:
            v = _inline(rest, n)
            i += 1
        out[key] = v
    if i < len(lines) and lines[i][0] > indent:
        raise YamlError(lines[i][2], "unexpected indentation")
    return out, i


# ------------------------------------------------------------------------------------------
# Input


def load_json(path):
    try:
        with open(path, "r", encoding="utf-8") as f:
            doc = json.load(f)
    except (OSError, UnicodeDecodeError) as e:
        raise InputError(path, f"cannot read: {e}")
    except json.JSONDecodeError as e:
        raise InputError(path, f"not valid JSON: {e.msg} at line {e.lineno} column {e.colno}")
    if not isinstance(doc, dict):
        raise InputError(path, "top level must be a JSON object")
    return doc


def load_scenario(path):
    try:
        with open(path, "r", encoding="utf-8") as f:
            doc = parse_yaml(f.read())
    except (OSError, UnicodeDecodeError) as e:
        raise InputError(path, f"cannot read: {e}")
    except YamlError as e:
        raise InputError(path, f"not valid YAML: {e}")
    if not isinstance(doc, dict):
        raise InputError(path, "top level must be a mapping")
    return doc


def _num(x, default=math.nan):
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        return default
    return float(x)


def _vec3(x):
    if isinstance(x, list) and len(x) == 3 and all(isinstance(c, (int, float)) and
                                                   not isinstance(c, bool) for c in x):
        return np.array(x, dtype=float)
    return None


class Vehicle:
    def __init__(self, vid, leader, offset):
        self.id = vid
        self.leader = leader
        self.offset = offset


def vehicles_from(doc, path, what):
    """Vehicles (id, leader, offset_m) from summary.json or scenario.yaml's `vehicles`."""
    vlist = doc.get("vehicles")
    if not isinstance(vlist, list) or not vlist:
        raise InputError(path, f"'vehicles' must be a non-empty list ({what})")
    out = []
    for i, v in enumerate(vlist):
        if not isinstance(v, dict):
            raise InputError(path, f"vehicles[{i}] must be a mapping")
        vid = v.get("id")
        if isinstance(vid, bool) or not isinstance(vid, int):
            raise InputError(path, f"vehicles[{i}].id must be an integer")
        leader = v.get("leader")
        if leader is not None and (isinstance(leader, bool) or not isinstance(leader, int)):
            raise InputError(path, f"vehicles[{i}].leader must be an integer or null")
        off = v.get("offset_m", [0, 0, 0])
        off = _vec3(off if off is not None else [0, 0, 0])
        if off is None:
            raise InputError(path, f"vehicles[{i}].offset_m must be a list of 3 numbers")
        out.append(Vehicle(vid, leader, off))
    ids = [v.id for v in out]
    if len(set(ids)) != len(ids):
        raise InputError(path, f"duplicate vehicle ids {ids}")
    by_id = {v.id: v for v in out}
    for v in out:
        if v.leader is not None and v.leader not in by_id:
            raise InputError(path, f"vehicle {v.id} follows vehicle {v.leader}, not listed")
        seen, cur = set(), v
        while cur.leader is not None:
            if cur.id in seen:
                raise InputError(path, f"the leader chain of vehicle {v.id} has a cycle")
            seen.add(cur.id)
            cur = by_id[cur.leader]
    if not any(v.leader is None for v in out):
        raise InputError(path, "no global leader (a vehicle without a leader)")
    return out


def load_trajectory(path):
    """trajectory.csv -> {column: numpy array}; empty cells are NaN."""
    try:
        with open(path, "r", encoding="utf-8", newline="") as f:
            reader = csv.reader(f)
            header = next(reader, None)
            if not header:
                raise InputError(path, "empty file (no header row)")
            header = [h.strip() for h in header]
            if header[0] != "t":
                raise InputError(path, "the first column of the header must be 't'")
            rows = []
            for row in reader:
                if not row or (len(row) == 1 and not row[0].strip()):
                    continue
                if len(row) != len(header):
                    raise InputError(path, f"line {reader.line_num}: {len(row)} fields, "
                                           f"header has {len(header)}")
                try:
                    rows.append([float(c) if c.strip() else math.nan for c in row])
                except ValueError:
                    raise InputError(path, f"line {reader.line_num}: not a number")
    except (OSError, UnicodeDecodeError, csv.Error) as e:
        raise InputError(path, f"cannot read: {e}")
    if not rows:
        raise InputError(path, "no data rows")
    data = np.array(rows, dtype=float)
    return {name: data[:, j] for j, name in enumerate(header)}


def open_recording(path):
    """Opens recording.sqlite (read-write first, so SQLite can recover a killed writer's WAL)."""
    try:
        try:
            db = sqlite3.connect(path)
            db.execute("SELECT count(*) FROM sqlite_master").fetchone()
        except sqlite3.OperationalError:
            db = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
            db.execute("SELECT count(*) FROM sqlite_master").fetchone()
        tables = {r[0] for r in db.execute("SELECT name FROM sqlite_master WHERE type='table'")}
    except sqlite3.Error as e:
        raise InputError(path, f"not a readable SQLite recording: {e}")
    missing = {"truth", "meta"} - tables
    if missing:
        raise InputError(path, f"not an auvsim recording (no table {', '.join(sorted(missing))})")
    return db, tables


def _columns(db, table):
    return [r[1] for r in db.execute(f"PRAGMA table_info({table})")]


EVENT_LOG_POINTS = 20000  # per link and kind, at most, for the plot


def _read_event_log(db):
    """The per-sample event log (link_events, `auvsim run --event-log`), or None if empty:
    counts by link, fate and reason (exact), lateness quantiles, and per link a subsample of
    (t_in, delay) for delivered samples and (t_in, reason) for dropped ones."""
    counts = db.execute("SELECT src, dst, fate, coalesce(reason, ''), count(*) FROM link_events "
                        "GROUP BY src, dst, fate, reason ORDER BY src, dst").fetchall()
    if not counts:
        return None
    log = {"counts": {}, "points": {}, "lateness": {}}
    for src, dst, fate, reason, n in counts:
        log["counts"].setdefault((int(src), int(dst)), {})[(str(fate), str(reason))] = int(n)
    for key in log["counts"]:
        n = sum(c for (f, _), c in log["counts"][key].items() if f != "dropped")
        step = max(1, n // EVENT_LOG_POINTS)
        rows = db.execute("SELECT t_in, t_out - t_tx, t_out - t_rx FROM link_events WHERE src = ? "
                          "AND dst = ? AND fate != 'dropped' AND t_in IS NOT NULL", key).fetchall()
        arr = np.array(rows, dtype=float).reshape(-1, 3)
        late = arr[:, 2]
        log["lateness"][key] = (
            {q: float(np.quantile(late, v)) for q, v in (("p50", 0.5), ("p99", 0.99))} |
            {"max": float(late.max())} if late.size else None)
        drops = db.execute("SELECT t_in, reason FROM link_events WHERE src = ? AND dst = ? AND "
                           "fate = 'dropped' AND t_in IS NOT NULL", key).fetchall()
        dstep = max(1, len(drops) // EVENT_LOG_POINTS)
        log["points"][key] = {"delivered": arr[::step, :2], "dropped": drops[::dstep]}
    return log


class Recording:
    def __init__(self, path):
        self.path = path
        db, tables = open_recording(path)
        try:
            self.meta = {str(k): str(v) for k, v in db.execute("SELECT key, value FROM meta")}
            cols = _columns(db, "truth")
            need = ["t", "id", "x", "y", "z"]
            if any(c not in cols for c in need):
                raise InputError(path, "table truth lacks columns t, id, x, y, z")
            want = [c for c in ("t", "id", "x", "y", "z", "u", "xd", "yd", "zd", "info_age",
                                "accepted", "stale", "rejected", "overruns") if c in cols]
            rows = db.execute(f"SELECT {', '.join(want)} FROM truth ORDER BY id, t").fetchall()
            self.truth = {}
            if rows:
                arr = np.array(rows, dtype=float)
                ids = arr[:, 1].astype(int)
                for vid in np.unique(ids):
                    sel = arr[ids == vid]
                    self.truth[int(vid)] = {c: sel[:, j] for j, c in enumerate(want)}
            self.links = {}
            if "link_stats" in tables:
                lcols = _columns(db, "link_stats")
                lwant = [c for c in ("t", "src", "dst", "sent", "delivered", "dropped",
                                     "in_flight", "unintended_gaps", "delay_mean", "delay_p50",
                                     "delay_p99", "delay_max", "dropped_by_reason", "profile")
                         if c in lcols]
                for row in db.execute(f"SELECT {', '.join(lwant)} FROM link_stats "
                                      "ORDER BY src, dst, t"):
                    r = dict(zip(lwant, row))
                    key = (int(r["src"]), int(r["dst"]))
                    self.links.setdefault(key, []).append(r)
            self.event_log = None
            if "link_events" in tables:
                self.event_log = _read_event_log(db)
            self.events = []
            if "events" in tables:
                self.events = [{"t": _num(t), "kind": str(k), "text": "" if x is None else str(x)}
                               for t, k, x in db.execute("SELECT t, kind, text FROM events "
                                                         "ORDER BY t")]
        except sqlite3.Error as e:
            raise InputError(path, f"cannot read the recording: {e}")
        finally:
            db.close()

    @property
    def complete(self):
        return self.meta.get("complete") == "1"


# ------------------------------------------------------------------------------------------
# Metrics (docs/design.md "Metrics"; the same definitions as common/metrics.cpp)


def summarise(t, e, spec):
    """RMS / p95 / max / settle time of |e| over t >= transient (as common/metrics.cpp)."""
    n = np.linalg.norm(e, axis=1)
    valid = np.isfinite(n)
    out = {"rms_m": None, "p95_m": None, "max_m": None, "settle_time_s": None,
           "mean_vector_m": None, "samples": 0}
    if not valid.any():
        return out
    tv, nv, ev = t[valid], n[valid], e[valid]
    above = tv[nv > spec["settle_threshold_m"]]
    span = tv[-1] - tv[0]
    if above.size == 0:
        out["settle_time_s"] = 0.0
    elif above[-1] < tv[-1] - max(1.0, 0.05 * span):
        out["settle_time_s"] = float(tv[tv > above[-1]][0])
    w = tv >= spec["transient_s"]
    if w.any():
        s = np.sort(nv[w])
        out["rms_m"] = float(np.sqrt(np.mean(s ** 2)))
        out["max_m"] = float(s[-1])
        out["p95_m"] = float(s[min(int(math.ceil(0.95 * s.size)) - 1, s.size - 1)])
        out["mean_vector_m"] = [float(c) for c in ev[w].mean(axis=0)]
        out["samples"] = int(s.size)
    return out


class Run:
    """Everything the report shows, from the summary and trajectory or from the recording."""

    def __init__(self, run_dir):
        self.dir = run_dir
        self.notes = []             # shown in the header
        self.incomplete = []        # reasons the run is incomplete
        p = lambda name: os.path.join(run_dir, name)  # noqa: E731
        self.summary = load_json(p("summary.json")) if os.path.isfile(p("summary.json")) else None
        self.scenario = None
        if os.path.isfile(p("scenario.yaml")):
            try:
                self.scenario = load_scenario(p("scenario.yaml"))
            except InputError as e:
                if self.summary is None or not os.path.isfile(p("trajectory.csv")):
                    raise
                warn(str(e))
                self.notes.append(f"scenario.yaml not read ({e}); degradation schedule unknown")
        self.recording = Recording(p("recording.sqlite")) if os.path.isfile(
            p("recording.sqlite")) else None
        have_traj = os.path.isfile(p("trajectory.csv"))
        if not have_traj and self.recording is None:
            raise InputError(run_dir, "no trajectory.csv and no recording.sqlite: nothing to "
                                      "report")
        # Vehicles: summary.json, else the scenario.
        if self.summary is not None and isinstance(self.summary.get("vehicles"), list) and \
                self.summary["vehicles"]:
            self.vehicles = vehicles_from(self.summary, p("summary.json"), "summary.json")
        elif self.scenario is not None:
            self.vehicles = vehicles_from(self.scenario, p("scenario.yaml"), "scenario.yaml")
        else:
            raise InputError(p("scenario.yaml"), "missing: needed to know each follower's "
                                                 "leader and offset (no summary.json either)")
        self.by_id = {v.id: v for v in self.vehicles}
        self.leader = next(v for v in self.vehicles if v.leader is None)
        self.followers = [v for v in self.vehicles if v.leader is not None]
        self.spec = self._metrics_spec()
        # Positions on one time base.
        self.pos, self.desired, self.u = {}, {}, {}
        if have_traj:
            self.source = "trajectory.csv"
            cols = load_trajectory(p("trajectory.csv"))
            self.t = cols["t"]
            for v in self.vehicles:
                names = [f"{v.id}.{c}" for c in "xyz"]
                if any(n not in cols for n in names):
                    raise InputError(p("trajectory.csv"), f"no columns {names} for vehicle {v.id}")
                self.pos[v.id] = np.column_stack([cols[n] for n in names])
                dn = [f"{v.id}.{c}" for c in ("xd", "yd", "zd")]
                if all(n in cols for n in dn):
                    self.desired[v.id] = np.column_stack([cols[n] for n in dn])
                if f"{v.id}.u" in cols:
                    self.u[v.id] = cols[f"{v.id}.u"]
        else:
            self.source = "recording.sqlite (truth table)"
            self._from_recording()
        self.t_end = float(np.nanmax(self.t)) if self.t.size else 0.0
        self._status()
        self.metrics = self._vehicle_metrics()
        self.phases = degradation_phases(self)

    # -- helpers
    def _metrics_spec(self):
        spec = {"transient_s": 30.0, "settle_threshold_m": 1.0, "tolerance_m": 2.0}
        src = None
        if self.summary is not None and isinstance(self.summary.get("metrics_window"), dict):
            src = self.summary["metrics_window"]
        elif self.scenario is not None and isinstance(self.scenario.get("metrics"), dict):
            src = self.scenario["metrics"]
        for k in spec:
            if src is not None and math.isfinite(_num(src.get(k))):
                spec[k] = _num(src.get(k))
        return spec

    def _from_recording(self):
        rec = self.recording
        hz = _num(_parse_number(rec.meta.get("record_hz")), 10.0)
        if not (hz > 0):
            hz = 10.0
        t_max = max((float(np.max(d["t"])) for d in rec.truth.values() if d["t"].size),
                    default=0.0)
        t_min = min((float(np.min(d["t"])) for d in rec.truth.values() if d["t"].size),
                    default=0.0)
        k0 = int(math.floor(max(0.0, t_min) * hz + 1e-9))
        self.t = np.arange(k0, int(math.floor(t_max * hz + 1e-9)) + 1) / hz
        half = 0.5 / hz + 1e-9
        for v in self.vehicles:
            d = rec.truth.get(v.id)
            if d is None or not d["t"].size:
                self.pos[v.id] = np.full((self.t.size, 3), np.nan)
                continue
            idx = _nearest(d["t"], self.t, half)
            ok = idx >= 0
            pick = lambda c: np.where(ok, d[c][np.maximum(idx, 0)], np.nan)  # noqa: E731
            self.pos[v.id] = np.column_stack([pick(c) for c in "xyz"])
            if all(c in d for c in ("xd", "yd", "zd")):
                self.desired[v.id] = np.column_stack([pick(c) for c in ("xd", "yd", "zd")])
            if "u" in d:
                self.u[v.id] = pick("u")

    def _status(self):
        s, rec = self.summary, self.recording
        self.mode = "distributed" if rec is not None else "in_process"
        if s is not None and isinstance(s.get("mode"), str):
            self.mode = s["mode"]
        if s is None:
            self.incomplete.append("summary.json is missing: the report is rebuilt from "
                                   f"{self.source}")
        else:
            if s.get("complete") is False:
                why = []
                if s.get("failure"):
                    why.append(str(s["failure"]))
                if s.get("diverged"):
                    why.append("the simulation diverged")
                launcher = s.get("launcher") if isinstance(s.get("launcher"), dict) else {}
                for prob in launcher.get("problems") or []:
                    why.append(str(prob))
                for proc in s.get("processes") or []:
                    if isinstance(proc, dict) and proc.get("failed"):
                        why.append(f"{proc.get('name')}: {proc.get('status')}")
                self.incomplete.append("summary.json says complete = false" +
                                       (f" ({'; '.join(why)})" if why else ""))
        if not os.path.isfile(os.path.join(self.dir, "trajectory.csv")):
            self.incomplete.append("trajectory.csv is missing")
        if rec is not None:
            if not rec.complete:
                self.incomplete.append("the recording was not closed (meta complete = "
                                       f"{rec.meta.get('complete', 'absent')}: the monitor was "
                                       "killed mid-run?)")
            end = rec.meta.get("end_reason")
            if end is not None and end != "duration":
                self.incomplete.append(f"the recording ended early (end_reason = {end})")
            elif end is None and rec.complete:
                self.incomplete.append("the recording has no end_reason")
        dur = self.duration_s
        if dur is not None and self.t.size and self.t_end < dur - 1.0:
            self.incomplete.append(f"data end at t = {self.t_end:.1f} s of {dur:g} s")

    @property
    def name(self):
        for doc in (self.summary, self.scenario):
            if doc is not None and isinstance(doc.get("scenario" if doc is self.summary
                                                      else "name"), str):
                return doc["scenario" if doc is self.summary else "name"]
        if self.recording is not None and self.recording.meta.get("scenario"):
            return self.recording.meta["scenario"]
        return "(unnamed scenario)"

    @property
    def duration_s(self):
        for doc, key in ((self.summary, "duration_s"), (self.scenario, "duration_s")):
            if doc is not None and math.isfinite(_num(doc.get(key))):
                return _num(doc.get(key))
        if self.recording is not None:
            d = _parse_number(self.recording.meta.get("duration_s"))
            if d is not None:
                return d
        return None

    @property
    def seed(self):
        for doc in (self.summary, self.scenario):
            if doc is not None and doc.get("seed") is not None:
                return doc.get("seed")
        return None

    @property
    def time_scale(self):
        s = self.summary
        if s is not None and isinstance(s.get("launcher"), dict) and \
                math.isfinite(_num(s["launcher"].get("time_scale"))):
            return _num(s["launcher"]["time_scale"])
        if self.recording is not None:
            return _parse_number(self.recording.meta.get("time_scale"))
        return None

    @property
    def events(self):
        if self.summary is not None and isinstance(self.summary.get("events"), list):
            ev = [e for e in self.summary["events"] if isinstance(e, dict)]
            return [{"t": _num(e.get("t")), "kind": str(e.get("kind", "")),
                     "text": str(e.get("text", ""))} for e in ev]
        return self.recording.events if self.recording is not None else []

    def root_and_offset(self, v):
        total, cur = np.zeros(3), v
        while cur.leader is not None:
            total = total + cur.offset
            cur = self.by_id[cur.leader]
        return cur, total

    def pair_error(self, v):
        return self.pos[v.id] - self.pos[v.leader] - v.offset

    def shape_error(self, v):
        root, total = self.root_and_offset(v)
        return self.pos[v.id] - self.pos[root.id] - total

    def title(self, what):
        return f"{self.name}: {what}" + ("" if not self.incomplete else " (INCOMPLETE run)")

    def _vehicle_metrics(self):
        """Per vehicle: summary.json's numbers where present, else computed from positions."""
        from_summary = {}
        if self.summary is not None:
            for v in self.summary.get("vehicles") or []:
                if isinstance(v, dict) and isinstance(v.get("id"), int):
                    from_summary[v["id"]] = v
        out = {}
        w = self.t >= self.spec["transient_s"]
        for v in self.vehicles:
            sv = from_summary.get(v.id, {})
            m = {"travel": sv.get("travel"), "mean_u": _num(sv.get("mean_u_mps"))}
            if not math.isfinite(m["mean_u"]) and v.id in self.u:
                uu = self.u[v.id][w & np.isfinite(self.u[v.id])]
                m["mean_u"] = float(uu.mean()) if uu.size else math.nan
            if m["travel"] is None and math.isfinite(m["mean_u"]):
                m["travel"] = "forward" if m["mean_u"] >= 0 else "tail_first"
            if v.leader is None:
                m["error"] = sv.get("tracking_error") if isinstance(
                    sv.get("tracking_error"), dict) else None
                if m["error"] is None and v.id in self.desired:
                    m["error"] = summarise(self.t, self.pos[v.id] - self.desired[v.id], self.spec)
                m["shape"] = None
            else:
                m["error"] = sv.get("pair_error") if isinstance(sv.get("pair_error"), dict) \
                    else summarise(self.t, self.pair_error(v), self.spec)
                m["shape"] = sv.get("shape_error") if isinstance(sv.get("shape_error"), dict) \
                    else summarise(self.t, self.shape_error(v), self.spec)
                age = sv.get("info_age_s") if isinstance(sv.get("info_age_s"), dict) else None
                if age is None and self.recording is not None:
                    d = self.recording.truth.get(v.id, {})
                    if "info_age" in d:
                        a = d["info_age"][(d["t"] >= self.spec["transient_s"]) &
                                          (d["info_age"] >= 0)]
                        if a.size:
                            age = {"mean": float(a.mean()), "max": float(a.max())}
                m["info_age"] = age
            m["computed"] = not sv
            out[v.id] = m
        return out

    def formation(self):
        f = self.summary.get("formation") if self.summary is not None else None
        if isinstance(f, dict):
            return dict(f, computed=False)
        pairs = [(v.id, self.metrics[v.id]["error"]) for v in self.followers]
        rms = [(vid, e.get("rms_m")) for vid, e in pairs if e and e.get("rms_m") is not None]
        worst = max(rms, key=lambda x: x[1]) if rms else (None, None)
        shapes = [self.metrics[v.id]["shape"] for v in self.followers]
        sq = sum((s["rms_m"] ** 2) * s["samples"] for s in shapes if s and s.get("rms_m"))
        ns = sum(s["samples"] for s in shapes if s and s.get("rms_m"))
        lead = self.metrics[self.leader.id].get("error") or {}
        return {"worst_pair_id": worst[0], "worst_pair_rms_m": worst[1],
                "leader_rms_m": lead.get("rms_m"),
                "worst_pair_max_m": max((e.get("max_m") or 0.0 for _, e in pairs if e),
                                        default=None),
                "shape_rms_m": math.sqrt(sq / ns) if ns else None,
                "shape_max_m": max((s.get("max_m") or 0.0 for s in shapes if s), default=None),
                "converged": all(e and e.get("settle_time_s") is not None for _, e in pairs),
                "computed": True}


def _parse_number(text):
    try:
        x = float(text)
        return x if math.isfinite(x) else None
    except (TypeError, ValueError):
        return None


def _nearest(ts, grid, tol):
    """Index into sorted ts of the sample nearest each grid time, -1 if none within tol."""
    j = np.searchsorted(ts, grid)
    lo = np.clip(j - 1, 0, ts.size - 1)
    hi = np.clip(j, 0, ts.size - 1)
    pick = np.where(np.abs(ts[hi] - grid) < np.abs(ts[lo] - grid), hi, lo)
    return np.where(np.abs(ts[pick] - grid) <= tol, pick, -1)


# ------------------------------------------------------------------------------------------
# Degradation phases


_DURATION = re.compile(r"(?:duration(?:_s)?\s*[=:]?\s*|for\s+)([0-9.]+)\s*(ms|s)?", re.I)
_LINKS = re.compile(r"links?\s*[=:]?\s*([0-9][0-9\-\s,>]*)", re.I)
PHASE_KINDS = ("link_profile", "link_command", "blackout")
# "1-2 -> harsh" (in-process events) or "1-2: ideal -> harsh" (the monitor's link_profile).
_SWITCH = re.compile(r"^(\d+\s*-\s*\d+)\s*(?::\s*\S.*?\s*)?->\s*(\S.*)$")


def _profile_dirs(run):
    return [run.dir, os.path.join(run.dir, "profiles"), os.path.join(HERE, "profiles"),
            os.path.join(HERE, os.pardir, "deploy", "profiles")]


def _profile_blackouts(run, name):
    """Blackout windows [start_s, end_s) of a named link profile, if the profile is found."""
    if not isinstance(name, str) or not name or "/" in name:
        return []
    for d in _profile_dirs(run):
        path = os.path.join(d, name + ".yaml")
        if os.path.isfile(path):
            try:
                with open(path, "r", encoding="utf-8") as f:
                    doc = parse_yaml(f.read())
            except (OSError, UnicodeDecodeError, YamlError):
                return []
            return _windows(doc)
    return []


def _windows(profile):
    """The blackout windows [(start_s, end_s)] of a parsed profile mapping."""
    out = []
    ws = profile.get("blackouts") if isinstance(profile, dict) else None
    for w in ws if isinstance(ws, list) else []:
        if isinstance(w, dict):
            a, b = _num(w.get("start_s")), _num(w.get("end_s"))
            if math.isfinite(a) and math.isfinite(b) and b > a:
                out.append((a, b))
    return out


def degradation_phases(run):
    """[(t0, t1, label)]: from events (link_profile / link_command / blackout), the scenario's
    link_schedule entries {at_s, duration_s, links, profile} and the blackout windows of the
    scenario's link profile. Phases that coincide are merged."""
    t_end = run.t_end
    phases = []
    sc = run.scenario or {}
    sched = sc.get("link_schedule")
    if isinstance(sched, dict):
        sched = sched.get("entries") or sched.get("steps") or []
    for e in sched if isinstance(sched, list) else []:
        if not isinstance(e, dict):
            continue
        a = _num(e.get("at_s"))
        if not math.isfinite(a):
            continue
        d = _num(e.get("duration_s"))
        b = a + d if math.isfinite(d) and d > 0 else t_end
        prof = e.get("profile")
        prof = prof.get("name", "inline profile") if isinstance(prof, dict) else prof
        links = e.get("links")
        label = f"{prof or 'profile'}" + (f" on {_links_text(links)}" if links not in
                                         (None, "", "all") else "")
        phases.append((a, b, label))
        # Blackout windows of the scheduled profile (sim time), inside the entry's interval.
        raw = e.get("profile")
        for (x, y) in (_windows(raw) if isinstance(raw, dict) else _profile_blackouts(run, raw)):
            if y > a and x < b:
                phases.append((max(a, x), min(b, y), f"blackout ({prof})"))
    comm = sc.get("communication") if isinstance(sc.get("communication"), dict) else {}
    prof = comm.get("link_profile")
    if prof is None and run.summary is not None and isinstance(run.summary.get("communication"),
                                                               dict):
        prof = run.summary["communication"].get("link_profile")
    for (a, b) in _profile_blackouts(run, prof):
        phases.append((a, b, f"blackout ({prof})"))
    # Events.
    ev = sorted((e for e in run.events if e["kind"] in PHASE_KINDS and math.isfinite(e["t"])),
                key=lambda e: e["t"])
    # "S-D -> NAME" (a link's active profile changes, common/link_schedule.hpp): per link, a
    # phase from a switch away from the base profile until the next switch of that link.
    base = prof if isinstance(prof, str) else None
    active = {}  # link -> (t0, profile)
    rest = []
    for e in ev:
        m = _SWITCH.match(e["text"].strip())
        if e["kind"] == "blackout" or not m:
            rest.append(e)
            continue
        link, to = m.group(1), m.group(2).strip()
        if link in active:
            t0, cur = active.pop(link)
            phases.append((t0, e["t"], f"{cur} on {link}"))
        if to != base:
            active[link] = (e["t"], to)
    for link, (t0, cur) in active.items():
        phases.append((t0, t_end, f"{cur} on {link}"))
    ev = rest
    open_blackout = None
    for i, e in enumerate(ev):
        text = e["text"]
        low = text.lower()
        if e["kind"] == "blackout":
            if re.search(r"\b(end|ended|over|stop|stopped|cleared)\b", low):
                if open_blackout is not None:
                    phases.append((open_blackout[0], e["t"], open_blackout[1]))
                    open_blackout = None
                continue
            m = _DURATION.search(text)
            if m:
                d = float(m.group(1)) * (0.001 if (m.group(2) or "s").lower() == "ms" else 1)
                phases.append((e["t"], e["t"] + d, "blackout " + text[:40]))
            else:
                open_blackout = (e["t"], "blackout " + text[:40])
            continue
        if re.search(r"\b(restore|restored|revert|reverted|clear|cleared|end|ended)\b", low):
            continue  # the end of an earlier phase (its duration closes it)
        m = _DURATION.search(text)
        if m:
            d = float(m.group(1)) * (0.001 if (m.group(2) or "s").lower() == "ms" else 1)
            b = e["t"] + d
        else:
            later = [x["t"] for x in ev[i + 1:] if x["kind"] != "blackout" and x["t"] > e["t"]]
            b = later[0] if later else t_end
        phases.append((e["t"], b, f"{e['kind']}: {text[:50]}"))
    if open_blackout is not None:
        phases.append((open_blackout[0], t_end, open_blackout[1]))
    # The recording's link_stats.profile column (when present): stretches on another profile
    # than the link's first one.
    if run.recording is not None:
        for (src, dst), rows in sorted(run.recording.links.items()):
            base, start, cur = None, None, None
            for r in rows:
                prof, t = r.get("profile"), _num(r.get("t"))
                if not prof or not math.isfinite(t):
                    continue
                if base is None:
                    base = prof
                if prof != base and start is None:
                    start, cur = t, prof
                elif start is not None and prof != cur:
                    phases.append((start, t, f"{cur} on {src}-{dst}"))
                    start, cur = (t, prof) if prof != base else (None, None)
            if start is not None:
                phases.append((start, t_end, f"{cur} on {src}-{dst}"))
    # Clip, drop degenerate, merge the ones that coincide (a schedule entry and its event).
    out = []
    for a, b, label in sorted(phases):
        a, b = max(a, float(run.t[0]) if run.t.size else 0.0), min(b, t_end)
        if b <= a:
            continue
        for k, (x, y, lab) in enumerate(out):
            if abs(x - a) < 1.5 and abs(y - b) < 1.5:  # link_stats come at about 1 Hz
                if label not in lab:
                    out[k] = (x, y, lab)  # keep the first (schedule) label
                break
        else:
            out.append((a, b, label))
    return out


def _links_text(links):
    if isinstance(links, list):
        return ", ".join(str(x) for x in links)
    return str(links)


def _worst_pair(run):
    return np.max(np.column_stack([np.linalg.norm(run.pair_error(v), axis=1)
                                   for v in run.followers]), axis=1)


def recovery_band(run):
    """The worst pair error the formation must return under to count as recovered: the settle
    threshold, or 1.25 x the median worst pair error between the transient and the first
    degradation when that steady error is larger (a steady lag is not a degradation)."""
    band = run.spec["settle_threshold_m"]
    if run.followers and run.phases:
        worst = _worst_pair(run)
        w = (run.t >= run.spec["transient_s"]) & (run.t < run.phases[0][0]) & np.isfinite(worst)
        if np.count_nonzero(w) >= 5:
            band = max(band, 1.25 * float(np.median(worst[w])))
    return band


def recovery_after(run, t_end_phase, t_next, band):
    """Seconds after t_end_phase at which every pair error norm is below `band` and stays
    below it until t_next (or the end): None if it never does."""
    if not run.followers:
        return None
    worst = _worst_pair(run)
    w = (run.t >= t_end_phase) & (run.t < t_next) & np.isfinite(worst)
    if not w.any():
        return None
    tw, ew = run.t[w], worst[w]
    above = np.flatnonzero(ew > band)
    if above.size == 0:
        return 0.0
    if above[-1] == tw.size - 1:
        return None
    return float(tw[above[-1] + 1] - t_end_phase)


# ------------------------------------------------------------------------------------------
# Figures


def _colors(n):
    cmap = plt.get_cmap("tab10" if n <= 10 else "tab20")
    return [cmap(i % cmap.N) for i in range(n)]


def _shade(ax, run, label=True):
    for k, (a, b, lab) in enumerate(run.phases):
        ax.axvspan(a, b, color="tab:red", alpha=0.12, lw=0)
        if label:
            ax.text(a, 1.0, f" {k + 1}", transform=ax.get_xaxis_transform(), va="top",
                    ha="left", fontsize="small", color="tab:red")
    tr = run.spec["transient_s"]
    if run.t.size and run.t[0] < tr < run.t_end:
        ax.axvline(tr, color="0.5", ls=":", lw=1.0)


def _png(fig):
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    plt.close(fig)
    return buf.getvalue()


def _fmt(x, unit="", digits=3):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "—"
    if isinstance(x, (int, float)):
        return f"{x:.{digits}g}{unit}"
    return str(x)


def fig_formation_error(run):
    fig, ax = plt.subplots(figsize=(10, 4.8))
    floor = 1e-4
    worst_after, lines = None, []
    for v, c in zip(run.followers, _colors(len(run.followers))):
        n = np.linalg.norm(run.pair_error(v), axis=1)
        ok = np.isfinite(n)  # joined across missing samples (counted in the sentence)
        ax.semilogy(run.t[ok], np.maximum(n[ok], floor), "-", color=c, lw=1.3,
                    label=f"AUV {v.id} − AUV {v.leader}")
        lines.append(n)
    ax.axhline(run.spec["settle_threshold_m"], color="k", ls="--", lw=0.8,
               label=f"settle threshold {run.spec['settle_threshold_m']:g} m")
    _shade(ax, run)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("|pair error| (m)")
    ax.set_title(run.title("formation error: |η1f − η1l − d| per pair (shaded: degraded link)"))
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize="x-small", ncol=6, loc="upper center", bbox_to_anchor=(0.5, -0.13))
    fig.tight_layout()
    # The sentence.
    words = []
    if lines:
        stack = np.column_stack(lines)
        w = run.t >= run.spec["transient_s"]
        if w.any() and np.isfinite(stack[w]).any():
            worst = np.nanmax(stack[w], axis=1)
            k = int(np.nanargmax(worst))
            vid = run.followers[int(np.nanargmax(stack[w][k]))].id
            worst_after = float(np.nanmedian(worst))
            words.append(f"after the {run.spec['transient_s']:g} s transient the worst pair "
                         f"error is typically {worst_after:.3g} m (median of the worst pair), "
                         f"at most {float(worst[k]):.3g} m (AUV {vid}, t = "
                         f"{float(run.t[w][k]):.1f} s)")
        else:
            words.append("no data after the transient window")
    if lines:
        missing = float(np.mean(~np.isfinite(np.column_stack(lines))))
        if missing > 0.01:
            words.append(f"{100 * missing:.0f}% of the pair samples are missing (a vehicle or "
                         "its leader has no state in that row); the curves join across them")
    if run.phases:
        band = recovery_band(run)
        words.append(f"recovered = every pair back under {band:.3g} m")
        for k, (a, b, lab) in enumerate(run.phases):
            nxt = run.phases[k + 1][0] if k + 1 < len(run.phases) else run.t_end + 1
            rec = recovery_after(run, b, nxt, band)
            seg = (run.t >= a) & (run.t <= b)
            peak = np.nanmax(np.column_stack(lines)[seg]) if lines and seg.any() and \
                np.isfinite(np.column_stack(lines)[seg]).any() else math.nan
            s = f"phase {k + 1} ({lab}, t = {a:.1f}–{b:.1f} s): peak {_fmt(peak, ' m')}"
            if b >= run.t_end - 1e-6:
                s += ", still degraded at the end of the data"
            elif rec is None:
                s += f"; not recovered before t = {min(nxt, run.t_end):.1f} s"
            else:
                s += f"; recovered {rec:.1f} s after it ended"
            words.append(s)
    else:
        words.append("no degradation phase (no link_profile / link_command / blackout event, "
                     "no link_schedule)")
    return _png(fig), "; ".join(words) + "."


def fig_pair_axes(run):
    fig, axes = plt.subplots(3, 1, figsize=(10, 7), sharex=True)
    for j, (ax, name) in enumerate(zip(axes, ("ex (north)", "ey (east)", "ez (down)"))):
        for v, c in zip(run.followers, _colors(len(run.followers))):
            e = run.pair_error(v)[:, j]
            ok = np.isfinite(e)
            ax.plot(run.t[ok], e[ok], "-", color=c, lw=1.1, label=f"AUV {v.id}")
        ax.axhline(0, color="0.6", lw=0.8)
        _shade(ax, run, label=(j == 0))
        ax.set_ylabel(f"{name} (m)")
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize="x-small", ncol=6, loc="upper right")
    axes[0].set_title(run.title("pair error per axis η1f − η1l − d"))
    axes[-1].set_xlabel("t (s)")
    fig.tight_layout()
    w = run.t >= run.spec["transient_s"]
    best = None
    for v in run.followers:
        e = run.pair_error(v)[w]
        if not e.size or not np.isfinite(e).any():
            continue
        mean = np.nanmean(e, axis=0)
        j = int(np.argmax(np.abs(mean)))
        if best is None or abs(mean[j]) > abs(best[2]):
            best = (v.id, j, float(mean[j]), mean)
    if best is None:
        text = "no pair error data after the transient window."
    else:
        steady = [np.nanmean(run.pair_error(v)[w], axis=0) for v in run.followers]
        spread = np.nanmax([np.linalg.norm(s) for s in steady]) - np.nanmin(
            [np.linalg.norm(s) for s in steady])
        text = (f"largest mean error component after the transient: AUV {best[0]} "
                f"{'xyz'[best[1]]} = {best[2]:+.3g} m (mean vector "
                f"[{', '.join(f'{c:+.2f}' for c in best[3])}] m); the steady pair errors "
                f"of the followers differ by {spread:.2g} m")
        text += (" — one common steady lag" if spread < 0.05 else "") + "."
    return _png(fig), text


def _duck_plot_run(run):
    """An object with what plot_run.py's fig_trajectories / fig_formation read."""
    class Duck:
        pass
    d = Duck()
    d.vehicles, d.followers, d.leader = run.vehicles, run.followers, run.leader
    d.t, d.pos, d.desired, d.u, d.by_id = run.t, run.pos, run.desired, run.u, run.by_id
    d.scenario, d.complete = run.name, not run.incomplete
    d.title = run.title
    return d


def trajectory_figures(run):
    """[(title, png bytes or None, note)] for Figs 10 and 11 (plot_run.py)."""
    plots = os.path.join(run.dir, "plots")
    names = [("fig10_trajectories", "3-D trajectories (Fig 10)"),
             ("fig11_formation", "formation snapshots (Fig 11)")]
    have = lambda: all(os.path.isfile(os.path.join(plots, n + ".png")) for n, _ in names)  # noqa
    from_files = run.source == "trajectory.csv" and run.summary is not None
    if not have() and from_files:
        script = os.path.join(HERE, "plot_run.py")
        if os.path.isfile(script):
            r = subprocess.run([sys.executable, script, run.dir, "--only", "fig10,fig11"],
                               stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
            if r.returncode != 0:
                warn(f"plot_run.py failed: {r.stderr.strip()[:300]}")
    out = []
    if have() and from_files:
        for n, title in names:
            with open(os.path.join(plots, n + ".png"), "rb") as f:
                out.append((title, f.read(), f"plots/{n}.png"))
        return out
    # Rebuilt from the recording (or plots/ could not be made): draw with plot_run's figures.
    try:
        sys.path.insert(0, HERE)
        import plot_run  # noqa: E402
        duck = _duck_plot_run(run)
        out.append((names[0][1], _png(plot_run.fig_trajectories(duck)), "drawn by plot_run.py "
                    "from " + run.source))
        out.append((names[1][1], _png(plot_run.fig_formation(duck)), "drawn by plot_run.py "
                    "from " + run.source))
    except Exception as e:  # plot_run.py is another tool: never let it break the report
        warn(f"plot_run.py figures unavailable: {e}")
        out = [(title, None, f"not available ({e})") for _, title in names]
    return out


def trajectory_sentence(run):
    lp = run.pos[run.leader.id]
    ok = np.flatnonzero(np.all(np.isfinite(lp), axis=1))
    parts = []
    if ok.size:
        dist = float(np.nansum(np.linalg.norm(np.diff(lp[ok], axis=0), axis=1)))
        parts.append(f"the global leader (AUV {run.leader.id}) covered {dist:.0f} m in "
                     f"{run.t[ok[-1]] - run.t[ok[0]]:.0f} s")
    still = [vid for vid, m in run.metrics.items()
             if math.isfinite(m.get("mean_u", math.nan)) and abs(m["mean_u"]) < 0.05]
    tf = [vid for vid, m in run.metrics.items()
          if m.get("travel") == "tail_first" and vid not in still]
    fw = [vid for vid, m in run.metrics.items()
          if m.get("travel") == "forward" and vid not in still]
    if not tf and not fw:
        pass
    elif tf and not fw:
        parts.append("every vehicle travels tail first (u < 0)")
    elif tf:
        parts.append(f"AUV {', '.join(map(str, tf))} travel{'s' if len(tf) == 1 else ''} "
                     "tail first (u < 0), the others forward")
    elif fw:
        parts.append("every moving vehicle travels forward (u > 0)" if still else
                     "every vehicle travels forward (u > 0)")
    if still:
        parts.append(f"AUV {', '.join(map(str, still))} barely move (mean |u| < 0.05 m/s)")
    return "; ".join(parts) + "." if parts else ""


def link_series(run):
    """{(src, dst): dict of arrays}: per interval delivery ratio from differenced counters."""
    out = {}
    if run.recording is None:
        return out
    for key, rows in run.recording.links.items():
        t = np.array([_num(r.get("t")) for r in rows])
        g = lambda c: np.array([_num(r.get(c), math.nan) if r.get(c) is not None  # noqa: E731
                                else math.nan for r in rows])
        sent, deliv, drop = g("sent"), g("delivered"), g("dropped")
        d_del, d_drop, d_sent = np.diff(deliv), np.diff(drop), np.diff(sent)
        fates = d_del + d_drop
        with np.errstate(invalid="ignore", divide="ignore"):
            ratio = np.where(fates > 0, d_del / fates, np.nan)
        out[key] = {"t": t, "tm": t[1:], "ratio": ratio, "sent_rate": d_sent / np.diff(t),
                    "p50": g("delay_p50"), "p99": g("delay_p99"), "gaps": g("unintended_gaps"),
                    "profile": [r.get("profile") for r in rows]}
    return out


def fig_links(run, series):
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(10, 6.5), sharex=True)
    cols = _colors(len(series))
    for (key, s), c in zip(sorted(series.items()), cols):
        lab = f"{key[0]}→{key[1]}"
        a1.plot(s["tm"], s["ratio"], ".-", color=c, lw=1.0, ms=3, label=lab)
        a2.plot(s["t"], s["p50"], "-", color=c, lw=1.2, label=f"{lab} p50")
        a2.plot(s["t"], s["p99"], ":", color=c, lw=1.2, label=f"{lab} p99")
    for ax in (a1, a2):
        _shade(ax, run, label=(ax is a1))
        ax.grid(True, alpha=0.3)
    a1.set_ylim(-0.05, 1.05)
    a1.set_ylabel("delivery ratio per interval")
    a1.set_title(run.title("link delivery ratio (Δdelivered / (Δdelivered + Δdropped)) and delay"))
    a1.legend(fontsize="x-small", ncol=6, loc="lower left")
    a2.set_ylabel("delay (s)")
    a2.set_xlabel("t (s)")
    a2.legend(fontsize="xx-small", ncol=5, loc="upper left")
    fig.tight_layout()
    worst = None
    for key, s in series.items():
        r = s["ratio"]
        if np.isfinite(r).any():
            k = int(np.nanargmin(r))
            if worst is None or r[k] < worst[1]:
                worst = (key, float(r[k]), float(s["tm"][k]))
    p99 = [(key, float(np.nanmax(s["p99"]))) for key, s in series.items()
           if np.isfinite(s["p99"]).any()]
    parts = []
    if worst is not None and worst[1] >= 1.0:
        parts.append("every sample whose fate was decided was delivered (ratio 1 in every "
                     "interval)")
    elif worst is not None:
        parts.append(f"lowest delivery ratio in one interval {worst[1]:.2f} on link "
                     f"{worst[0][0]}→{worst[0][1]} (interval ending t = {worst[2]:.1f} s)")
    else:
        parts.append("no sample was delivered or dropped in any interval")
    if p99:
        k, v = max(p99, key=lambda x: x[1])
        parts.append(f"largest p99 delay {v:.3g} s on link {k[0]}→{k[1]}")
    rates = [np.nanmedian(s["sent_rate"]) for s in series.values()
             if np.isfinite(s["sent_rate"]).any()]
    if rates:
        parts.append(f"median send rate {np.median(rates):.3g} samples/s per link")
        idle = [key for key, s in series.items()
                if np.isfinite(s["sent_rate"]).any() and np.mean(s["sent_rate"] <= 0) > 0.5]
        if idle:
            parts.append("no new sample was sent in most intervals on link(s) " +
                         ", ".join(f"{k[0]}→{k[1]}" for k in sorted(idle)))
    return _png(fig), "; ".join(parts) + "."


def fig_event_log(run, log):
    keys = sorted(log["points"])
    fig, axes = plt.subplots(len(keys), 1, figsize=(10, 1.9 * len(keys) + 0.8), sharex=True,
                             squeeze=False)
    reasons = sorted({r for k in keys for _, r in log["points"][k]["dropped"]})
    rcols = dict(zip(reasons, _colors(max(1, len(reasons)))))
    for ax, key in zip(axes[:, 0], keys):
        pts = log["points"][key]
        d = pts["delivered"]
        if len(d):
            ax.plot(d[:, 0], d[:, 1], ".", ms=1.5, color="0.25", label="delivered: delay")
        top = float(np.nanmax(d[:, 1])) if len(d) else 1.0
        for r in reasons:
            ts = [t for t, rr in pts["dropped"] if rr == r]
            if ts:
                ax.plot(ts, np.full(len(ts), -0.06 * top), "|", ms=6, color=rcols[r],
                        label=f"dropped: {r}")
        _shade(ax, run, label=False)
        ax.set_ylabel(f"{key[0]}→{key[1]}\ndelay (s)", fontsize="small")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize="xx-small", ncol=4, loc="upper right")
    axes[0, 0].set_title(run.title("every sample's fate (event log): delay t_out − t_tx of "
                                   "delivered samples, drops marked below by reason"))
    axes[-1, 0].set_xlabel("t submitted (s)")
    fig.tight_layout()
    return _png(fig)


def event_log_rows(log):
    rows = []
    for key in sorted(log["counts"]):
        c = log["counts"][key]
        deliv = c.get(("delivered", ""), 0)
        dup = c.get(("duplicate", ""), 0)
        drops = {r: n for (f, r), n in c.items() if f == "dropped"}
        total = deliv + sum(drops.values())
        late = log["lateness"].get(key)
        rows.append([f"{key[0]}→{key[1]}", str(total), str(deliv), str(dup),
                     ", ".join(f"{r} {n}" for r, n in sorted(drops.items())) or "—",
                     (f"{late['p50'] * 1e3:.2f} / {late['p99'] * 1e3:.2f} / "
                      f"{late['max'] * 1e3:.1f}") if late else "—"])
    return rows


def fig_info_age(run):
    rec = run.recording
    have = [v for v in run.followers if rec is not None and v.id in rec.truth and
            "info_age" in rec.truth[v.id]]
    if not have:
        return None, None
    fig, ax = plt.subplots(figsize=(10, 4.2))
    stats = []
    for v, c in zip(have, _colors(len(have))):
        d = rec.truth[v.id]
        age = np.where(d["info_age"] >= 0, d["info_age"], np.nan)  # -1: no sample yet
        ax.plot(d["t"], age, "-", color=c, lw=1.1, label=f"AUV {v.id} (from AUV {v.leader})")
        w = (d["t"] >= run.spec["transient_s"]) & np.isfinite(age)
        if w.any():
            stats.append((v.id, float(np.mean(age[w])), float(np.max(age[w])),
                          float(d["t"][w][np.argmax(age[w])])))
    _shade(ax, run)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("information age (s)")
    ax.set_title(run.title("age of the newest leader sample at each follower"))
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="x-small", ncol=3)
    fig.tight_layout()
    if not stats:
        return _png(fig), "no follower had a leader sample after the transient window."
    mean = np.mean([s[1] for s in stats])
    worst = max(stats, key=lambda s: s[2])
    text = (f"after the transient the mean information age is {mean:.3g} s over the "
            f"followers; the largest is {worst[2]:.3g} s (AUV {worst[0]}, t = {worst[3]:.1f} s)")
    if run.t_end > 0 and worst[1] > 0.25 * run.t_end:
        text += " — the followers are steering on very old leader positions"
    return _png(fig), text + "."


# ------------------------------------------------------------------------------------------
# HTML


CSS = """
body{font-family:-apple-system,'Segoe UI',Helvetica,Arial,sans-serif;margin:24px auto;
max-width:1120px;color:#222;line-height:1.4}
h1{font-size:1.6em;margin-bottom:4px}h2{font-size:1.2em;margin-top:28px;
border-bottom:1px solid #ccc;padding-bottom:3px}
table{border-collapse:collapse;margin:8px 0;font-size:0.9em}
th,td{border:1px solid #ccc;padding:3px 8px;text-align:right}
th{background:#f2f2f2}td.l,th.l{text-align:left}
.status{display:inline-block;padding:4px 12px;border-radius:4px;font-weight:bold}
.ok{background:#dff0d8;color:#2d6a2d}.bad{background:#c62828;color:#fff;font-size:1.3em}
.reasons{color:#c62828;font-weight:bold}.warn{color:#c62828}
.note{color:#555;font-style:italic}.shows{background:#f7f7f7;border-left:4px solid #4a7;
padding:6px 10px;margin:4px 0 18px 0}img{max-width:100%;border:1px solid #ddd}
dl{display:grid;grid-template-columns:max-content auto;gap:2px 14px}dt{font-weight:bold}
dd{margin:0}
"""


def _e(x):
    return html.escape(str(x))


def _table(head, rows, left=(0,)):
    out = ["<table><tr>"]
    out += [f"<th class='l'>{_e(h)}</th>" if i in left else f"<th>{_e(h)}</th>"
            for i, h in enumerate(head)]
    out.append("</tr>")
    for r in rows:
        out.append("<tr>")
        for i, c in enumerate(r):
            cls = " class='l'" if i in left else ""
            if isinstance(c, tuple):  # (html, raw) already formatted
                out.append(f"<td{cls}>{c[0]}</td>")
            else:
                out.append(f"<td{cls}>{_e(c)}</td>")
        out.append("</tr>")
    out.append("</table>")
    return "".join(out)


def _img(png, alt):
    return (f"<img alt='{_e(alt)}' src='data:image/png;base64,"
            f"{base64.b64encode(png).decode('ascii')}'>")


def build_html(run):
    s = run.summary or {}
    parts = [f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>auvsim report: "
             f"{_e(run.name)}</title><style>{CSS}</style></head><body>"]
    parts.append(f"<h1>auvsim run report: {_e(run.name)}</h1>")
    if run.incomplete:
        parts.append("<p><span class='status bad'>INCOMPLETE</span></p><ul class='reasons'>" +
                     "".join(f"<li>{_e(r)}</li>" for r in run.incomplete) + "</ul>")
    else:
        parts.append("<p><span class='status ok'>complete</span></p>")
    comm = s.get("communication") if isinstance(s.get("communication"), dict) else (
        (run.scenario or {}).get("communication") or {})
    ts = run.time_scale
    sim_s = _num(s.get("simulated_s"), run.t_end)
    dl = [("scenario", run.name), ("mode", run.mode),
          ("seed", _fmt(run.seed) if run.seed is not None else "—"),
          ("duration", f"{_fmt(sim_s, ' s', 5)} simulated of {_fmt(run.duration_s, ' s', 5)}"),
          ("time scale", f"{ts:g} sim s per real s" if ts is not None else
           "— (in-process: as fast as possible)"),
          ("communication", f"{comm.get('mode', '—')}, {_fmt(_num(comm.get('rate_hz')))} Hz, "
                            f"link profile {comm.get('link_profile', '—')}"
           if isinstance(comm, dict) else "—"),
          ("metrics window", f"transient {run.spec['transient_s']:g} s, settle threshold "
                             f"{run.spec['settle_threshold_m']:g} m, tolerance "
                             f"{run.spec['tolerance_m']:g} m"),
          ("data", run.source + (" + recording.sqlite" if run.recording is not None and
                                 run.source == "trajectory.csv" else "") +
           ("" if run.summary is not None else "; metrics computed by this report"))]
    numbers = s.get("numbers") if isinstance(s.get("numbers"), dict) else {}
    if numbers:
        dl.append(("numbers", ", ".join(f"{k} {_fmt(_num(v), '', 4)}" for k, v in
                                        sorted(numbers.items()))))
    parts.append("<dl>" + "".join(f"<dt>{_e(a)}</dt><dd>{_e(b)}</dd>" for a, b in dl) + "</dl>")
    for n in run.notes:
        parts.append(f"<p class='note'>{_e(n)}</p>")

    # Key table.
    parts.append("<h2>Formation: key numbers</h2>")
    parts.append(f"<p class='note'>Pair error e = η1f − η1l − d (the follower against its own "
                 f"leader, same instant); shape error against the global leader with the offsets "
                 f"summed along the chain; statistics over t ≥ {run.spec['transient_s']:g} s; "
                 f"settle time: first time after which |e| stays below "
                 f"{run.spec['settle_threshold_m']:g} m. For the global leader the error columns "
                 f"hold its tracking error η1 − η1d.</p>")
    rows = []
    for v in run.vehicles:
        m = run.metrics[v.id]
        e = m.get("error") or {}
        sh = m.get("shape") or {}
        travel = m.get("travel") or "—"
        travel_html = ("<span class='warn'>tail first</span>" if travel == "tail_first"
                       else _e(travel))
        if math.isfinite(_num(m.get("mean_u"))) and abs(m["mean_u"]) < 0.05:
            travel_html += " <span class='warn'>(not moving)</span>"
        settle = e.get("settle_time_s")
        settle_html = (_e(_fmt(settle, " s")) if settle is not None else
                       "<span class='warn'>never</span>")
        age = m.get("info_age") or {}
        rows.append([f"AUV {v.id}", "global leader" if v.leader is None else "follower",
                     "—" if v.leader is None else f"AUV {v.leader}",
                     (travel_html, travel), _fmt(m.get("mean_u"), "", 3),
                     _fmt(e.get("rms_m")), _fmt(e.get("p95_m")), _fmt(e.get("max_m")),
                     (settle_html, settle), _fmt(sh.get("rms_m")),
                     _fmt(_num(age.get("mean"))) + " / " + _fmt(_num(age.get("max")))
                     if age else "—"])
    parts.append(_table(["vehicle", "role", "leader", "travel", "mean u (m/s)",
                         "error RMS (m)", "p95 (m)", "max (m)", "settle time",
                         "shape error RMS (m)", "info age mean / max (s)"], rows,
                        left=(0, 1, 2, 3)))
    f = run.formation()
    conv = f.get("converged")
    parts.append(_table(
        ["formation", "worst pair", "worst pair RMS (m)", "worst pair max (m)",
         "shape RMS (m)", "shape max (m)", "leader RMS (m)", "converged"],
        [["summary" + (" (computed)" if f.get("computed") else ""),
          f"AUV {f.get('worst_pair_id')}" if f.get("worst_pair_id") is not None else "—",
          _fmt(_num(f.get("worst_pair_rms_m"))), _fmt(_num(f.get("worst_pair_max_m"))),
          _fmt(_num(f.get("shape_rms_m"))), _fmt(_num(f.get("shape_max_m"))),
          _fmt(_num(f.get("leader_rms_m"))),
          ("yes" if conv else "<span class='warn'>no</span>", conv)]], left=(0, 1)))

    # Link table.
    parts.append("<h2>Links</h2>")
    links = s.get("links") if isinstance(s.get("links"), list) else None
    if links is None and run.recording is not None:
        links = []
        for (src, dst), rows_ in sorted(run.recording.links.items()):
            r = rows_[-1]
            try:
                reasons = json.loads(r.get("dropped_by_reason") or "{}")
            except (TypeError, ValueError):
                reasons = {}
            links.append({"src": src, "dst": dst, "sent": r.get("sent"),
                          "delivered": r.get("delivered"), "dropped": r.get("dropped"),
                          "in_flight": r.get("in_flight"),
                          "unintended_gaps": r.get("unintended_gaps"),
                          "dropped_by_reason": reasons if isinstance(reasons, dict) else {},
                          "delay_s": {"p50": r.get("delay_p50"), "p99": r.get("delay_p99")}})
    lrows = []
    for l in links or []:
        if not isinstance(l, dict):
            continue
        sent, deliv = _num(l.get("sent")), _num(l.get("delivered"))
        ratio = deliv / sent if sent > 0 else math.nan
        reasons = l.get("dropped_by_reason") if isinstance(l.get("dropped_by_reason"),
                                                           dict) else {}
        rtxt = ", ".join(f"{k} {v}" for k, v in sorted(reasons.items())) or "—"
        gaps = _num(l.get("unintended_gaps"), 0)
        delay = l.get("delay_s") if isinstance(l.get("delay_s"), dict) else {}
        lrows.append([f"{l.get('src')}→{l.get('dst')}", _fmt(sent, "", 9), _fmt(deliv, "", 9),
                      _fmt(ratio, "", 3), _fmt(_num(l.get("dropped")), "", 9), rtxt,
                      (f"<span class='warn'>{int(gaps)}</span>" if gaps > 0 else
                       _e(_fmt(gaps, "", 9)), gaps),
                      _fmt(_num(l.get("in_flight")), "", 9),
                      _fmt(_num(delay.get("p50")), " s"), _fmt(_num(delay.get("p99")), " s")])
    if lrows:
        parts.append(_table(["link", "sent", "delivered", "delivery ratio", "dropped",
                             "dropped by reason", "unintended gaps", "in flight",
                             "delay p50", "delay p99"], lrows, left=(0, 5)))
        if all(_num(l.get("sent"), 0) == 0 for l in links if isinstance(l, dict)):
            parts.append("<p class='note'>No sample went through the link model (continuous "
                         "communication: followers read their leader's position directly).</p>")
    else:
        parts.append("<p class='note'>No link counters in this run.</p>")

    # Processes.
    procs = s.get("processes") if isinstance(s.get("processes"), list) else None
    if procs or run.mode == "distributed":
        parts.append("<h2>Processes</h2>")
        if procs:
            prow = []
            for p in procs:
                if not isinstance(p, dict):
                    continue
                failed = bool(p.get("failed"))
                prow.append([str(p.get("name", "?")), str(p.get("status", "?")),
                             ("<span class='warn'>yes</span>" if failed else "no", failed),
                             _fmt(_num(p.get("restarts"), 0), "", 9)])
            parts.append(_table(["process", "status", "failed", "restarts"], prow,
                                left=(0, 1)))
        else:
            parts.append("<p class='note'>No process table (summary.json missing: the "
                         "launcher did not finish).</p>")

    # Phases and events.
    parts.append("<h2>Degradation phases and events</h2>")
    if run.phases:
        parts.append(_table(["#", "from (s)", "to (s)", "what"],
                            [[str(k + 1), f"{a:.1f}", f"{b:.1f}", lab]
                             for k, (a, b, lab) in enumerate(run.phases)], left=(3,)))
    else:
        parts.append("<p class='note'>No degradation phase.</p>")
    ev = run.events
    if ev:
        kinds = {}
        for e in ev:
            kinds.setdefault(e["kind"], []).append(e)
        krows = [[k, str(len(v)), _fmt(v[0]["t"], " s", 4), _fmt(v[-1]["t"], " s", 4),
                  v[0]["text"][:90]] for k, v in sorted(kinds.items())]
        parts.append(_table(["event kind", "count", "first", "last", "first text"], krows,
                            left=(0, 4)))

    # Plots.
    parts.append("<h2>Formation error over time</h2>")
    png, text = fig_formation_error(run)
    parts.append(_img(png, "formation error") + f"<p class='shows'>{_e(text)}</p>")
    parts.append("<h2>Pair errors per axis</h2>")
    png, text = fig_pair_axes(run)
    parts.append(_img(png, "pair errors per axis") + f"<p class='shows'>{_e(text)}</p>")
    sentence = trajectory_sentence(run)
    for title, png, where in trajectory_figures(run):
        parts.append(f"<h2>{_e(title)}</h2>")
        if png is None:
            parts.append(f"<p class='note'>{_e(where)}</p>")
        else:
            parts.append(_img(png, title) + f"<p class='shows'>{_e(sentence)} "
                         f"<span class='note'>({_e(where)})</span></p>")
    parts.append("<h2>Links over time</h2>")
    series = link_series(run)
    if series:
        png, text = fig_links(run, series)
        parts.append(_img(png, "links over time") + f"<p class='shows'>{_e(text)}</p>")
    else:
        parts.append("<p class='note'>No recording.sqlite (in-process run): link counters "
                     "over time are not recorded; the link table above holds the totals.</p>")
    log = run.recording.event_log if run.recording is not None else None
    if log is not None:
        parts.append("<h2>Per-sample event log</h2>")
        parts.append("<p class='note'>recording.sqlite, table link_events (auvsim run "
                     "--event-log): one row per sample and link with the time it was submitted, "
                     "its fate, the drop reason, the delivery time the channel decided (t_rx) "
                     "and the time it was handed over (t_out). Samples still in flight at the "
                     "end have no row. Lateness = t_out − t_rx (sim ms).</p>")
        parts.append(_table(["link", "samples with a fate", "delivered", "duplicates",
                             "dropped by reason", "lateness p50 / p99 / max (ms)"],
                            event_log_rows(log), left=(0, 4)))
        parts.append(_img(fig_event_log(run, log), "per-sample fates"))
    parts.append("<h2>Information age</h2>")
    png, text = fig_info_age(run)
    if png is not None:
        parts.append(_img(png, "information age") + f"<p class='shows'>{_e(text)}</p>")
    else:
        ages = [(v.id, run.metrics[v.id].get("info_age")) for v in run.followers]
        ages = [(vid, a) for vid, a in ages if a]
        txt = "No recording.sqlite: information age over time is not available."
        if ages:
            txt += " From summary.json (after the transient): " + "; ".join(
                f"AUV {vid} mean {_fmt(_num(a.get('mean')), ' s')}, max "
                f"{_fmt(_num(a.get('max')), ' s')}" for vid, a in ages) + "."
        parts.append(f"<p class='note'>{_e(txt)}</p>")
    parts.append("<p class='note'>Written by tools/report.py from the run directory.</p>")
    parts.append("</body></html>")
    return "\n".join(parts)


# ------------------------------------------------------------------------------------------


def parse_args(argv):
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n")[0])
    ap.add_argument("run_dir", help="run directory (summary.json, trajectory.csv, "
                                    "scenario.yaml, recording.sqlite)")
    ap.add_argument("--out", metavar="FILE", help="output file (default RUN_DIR/report.html)")
    return ap.parse_args(argv)


def main(argv=None):
    args = parse_args(sys.argv[1:] if argv is None else argv)
    out = args.out or os.path.join(args.run_dir, "report.html")
    try:
        if not os.path.isdir(args.run_dir):
            raise InputError(args.run_dir, "not a directory")
        run = Run(args.run_dir)
        _import_pyplot()
        text = build_html(run)
        try:
            with open(out, "w", encoding="utf-8") as f:
                f.write(text)
        except OSError as e:
            raise InputError(out, f"cannot write: {e}")
    except InputError as e:
        sys.stderr.write(f"{PROG}: error: {e}\n")
        return EXIT_BAD_INPUT
    print(out + (" (INCOMPLETE run)" if run.incomplete else ""))
    return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
