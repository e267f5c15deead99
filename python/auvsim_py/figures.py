"""The figures of a run: the paper's Figs 3-11 (plot_run.py) and the report's diagnostics.

Each figure function takes a rundir.RunDir and returns a matplotlib Figure (or None when the
run has nothing to draw); the report's functions also return the sentence that says what the
figure shows, built from summary.json's numbers. Positions are NED (x north, y east, z down);
depth axes are inverted so deeper is lower.
"""

import io
import math
import sys

import numpy as np


def _environment_error(prog, e):  # not bad input: exit status 1
    sys.stderr.write(f"{prog}: error: needs numpy and matplotlib ({e}); on Debian: "
                     "apt-get install python3-numpy python3-matplotlib\n")
    sys.exit(1)


plt = None  # matplotlib.pyplot, imported by pyplot() once the input is known to be good


def pyplot(prog):
    """Imports matplotlib (Agg) on first use; exits 1 with a message if it is missing."""
    global plt
    if plt is None:
        try:
            import matplotlib

            matplotlib.use("Agg")
            import matplotlib.pyplot
            from mpl_toolkits.mplot3d import Axes3D  # noqa: F401  (registers the projection)
        except ImportError as e:
            _environment_error(prog, e)
        plt = matplotlib.pyplot
    return plt


def title(run, what):
    return f"{run.name}: {what}" + ("" if run.complete else " (incomplete run)")


def colors(n):
    cmap = plt.get_cmap("tab10" if n <= 10 else "tab20")
    return [cmap(i % cmap.N) for i in range(n)]


def png(fig):
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    plt.close(fig)
    return buf.getvalue()


def fmt(x, unit="", digits=3):
    """A number for a sentence or a table cell; '—' for None / NaN."""
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "—"
    if isinstance(x, (int, float)) and not isinstance(x, bool):
        return f"{x:.{digits}g}{unit}"
    return str(x)


# ------------------------------------------------------------------------------------------
# The paper's figures (plot_run.py)


def finish(fig, ax, run, ylabel, what, ncol=2, grid="major"):
    """Labels, title, grid and legend of a figure drawn against time t (s)."""
    ax.set_xlabel("t (s)")
    ax.set_ylabel(ylabel)
    ax.set_title(title(run, what))
    ax.grid(True, which=grid, alpha=0.3)
    ax.legend(fontsize="x-small", ncol=ncol)
    fig.tight_layout()
    return fig


def _axes3d(fig):
    ax = fig.add_subplot(projection="3d")
    ax.set_xlabel("x north (m)")
    ax.set_ylabel("y east (m)")
    ax.set_zlabel("z depth (m)")
    return ax


def _finish3d(ax):
    ax.invert_zaxis()  # NED: deeper is drawn lower
    ax.legend(loc="upper left", fontsize="small")


def _label(tr, v):
    if v.leader is None:
        return f"AUV {v.id} (global leader)"
    return f"AUV {v.id} (follower {tr.followers.index(v) + 1})"


def fig_leader_trajectory(run):
    tr = run.traj
    lid = tr.leader.id
    fig = plt.figure(figsize=(8, 6.5))
    ax = _axes3d(fig)
    p = tr.pos[lid]
    ax.plot(p[:, 0], p[:, 1], p[:, 2], "b-", lw=1.6, label=r"actual $\eta_{1gl}$")
    if lid in tr.desired:
        d = tr.desired[lid]
        ax.plot(d[:, 0], d[:, 1], d[:, 2], "r--", lw=1.4, label=r"desired $\eta_{1gld}$")
    ax.set_title(title(run, f"global leader (AUV {lid}) trajectory"))
    _finish3d(ax)
    return fig


def _error_axes(run, e, what, labels):
    fig, ax = plt.subplots(figsize=(8, 4.8))
    for j, (name, style) in enumerate(zip(labels, ("-", "--", "-."))):
        ax.plot(run.traj.t, e[:, j], style, lw=1.4, label=name)
    ax.axhline(0.0, color="0.6", lw=0.8)
    return finish(fig, ax, run, "error (m)", what, ncol=1)


def fig_leader_error(run):
    tr = run.traj
    lid = tr.leader.id
    if lid not in tr.desired:
        return None
    return _error_axes(run, tr.pos[lid] - tr.desired[lid],
                       f"global leader (AUV {lid}) error " r"$\eta_{1gl} - \eta_{1gld}$",
                       ("ex", "ey", "ez"))


def fig_pair_error(run, v):
    k = run.traj.followers.index(v) + 1
    d = ", ".join(f"{c:g}" for c in v.offset)
    return _error_axes(run, run.traj.pair_error(v),
                       f"follower {k} (AUV {v.id}) w.r.t. AUV {v.leader}, d = [{d}] m",
                       (f"ex{k}", f"ey{k}", f"ez{k}"))


def fig_trajectories(run):
    tr = run.traj
    fig = plt.figure(figsize=(8.5, 7))
    ax = _axes3d(fig)
    for v, c in zip(tr.vehicles, colors(len(tr.vehicles))):
        p = tr.pos[v.id]
        ax.plot(p[:, 0], p[:, 1], p[:, 2], "-", color=c, lw=1.3, label=_label(tr, v))
        ok = np.flatnonzero(np.all(np.isfinite(p), axis=1))
        if ok.size:
            ax.scatter(*p[ok[0]], color=c, marker="o", s=18)
            ax.scatter(*p[ok[-1]], color=c, marker="^", s=28)
    ax.set_title(title(run, "trajectories of all vehicles (o start, ^ end)"))
    _finish3d(ax)
    return fig


def snapshot_indices(t, count=6):
    """Sample indices of `count` instants spread evenly over the run (nearest samples)."""
    targets = np.linspace(t[0], t[-1], count)
    return sorted({int(np.argmin(np.abs(t - x))) for x in targets})


def fig_formation(run):
    tr = run.traj
    fig = plt.figure(figsize=(9, 7))
    ax = _axes3d(fig)
    idx = snapshot_indices(tr.t)
    cmap = plt.get_cmap("viridis")
    for n, i in enumerate(idx):
        c = cmap(n / max(1, len(idx) - 1))
        good = {v.id: tr.pos[v.id][i] for v in tr.vehicles if np.all(np.isfinite(tr.pos[v.id][i]))}
        if not good:
            continue
        arr = np.array(list(good.values()))
        ax.scatter(arr[:, 0], arr[:, 1], arr[:, 2], color=c, s=24, depthshade=False,
                   label=f"t = {tr.t[i]:.4g} s")
        for v in tr.followers:
            if v.id in good and v.leader in good:
                a, b = good[v.id], good[v.leader]
                ax.plot([a[0], b[0]], [a[1], b[1]], [a[2], b[2]], "--", color=c, lw=1.0)
        if n == len(idx) - 1:
            for vid, p in good.items():
                ax.text(p[0], p[1], p[2], f" {vid}", fontsize="x-small")
    ax.set_title(title(run, "formation at several instants (dashed: follower to its leader)"))
    _finish3d(ax)
    return fig


def fig_pair_and_shape_error(run):
    tr = run.traj
    if not tr.followers:
        return None
    fig, ax = plt.subplots(figsize=(8.5, 5))
    floor = 1e-6  # m: keeps exact zeros visible on the log axis
    for k, (v, c) in enumerate(zip(tr.followers, colors(len(tr.followers)))):
        pe = np.linalg.norm(tr.pair_error(v), axis=1)
        se = np.linalg.norm(tr.shape_error(v), axis=1)
        ax.semilogy(tr.t, np.maximum(pe, floor), "-", color=c, lw=1.3,
                    label=f"pair, follower {k + 1} (AUV {v.id})")
        ax.semilogy(tr.t, np.maximum(se, floor), ":", color=c, lw=1.3,
                    label=f"shape, follower {k + 1}")
    return finish(fig, ax, run, "error norm (m)", "|pair error| (solid) and |shape error| "
                  "(dotted)", grid="both")


def fig_speeds(run):
    tr = run.traj
    have = [v for v in tr.vehicles if v.id in tr.u]
    if not have:
        return None
    fig, ax = plt.subplots(figsize=(8.5, 4.8))
    for v, c in zip(have, colors(len(have))):
        ax.plot(tr.t, tr.u[v.id], "-", color=c, lw=1.2, label=_label(tr, v))
    ax.axhline(0.0, color="k", lw=0.8)
    return finish(fig, ax, run, "surge speed u (m/s)",
                  "surge speed u (u < 0: travelling tail first)")


def paper_figures(run):
    """(file stem, builder) for every figure plot_run.py writes, in order."""
    figs = [("fig03_leader_trajectory", lambda: fig_leader_trajectory(run)),
            ("fig04_leader_error", lambda: fig_leader_error(run))]
    for k, v in enumerate(run.traj.followers):
        figs.append((f"fig{5 + k:02d}_pair{k + 1}_error", lambda v=v: fig_pair_error(run, v)))
    figs += [("fig10_trajectories", lambda: fig_trajectories(run)),
             ("fig11_formation", lambda: fig_formation(run)),
             ("formation_error", lambda: fig_pair_and_shape_error(run)),
             ("speeds", lambda: fig_speeds(run))]
    return figs


# ------------------------------------------------------------------------------------------
# The report's figures: each returns (png bytes, sentence)


def metrics_window(run):
    w = run.summary.get("metrics_window")
    w = w if isinstance(w, dict) else {}
    get = lambda k, d: w.get(k) if isinstance(w.get(k), (int, float)) else d  # noqa: E731
    return {"transient_s": get("transient_s", 30.0),
            "settle_threshold_m": get("settle_threshold_m", 0.5),
            "tolerance_m": get("tolerance_m", 1.0)}


def shade(ax, run, label=True):
    """The degraded phases (red, numbered) and the end of the transient (dotted)."""
    for k, ph in enumerate(run.phases()):
        ax.axvspan(ph["t"], ph["t_end"], color="tab:red", alpha=0.12, lw=0)
        if label:
            ax.text(ph["t"], 1.0, f" {k + 1}", transform=ax.get_xaxis_transform(), va="top",
                    ha="left", fontsize="small", color="tab:red")
    tr, t = metrics_window(run)["transient_s"], run.traj.t
    if t.size and t[0] < tr < run.traj.t_end:
        ax.axvline(tr, color="0.5", ls=":", lw=1.0)


def _phase_sentences(run):
    phases = run.phases()
    if not phases:
        return ["no degradation phase (no link changed its profile)"]
    words = ["recovered = the worst pair error back within its level before the first "
             "degradation and staying there for 5 s"]
    for k, ph in enumerate(phases):
        s = (f"phase {k + 1} ({ph['label']}, t = {ph['t']:.1f}–{ph['t_end']:.1f} s): peak "
             f"{fmt(number_or_none(ph.get('worst_pair_max_m')), ' m')}")
        if ph["t_end"] >= run.traj.t_end - 1e-6:
            s += ", still degraded at the end of the data"
        elif not ph.get("recovered") or ph.get("recovery_s") is None:
            s += "; not recovered before the end of the data"
        else:
            s += f"; recovered {ph['recovery_s']:.1f} s after it ended"
        words.append(s)
    return words


def number_or_none(x):
    return float(x) if isinstance(x, (int, float)) and not isinstance(x, bool) else None


def fig_formation_error(run):
    tr = run.traj
    win = metrics_window(run)
    fig, ax = plt.subplots(figsize=(10, 4.8))
    lines = []
    for v, c in zip(tr.followers, colors(len(tr.followers))):
        n = np.linalg.norm(tr.pair_error(v), axis=1)
        ok = np.isfinite(n)  # joined across missing samples (counted in the sentence)
        ax.semilogy(tr.t[ok], np.maximum(n[ok], 1e-4), "-", color=c, lw=1.3,
                    label=f"AUV {v.id} − AUV {v.leader}")
        lines.append(n)
    ax.axhline(win["settle_threshold_m"], color="k", ls="--", lw=0.8,
               label=f"settle threshold {win['settle_threshold_m']:g} m")
    shade(ax, run)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("|pair error| (m)")
    ax.set_title(title(run, "formation error: |η1f − η1l − d| per pair (shaded: degraded link)"))
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize="x-small", ncol=6, loc="upper center", bbox_to_anchor=(0.5, -0.13))
    fig.tight_layout()
    f = run.summary.get("formation") if isinstance(run.summary.get("formation"), dict) else {}
    words = []
    if f.get("worst_pair_id") is not None:
        words.append(f"after the {win['transient_s']:g} s transient the worst pair (AUV "
                     f"{f['worst_pair_id']}) has an RMS error of "
                     f"{fmt(number_or_none(f.get('worst_pair_rms_m')), ' m')}; the largest pair "
                     f"error is {fmt(number_or_none(f.get('worst_pair_max_m')), ' m')}")
    if lines:
        missing = float(np.mean(~np.isfinite(np.column_stack(lines))))
        if missing > 0.01:
            words.append(f"{100 * missing:.0f}% of the pair samples are missing (a vehicle or "
                         "its leader has no state in that row); the curves join across them")
    words += _phase_sentences(run)
    return png(fig), "; ".join(words) + "."


def fig_pair_axes(run):
    tr = run.traj
    fig, axes = plt.subplots(3, 1, figsize=(10, 7), sharex=True)
    for j, (ax, name) in enumerate(zip(axes, ("ex (north)", "ey (east)", "ez (down)"))):
        for v, c in zip(tr.followers, colors(len(tr.followers))):
            e = tr.pair_error(v)[:, j]
            ok = np.isfinite(e)
            ax.plot(tr.t[ok], e[ok], "-", color=c, lw=1.1, label=f"AUV {v.id}")
        ax.axhline(0, color="0.6", lw=0.8)
        shade(ax, run, label=(j == 0))
        ax.set_ylabel(f"{name} (m)")
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize="x-small", ncol=6, loc="upper right")
    axes[0].set_title(title(run, "pair error per axis η1f − η1l − d"))
    axes[-1].set_xlabel("t (s)")
    fig.tight_layout()
    means = {}
    for v in tr.followers:
        mv = (run.vehicle_summary(v.id).get("pair_error") or {}).get("mean_vector_m")
        if isinstance(mv, list) and len(mv) == 3 and all(number_or_none(c) is not None
                                                         for c in mv):
            means[v.id] = np.array(mv, dtype=float)
    if not means:
        return png(fig), "no mean pair error in summary.json (no data after the transient)."
    vid, mean = max(means.items(), key=lambda kv: float(np.max(np.abs(kv[1]))))
    j = int(np.argmax(np.abs(mean)))
    norms = [float(np.linalg.norm(m)) for m in means.values()]
    spread = max(norms) - min(norms)
    text = (f"largest mean error component after the transient: AUV {vid} {'xyz'[j]} = "
            f"{mean[j]:+.3g} m (mean vector [{', '.join(f'{c:+.2f}' for c in mean)}] m); the "
            f"steady pair errors of the followers differ by {spread:.2g} m")
    return png(fig), text + (" — one common steady lag" if spread < 0.05 else "") + "."


def trajectory_sentence(run):
    tr = run.traj
    lp = tr.pos[tr.leader.id]
    ok = np.flatnonzero(np.all(np.isfinite(lp), axis=1))
    parts = []
    if ok.size:
        dist = float(np.nansum(np.linalg.norm(np.diff(lp[ok], axis=0), axis=1)))
        parts.append(f"the global leader (AUV {tr.leader.id}) covered {dist:.0f} m in "
                     f"{tr.t[ok[-1]] - tr.t[ok[0]]:.0f} s")
    travel = {v.id: run.vehicle_summary(v.id) for v in tr.vehicles}
    still = [vid for vid, s in travel.items()
             if number_or_none(s.get("mean_u_mps")) is not None and abs(s["mean_u_mps"]) < 0.05]
    tf = [vid for vid, s in travel.items() if s.get("travel") == "tail_first" and vid not in still]
    fw = [vid for vid, s in travel.items() if s.get("travel") == "forward" and vid not in still]
    if tf and not fw:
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


def fig_links(run, series):
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(10, 6.5), sharex=True)
    for (key, s), c in zip(sorted(series.items()), colors(len(series))):
        lab = f"{key[0]}→{key[1]}"
        a1.plot(s["tm"], s["ratio"], ".-", color=c, lw=1.0, ms=3, label=lab)
        a2.plot(s["t"], s["p50"], "-", color=c, lw=1.2, label=f"{lab} p50")
        a2.plot(s["t"], s["p99"], ":", color=c, lw=1.2, label=f"{lab} p99")
    for ax in (a1, a2):
        shade(ax, run, label=(ax is a1))
        ax.grid(True, alpha=0.3)
    a1.set_ylim(-0.05, 1.05)
    a1.set_ylabel("delivery ratio per interval")
    a1.set_title(title(run, "link delivery ratio (Δdelivered / (Δdelivered + Δdropped)) and "
                            "delay"))
    a1.legend(fontsize="x-small", ncol=6, loc="lower left")
    a2.set_ylabel("delay (s)")
    a2.set_xlabel("t (s)")
    a2.legend(fontsize="xx-small", ncol=5, loc="upper left")
    fig.tight_layout()
    worst = None
    for key, s in series.items():
        if np.isfinite(s["ratio"]).any():
            k = int(np.nanargmin(s["ratio"]))
            if worst is None or s["ratio"][k] < worst[1]:
                worst = (key, float(s["ratio"][k]), float(s["tm"][k]))
    parts = []
    if worst is not None and worst[1] >= 1.0:
        parts.append("every sample whose fate was decided was delivered (ratio 1 in every "
                     "interval)")
    elif worst is not None:
        parts.append(f"lowest delivery ratio in one interval {worst[1]:.2f} on link "
                     f"{worst[0][0]}→{worst[0][1]} (interval ending t = {worst[2]:.1f} s)")
    else:
        parts.append("no sample was delivered or dropped in any interval")
    p99 = [(key, float(np.nanmax(s["p99"]))) for key, s in series.items()
           if np.isfinite(s["p99"]).any()]
    if p99:
        k, v = max(p99, key=lambda x: x[1])
        parts.append(f"largest p99 delay {v:.3g} s on link {k[0]}→{k[1]}")
    rates = [np.nanmedian(s["sent_rate"]) for s in series.values()
             if np.isfinite(s["sent_rate"]).any()]
    if rates:
        parts.append(f"median send rate {np.median(rates):.3g} samples/s per link")
    return png(fig), "; ".join(parts) + "."


def fig_event_log(run, log):
    keys = sorted(log["points"])
    fig, axes = plt.subplots(len(keys), 1, figsize=(10, 1.9 * len(keys) + 0.8), sharex=True,
                             squeeze=False)
    reasons = sorted({r for k in keys for _, r in log["points"][k]["dropped"]})
    rcols = dict(zip(reasons, colors(max(1, len(reasons)))))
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
        shade(ax, run, label=False)
        ax.set_ylabel(f"{key[0]}→{key[1]}\ndelay (s)", fontsize="small")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize="xx-small", ncol=4, loc="upper right")
    axes[0, 0].set_title(title(run, "every sample's fate (event log): delay t_out − t_tx of "
                                    "delivered samples, drops marked below by reason"))
    axes[-1, 0].set_xlabel("t submitted (s)")
    fig.tight_layout()
    return png(fig)


def fig_info_age(run):
    rec = run.recording
    have = [v for v in run.traj.followers if rec is not None and v.id in rec.truth and
            "info_age" in rec.truth[v.id]]
    if not have:
        return None, None
    fig, ax = plt.subplots(figsize=(10, 4.2))
    for v, c in zip(have, colors(len(have))):
        d = rec.truth[v.id]
        age = np.where(d["info_age"] >= 0, d["info_age"], np.nan)  # -1: no sample yet
        ax.plot(d["t"], age, "-", color=c, lw=1.1, label=f"AUV {v.id} (from AUV {v.leader})")
    shade(ax, run)
    finish(fig, ax, run, "information age (s)",
           "age of the newest leader sample at each follower", ncol=3)
    ages = [(v.id, run.vehicle_summary(v.id).get("info_age_s") or {}) for v in have]
    ages = [(vid, number_or_none(a.get("mean")), number_or_none(a.get("max")))
            for vid, a in ages if isinstance(a, dict)]
    ages = [a for a in ages if a[1] is not None and a[2] is not None]
    if not ages:
        return png(fig), "summary.json has no information age after the transient window."
    worst = max(ages, key=lambda a: a[2])
    text = (f"after the transient the mean information age is "
            f"{np.mean([a[1] for a in ages]):.3g} s over the followers; the largest is "
            f"{worst[2]:.3g} s (AUV {worst[0]})")
    if run.traj.t_end > 0 and worst[1] > 0.25 * run.traj.t_end:
        text += " — the followers are steering on very old leader positions"
    return png(fig), text + "."


def fig_navigation(run):
    """|estimate - truth| of every vehicle over time: (png, sentence), png None when the run
    has no estimate or the estimate is the truth."""
    tr = run.traj
    err = {v.id: np.linalg.norm(tr.estimate[v.id] - tr.pos[v.id], axis=1)
           for v in tr.vehicles if v.id in tr.estimate}
    err = {vid: e for vid, e in err.items() if np.any(np.isfinite(e))}
    if not err:
        return None, ("trajectory.csv has no position estimates (xe ye ze): the navigation "
                      "error is not known for this run.")
    worst = max(err, key=lambda vid: float(np.nanmax(err[vid])))
    if float(np.nanmax(err[worst])) < 1e-9:
        return None, ("every vehicle's position estimate equals its true position (no "
                      "navigation error in this scenario).")
    fig, ax = plt.subplots(figsize=(10, 4.2))
    for vid, c in zip(err, colors(len(err))):
        ax.plot(tr.t, err[vid], "-", color=c, lw=1.1, label=f"AUV {vid}")
    shade(ax, run)
    finish(fig, ax, run, "|estimate − truth| (m)",
           "navigation error: each vehicle's own position estimate against its truth", ncol=6)
    last = {vid: float(e[np.flatnonzero(np.isfinite(e))[-1]]) for vid, e in err.items()}
    text = (f"the largest navigation error is {float(np.nanmax(err[worst])):.3g} m (AUV "
            f"{worst}); at the end the estimates are off by {min(last.values()):.3g} to "
            f"{max(last.values()):.3g} m. Leaders send their estimate; the metrics above are "
            f"on the truth")
    return png(fig), text + "."


def fig_actuators(run):
    """Asked against delivered control of the vehicle whose actuators fell shortest:
    (png, sentence), png None when nothing was limited or the run does not report it."""
    tr = run.traj
    have = [v for v in tr.vehicles if v.id in tr.tau and v.id in tr.tau_delivered and
            np.any(np.isfinite(tr.tau_delivered[v.id]))]
    if not have:
        return None, ("trajectory.csv has no delivered control (tauX_dlv tauM_dlv tauN_dlv): "
                      "what the actuators gave is not known for this run.")
    short = {v.id: np.abs(tr.tau[v.id] - tr.tau_delivered[v.id]) for v in have}
    worst = max(short, key=lambda vid: float(np.nanmax(short[vid])))
    if float(np.nanmax(short[worst])) < 1e-9:
        return None, ("every vehicle's actuators delivered exactly the control asked (ideal "
                      "actuators in this scenario).")
    fig, axes = plt.subplots(3, 1, figsize=(10, 7), sharex=True)
    for j, (ax, name) in enumerate(zip(axes, ("tauX (N)", "tauM (N m)", "tauN (N m)"))):
        ax.plot(tr.t, tr.tau[worst][:, j], "--", color="0.5", lw=1.0, label="asked")
        ax.plot(tr.t, tr.tau_delivered[worst][:, j], "-", color="C3", lw=1.2, label="delivered")
        shade(ax, run, label=False)
        ax.set_ylabel(name)
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize="x-small", loc="upper right")
    axes[0].set_title(title(run, f"AUV {worst}: control asked by the controller and delivered "
                                 "by the actuators"))
    axes[-1].set_xlabel("t (s)")
    fig.tight_layout()
    parts = []
    for v in have:
        asked, got = tr.tau[v.id], tr.tau_delivered[v.id]
        ok = np.all(np.isfinite(asked) & np.isfinite(got), axis=1)
        limited = np.any(np.abs(asked[ok] - got[ok]) > 0.01 * np.abs(asked[ok]) + 1e-9, axis=1)
        parts.append((float(np.mean(limited)) if limited.size else 0.0, v.id))
    frac, vid = max(parts)
    text = (f"AUV {worst}'s actuators fell short by up to "
            f"{', '.join(f'{float(np.nanmax(short[worst][:, j])):.3g}' for j in range(3))} "
            f"(X N, M N m, N N m); AUV {vid} got less than asked (by more than 1 %) in "
            f"{100 * frac:.0f} % of the samples")
    return png(fig), text + "."
