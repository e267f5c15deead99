"""The HTML report of one run directory: the page's data, rendered from templates/report.html.

Everything shown comes from the run directory as C++ wrote it: the key numbers from
summary.json, the figures from trajectory.csv and recording.sqlite. The page is
self-contained: images are embedded as base64 PNG, the CSS is inline.
"""

import base64
import math
import os
import subprocess
import sys

import jinja2

from . import figures as F
from .rundir import number

HERE = os.path.dirname(os.path.abspath(__file__))


def _dict(x):
    return x if isinstance(x, dict) else {}


def _list(x):
    return x if isinstance(x, list) else []


def incomplete_reasons(run):
    """Why the run is incomplete (empty: it is complete), from summary.json and the
    recording's meta."""
    s, rec, out = run.summary, run.recording, []
    if s.get("complete") is False:
        why = [str(s["failure"])] if s.get("failure") else []
        if s.get("diverged"):
            why.append("the simulation diverged")
        why += [str(p) for p in _list(_dict(s.get("launcher")).get("problems"))]
        why += [f"{p.get('name')}: {p.get('status')}" for p in _list(s.get("processes"))
                if isinstance(p, dict) and p.get("failed")]
        out.append("summary.json says complete = false" + (f" ({'; '.join(why)})" if why else ""))
    if s.get("rebuilt_from"):
        out.append(f"trajectory.csv and summary.json were rebuilt from {s['rebuilt_from']} "
                   "(the run did not write them)")
    if rec is not None:
        if not rec.complete:
            out.append("the recording was not closed (meta complete = "
                       f"{rec.meta.get('complete', 'absent')}: the monitor was killed mid-run?)")
        end = rec.meta.get("end_reason")
        if end is not None and end != "duration":
            out.append(f"the recording ended early (end_reason = {end})")
    dur = number(s.get("duration_s"))
    if math.isfinite(dur) and run.traj.t.size and run.traj.t_end < dur - 1.0:
        out.append(f"data end at t = {run.traj.t_end:.1f} s of {dur:g} s")
    return out


def time_scale(run):
    ts = number(_dict(run.summary.get("launcher")).get("time_scale"))
    if math.isfinite(ts):
        return ts
    if run.recording is not None:
        from .rundir import parse_number
        return parse_number(run.recording.meta.get("time_scale"))
    return None


def vehicle_rows(run):
    rows = []
    for v in run.traj.vehicles:
        s = run.vehicle_summary(v.id)
        err = _dict(s.get("tracking_error") if v.leader is None else s.get("pair_error"))
        age = _dict(s.get("info_age_s"))
        u = number(s.get("mean_u_mps"))
        rows.append({"id": v.id, "leader": v.leader, "travel": s.get("travel"),
                     "still": math.isfinite(u) and abs(u) < 0.05, "mean_u": u,
                     "rms": err.get("rms_m"), "p95": err.get("p95_m"), "max": err.get("max_m"),
                     "settle": err.get("settle_time_s"),
                     "shape_rms": _dict(s.get("shape_error")).get("rms_m"),
                     "age": (age.get("mean"), age.get("max")) if age else None})
    return rows


def link_rows(run):
    rows = []
    for link in _list(run.summary.get("links")):
        if not isinstance(link, dict):
            continue
        sent, deliv = number(link.get("sent")), number(link.get("delivered"))
        reasons = _dict(link.get("dropped_by_reason"))
        delay = _dict(link.get("delay_s"))
        rows.append({"name": f"{link.get('src')}→{link.get('dst')}", "sent": sent,
                     "delivered": deliv, "ratio": deliv / sent if sent > 0 else math.nan,
                     "dropped": number(link.get("dropped")),
                     "reasons": ", ".join(f"{k} {n}" for k, n in sorted(reasons.items())) or "—",
                     "gaps": number(link.get("unintended_gaps"), 0.0),
                     "in_flight": number(link.get("in_flight")),
                     "p50": number(delay.get("p50")), "p99": number(delay.get("p99"))})
    return rows


MEDIUM_OUTCOMES = ("delivered", "noise", "collision", "half_duplex", "out_of_range",
                   "not_detected", "link_loss")


def medium_section(run):
    """The shared medium's counters per vehicle (summary.json "medium"), or None: as sender
    (emissions, airtime, frames that did not fit their slot) and at each receiver, every
    arrival by outcome, the deliveries from its leader and the frames it overheard (decoded from
    a vehicle it does not follow, discarded)."""
    m = run.summary.get("medium")
    if not isinstance(m, dict):
        return None
    from_leader = {}
    for p in _list(m.get("pairs")):
        if isinstance(p, dict) and p.get("listened"):
            n = number(_dict(p.get("outcomes")).get("delivered"), 0.0)
            from_leader[p.get("dst")] = from_leader.get(p.get("dst"), 0.0) + n
    rows = []
    for n in _list(m.get("nodes")):
        if not isinstance(n, dict):
            continue
        sender, received = _dict(n.get("sender")), _dict(n.get("received"))
        rows.append({"id": n.get("id"), "emissions": number(sender.get("emissions")),
                     "airtime": number(sender.get("airtime_s")),
                     "no_fit": number(sender.get("no_fit"), 0.0),
                     "outcomes": [number(received.get(o), 0.0) for o in MEDIUM_OUTCOMES],
                     "from_leader": from_leader.get(n.get("id"), 0.0),
                     "overheard": number(n.get("overheard"), 0.0)})
    return {"profile": m.get("profile", "—"), "mac": m.get("mac", "—"),
            "mode": m.get("mode", "—"), "airtime": number(m.get("airtime_s")),
            "cycle": number(m.get("cycle_s")), "outcomes": MEDIUM_OUTCOMES, "rows": rows}


def event_rows(run):
    """One row per event kind: count, first and last time, the first one's description."""
    kinds = {}
    for e in _list(run.summary.get("events")):
        if isinstance(e, dict):
            kinds.setdefault(str(e.get("kind", "")), []).append(e)
    return [{"kind": k, "count": len(v), "first": number(v[0].get("t")),
             "last": number(v[-1].get("t")), "text": str(v[0].get("text", ""))[:90]}
            for k, v in sorted(kinds.items())]


def event_log_rows(log):
    rows = []
    for key in sorted(log["counts"]):
        c = log["counts"][key]
        deliv, dup = c.get(("delivered", ""), 0), c.get(("duplicate", ""), 0)
        drops = {r: n for (f, r), n in c.items() if f == "dropped"}
        late = log["lateness"].get(key)
        rows.append([f"{key[0]}→{key[1]}", str(deliv + sum(drops.values())), str(deliv),
                     str(dup), ", ".join(f"{r} {n}" for r, n in sorted(drops.items())) or "—",
                     (f"{late['p50'] * 1e3:.2f} / {late['p99'] * 1e3:.2f} / "
                      f"{late['max'] * 1e3:.1f}") if late else "—"])
    return rows


def trajectory_figures(run, warn):
    """[(title, png bytes or None, note)] for Figs 10 and 11: plots/ if there (made by
    plot_run.py when missing), else drawn here."""
    plots = os.path.join(run.dir, "plots")
    names = [("fig10_trajectories", "3-D trajectories (Fig 10)", F.fig_trajectories),
             ("fig11_formation", "formation snapshots (Fig 11)", F.fig_formation)]
    have = lambda: all(os.path.isfile(os.path.join(plots, n + ".png")) for n, _, _ in names)  # noqa
    if not have() and not run.summary.get("rebuilt_from"):
        r = subprocess.run([sys.executable, os.path.join(HERE, "plot_run.py"), run.dir,
                            "--only", "fig10,fig11"], stdout=subprocess.DEVNULL,
                           stderr=subprocess.PIPE, text=True)
        if r.returncode != 0:
            warn(f"plot_run.py failed: {r.stderr.strip()[:300]}")
    out = []
    for stem, what, build in names:
        path = os.path.join(plots, stem + ".png")
        if os.path.isfile(path):
            with open(path, "rb") as f:
                out.append((what, f.read(), f"plots/{stem}.png"))
        else:
            out.append((what, F.png(build(run)), "drawn from trajectory.csv"))
    return out


def data_source(run):
    src = "trajectory.csv + summary.json"
    if run.summary.get("rebuilt_from"):
        src += f" (rebuilt by auvsim report from {run.summary['rebuilt_from']})"
    elif run.recording is not None:
        src += " + recording.sqlite"
    return src


def sections(run, warn):
    """The figures, each (heading, png or None, sentence or note, is_note)."""
    out = []
    png, text = F.fig_formation_error(run)
    out.append(("Formation error over time", png, text, False))
    png, text = F.fig_pair_axes(run)
    out.append(("Pair errors per axis", png, text, False))
    sentence = F.trajectory_sentence(run)
    for what, png, where in trajectory_figures(run, warn):
        out.append((what, png, f"{sentence} ({where})", False))
    for heading, (png, text) in (("Navigation: estimate against truth", F.fig_navigation(run)),
                                 ("Actuators: control asked and delivered",
                                  F.fig_actuators(run))):
        out.append((heading, png, text, png is None))
    series = run.recording.link_series() if run.recording is not None else {}
    if series:
        png, text = F.fig_links(run, series)
        out.append(("Links over time", png, text, False))
    else:
        out.append(("Links over time", None, "No recording.sqlite (in-process run): link "
                    "counters over time are not recorded; the link table above holds the "
                    "totals.", True))
    return out


def info_age_section(run):
    png, text = F.fig_info_age(run)
    if png is not None:
        return png, text, False
    ages = [(v.id, _dict(run.vehicle_summary(v.id).get("info_age_s")))
            for v in run.traj.followers]
    txt = "No recording.sqlite: information age over time is not available."
    ages = [(vid, a) for vid, a in ages if a]
    if ages:
        txt += " From summary.json (after the transient): " + "; ".join(
            f"AUV {vid} mean {F.fmt(number(a.get('mean')), ' s')}, max "
            f"{F.fmt(number(a.get('max')), ' s')}" for vid, a in ages) + "."
    return None, txt, True


def _b64(png):
    return base64.b64encode(png).decode("ascii")


def render(run, warn):
    """The page, as text."""
    s = run.summary
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(os.path.join(HERE, "templates")),
                             autoescape=True, undefined=jinja2.StrictUndefined,
                             trim_blocks=True, lstrip_blocks=True)
    env.filters["fmt"] = F.fmt
    env.filters["b64"] = _b64
    comm = _dict(s.get("communication"))
    log = run.recording.event_log if run.recording is not None else None
    age_png, age_text, age_note = info_age_section(run)
    context = {
        "name": run.name, "incomplete": incomplete_reasons(run), "mode": s.get("mode", "—"),
        "seed": s.get("seed"), "simulated_s": number(s.get("simulated_s"), run.traj.t_end),
        "duration_s": number(s.get("duration_s")), "time_scale": time_scale(run),
        "comm": comm, "window": F.metrics_window(run), "data": data_source(run),
        "numbers": sorted(_dict(s.get("numbers")).items()),
        "vehicles": vehicle_rows(run), "formation": _dict(s.get("formation")),
        "computed": bool(s.get("rebuilt_from")), "links": link_rows(run),
        "medium": medium_section(run),
        "processes": [p for p in _list(s.get("processes")) if isinstance(p, dict)],
        "show_processes": bool(s.get("processes")) or s.get("mode") == "distributed",
        "phases": run.phases(), "events": event_rows(run),
        "sections": sections(run, warn),
        "event_log": event_log_rows(log) if log is not None else None,
        "event_log_png": F.fig_event_log(run, log) if log is not None else None,
        "age_png": age_png, "age_text": age_text, "age_note": age_note,
        "no_link_samples": all(number(link.get("sent"), 0) == 0
                               for link in _list(s.get("links")) if isinstance(link, dict)),
    }
    return env.get_template("report.html").render(**context)
