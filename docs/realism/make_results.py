#!/usr/bin/env python3
"""Reproduces docs/realism/: the paper scenario on real actuators vs ideal, hold vs predict on
turning missions over sampled and acoustic channels, and the effect sweeps.

    python3 docs/realism/make_results.py [--auvsim build/bin/auvsim] [--work DIR] [--seeds N] [--only PART]

Runs `auvsim sim` and `auvsim sweep` (in process, both cores) and writes results.json, the
sweep CSVs and the figures next to this file. A few minutes on two cores.
"""
import argparse
import csv
import json
import math
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
SCEN = os.path.join(ROOT, "deploy", "scenarios")

import numpy as np  # noqa: E402
import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

MISSIONS = ("circle", "helix", "lawnmower")
CHANNELS = ("ideal", "nominal", "whoi_fsk80")  # all sampled at the scenario's 1 Hz
TURN_RATES = "1:7:2"  # deg/s: radius 57, 19, 11.5, 8.2 m at 1 m/s


def run(cmd):
    print("+", " ".join(cmd), flush=True)
    # The generated scenario copies live outside deploy/: name the profiles' directory.
    env = dict(os.environ, AUVSIM_PROFILES_DIR=os.path.join(ROOT, "deploy", "profiles"))
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, env=env)


def variant(work, base, name, extra, duration=None, subs=()):
    """A copy of deploy/scenarios/<base>.yaml with `extra` YAML appended (new top-level keys)
    and each (old, new) of `subs` replaced."""
    with open(os.path.join(SCEN, base + ".yaml"), encoding="utf-8") as f:
        text = f.read()
    for old, new in subs:
        assert old in text, (base, old)
        text = text.replace(old, new)
    text = text.replace("vehicle_file: ../vehicles/", "vehicle_file: " +
                        os.path.join(ROOT, "deploy", "vehicles") + "/")
    text = text.replace("name: " + base, "name: " + name)
    if duration is not None:
        lines = [("duration_s: %g" % duration) if ln.startswith("duration_s:") else ln
                 for ln in text.splitlines()]
        text = "\n".join(lines) + "\n"
    path = os.path.join(work, name + ".yaml")
    with open(path, "w", encoding="utf-8") as f:
        f.write(text + extra)
    return path


def load_csv(path):
    with open(path, encoding="utf-8", newline="") as f:
        rows = list(csv.reader(f))
    head = rows[0]
    data = np.array([[float(c) if c.strip() else math.nan for c in r] for r in rows[1:]])
    return {h: data[:, i] for i, h in enumerate(head)}


def pair_errors(summary, traj):
    """{follower id: |p_f - p_l - d|(t)} from trajectory.csv."""
    out = {}
    for v in summary["vehicles"]:
        if v["leader"] is None:
            continue
        f, l, d = v["id"], v["leader"], v["offset_m"]
        e = np.zeros_like(traj["t"])
        for k, c in enumerate("xyz"):
            e += (traj[f"{f}.{c}"] - traj[f"{l}.{c}"] - d[k]) ** 2
        out[f] = np.sqrt(e)
    return out


def formed_time(t, worst, limit):
    """First time after which the worst pair error stays below `limit` (None: never)."""
    above = np.nonzero(worst >= limit)[0]
    if above.size == 0:
        return 0.0
    if above[-1] + 1 >= t.size:
        return None
    return float(t[above[-1] + 1])


def actuators(auvsim, work, results):
    """The paper scenario (both rho signs) on ideal and on the REMUS 100's actuators."""
    paper_law = (("law: autopilot", "law: paper"),)
    cases = {
        "prism_forward ideal": variant(work, "prism_forward", "fwd_ideal", "", 300),
        "prism_forward propeller_fins": variant(
            work, "prism_forward", "fwd_real", "\nactuators:\n  model: propeller_fins\n", 300),
        "realistic_prism paper law": variant(work, "realistic_prism", "real_paper", "", 300,
                                             paper_law),
        "realistic_prism autopilot": variant(work, "realistic_prism", "real_autopilot", "", 300),
        "paper_prism ideal": variant(work, "paper_prism", "paper_ideal", "", 300),
        "paper_prism propeller_fins": variant(
            work, "paper_prism", "paper_real", "\nactuators:\n  model: propeller_fins\n", 300),
        "prism_forward saturation": variant(
            work, "prism_forward", "fwd_sat", "\nactuators:\n  model: saturation\n", 300),
    }
    out = {}
    series = {}
    for label, path in cases.items():
        d = os.path.join(work, os.path.basename(path)[:-5])
        run([auvsim, "sim", path, "--out", d, "-q"])
        with open(os.path.join(d, "summary.json"), encoding="utf-8") as f:
            s = json.load(f)
        traj = load_csv(os.path.join(d, "trajectory.csv"))
        pe = pair_errors(s, traj)
        worst = np.max(np.vstack(list(pe.values())), axis=0)
        t = traj["t"]
        lead = s["vehicles"][0]["id"]
        asked = np.abs(np.vstack([traj[f"{lead}.tau{a}"] for a in "XMN"]))
        dlv = np.abs(np.vstack([traj[f"{lead}.tau{a}_dlv"] for a in "XMN"]))
        out[label] = {
            "diverged": s["diverged"],
            "worst_pair_rms_m": s["formation"]["worst_pair_rms_m"],
            "worst_pair_max_m": s["formation"]["worst_pair_max_m"],
            "leader_rms_m": s["formation"]["leader_rms_m"],
            "shape_rms_m": s["formation"]["shape_rms_m"],
            "worst_pair_max_after_90s_m": float(np.nanmax(worst[t >= 90.0])),
            "formed_2m_s": formed_time(t, worst, 2.0),
            "formed_1m_s": formed_time(t, worst, 1.0),
            "travel": sorted({v["travel"] for v in s["vehicles"]}),
            "mean_u_mps": [round(v["mean_u_mps"], 3) for v in s["vehicles"]],
            "leader_peak_asked": [float(np.nanmax(a)) for a in asked],
            "leader_peak_delivered": [float(np.nanmax(a)) for a in dlv],
        }
        series[label] = (t, worst, traj, s)
    results["actuators"] = out
    plot_actuators(series)


def plot_actuators(series):
    fig, ax = plt.subplots(1, 3, figsize=(16, 4.8))
    for label in ("prism_forward ideal", "prism_forward propeller_fins",
                  "realistic_prism paper law", "realistic_prism autopilot"):
        t, worst, _, _ = series[label]
        ax[0].semilogy(t, np.maximum(worst, 1e-3), label=label)
    ax[0].axhline(2.0, color="k", ls="--", lw=1, label="2 m")
    ax[0].set_xlabel("t (s)")
    ax[0].set_ylabel("worst pair error (m)")
    ax[0].set_title("formation: worst pair error")
    ax[0].legend(fontsize=8)
    ax[0].grid(True, which="both", alpha=0.3)
    for panel, label in ((ax[1], "realistic_prism paper law"),
                         (ax[2], "realistic_prism autopilot")):
        _, _, traj, s = series[label]
        for v in s["vehicles"]:
            panel.plot(traj[f"{v['id']}.y"], traj[f"{v['id']}.x"], lw=1, label=f"{v['id']}")
        panel.set_xlabel("east (m)")
        panel.set_ylabel("north (m)")
        panel.set_title(label + ": paths")
        panel.set_aspect("equal", adjustable="datalim")
        panel.grid(True, alpha=0.3)
    ax[1].legend(fontsize=7, ncol=3)
    fig.tight_layout()
    fig.savefig(os.path.join(HERE, "actuators_formation.png"), dpi=100)
    plt.close(fig)
    # Asked vs delivered, the leader and follower 1 of the real-actuator run.
    _, _, traj, s = series["realistic_prism autopilot"]
    fig, ax = plt.subplots(2, 3, figsize=(15, 6), sharex=True)
    for row, vid in enumerate((s["vehicles"][0]["id"], s["vehicles"][1]["id"])):
        for col, (a, unit) in enumerate((("X", "N"), ("M", "N m"), ("N", "N m"))):
            p = ax[row][col]
            p.plot(traj["t"], traj[f"{vid}.tau{a}"], lw=0.8, label="asked")
            p.plot(traj["t"], traj[f"{vid}.tau{a}_dlv"], lw=1.2, label="delivered")
            p.set_yscale("symlog", linthresh=1.0)
            p.set_title(f"vehicle {vid}: tau{a} ({unit})")
            p.grid(True, alpha=0.3)
    ax[0][0].legend(fontsize=8)
    for p in ax[1]:
        p.set_xlabel("t (s)")
    fig.tight_layout()
    fig.savefig(os.path.join(HERE, "actuators_tau.png"), dpi=100)
    plt.close(fig)


def sweep(auvsim, scenario, out, args, seeds):
    run([auvsim, "sweep", scenario, "--seeds", str(seeds), "--jobs", "2", "--out", out, "-q",
         "--plot"] + args)
    with open(os.path.join(out, "sweep.json"), encoding="utf-8") as f:
        return json.load(f)


def curves(doc):
    """{axis: {"values": [...], policy: {"mean_rms": [...], "worst_max": [...], "frontier"}}}"""
    out = {}
    for name, a in doc["axes"].items():
        entry = {"values": a["values"]}
        for pol, c in a["policies"].items():
            entry[pol] = {"mean_rms": c["mean"]["rms"], "worst_max": c["worst"]["max"],
                          "diverged": c["diverged"], "frontier": c["frontier"]}
        out[name] = entry
    return out


def idealised(work, m):
    """realistic_<m> with ideal actuators, no current and exact navigation: the mission and
    the channel alone."""
    path = variant(work, f"realistic_{m}", f"ideal_{m}", "")
    with open(path, encoding="utf-8") as f:
        text = f.read()
    for old, new in (("model: propeller_fins", "model: ideal"),
                     ("law: autopilot", "law: paper"),
                     ("model: dead_reckoning", "model: truth"),
                     ("velocity_mps: [0, 0.1, 0]", "velocity_mps: [0, 0, 0]"),
                     ("gm_sigma_mps: 0.03", "gm_sigma_mps: 0")):
        text = text.replace(old, new)
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)
    return path


def missions(auvsim, work, results, seeds):
    for key, make in (("missions", lambda m: os.path.join(SCEN, f"realistic_{m}.yaml")),
                      ("missions_idealised", lambda m: idealised(work, m))):
        out = {}
        for m in MISSIONS:
            for ch in CHANNELS:
                d = os.path.join(work, f"{key}_{m}_{ch}")
                doc = sweep(auvsim, make(m), d,
                            ["--turn-rate-dps", TURN_RATES, "--link-profile", ch], seeds)
                out[f"{m} {ch}"] = curves(doc)["turn_rate_dps"]
        results[key] = out
        plot_missions(out, key)


def plot_missions(out, key):
    fig, ax = plt.subplots(1, len(MISSIONS), figsize=(16, 4.8), sharey=True)
    styles = {"hold": "-o", "predict": "--s"}
    for k, m in enumerate(MISSIONS):
        for j, ch in enumerate(CHANNELS):
            c = out[f"{m} {ch}"]
            for pol in ("hold", "predict"):
                y = [v if v is not None else np.nan for v in c[pol]["mean_rms"]]
                ax[k].semilogy(c["values"], y, styles[pol], color=f"C{j}", ms=4,
                               label=f"{ch} {pol}")
        ax[k].axhline(2.0, color="k", ls=":", lw=1)
        ax[k].set_title(f"realistic_{m}" + (" (idealised)" if key != "missions" else ""))
        ax[k].set_xlabel("mission turn rate (deg/s)")
        ax[k].grid(True, which="both", alpha=0.3)
    ax[0].set_ylabel("worst pair error RMS, mean over seeds (m)")
    ax[0].legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(os.path.join(HERE, f"{key}_hold_predict.png"), dpi=100)
    plt.close(fig)


def effects(auvsim, work, results, seeds):
    axes = {"current_mps": ["--current-mps", "0:0.4:0.1"],
            "nav_drift_mps": ["--nav-drift-mps", "0:0.04:0.01"],
            "actuator_scale": ["--actuator-scale", "0.25:1.75:0.5"]}
    out = {}
    for name, arg in axes.items():
        d = os.path.join(work, f"effect_{name}")
        doc = sweep(auvsim, os.path.join(SCEN, "realistic_circle.yaml"), d,
                    arg + ["--link-profile", "nominal"], seeds)
        out[name] = curves(doc)[name]
        for png in os.listdir(os.path.join(d, "plots")):
            os.replace(os.path.join(d, "plots", png), os.path.join(HERE, png))
        os.replace(os.path.join(d, "sweep.csv"), os.path.join(HERE, f"sweep_{name}.csv"))
    results["effects"] = out


def frontier(auvsim, work, results, seeds):
    """The update period and loss at which the prism stops holding: on real actuators with the
    autopilot (realistic_prism) next to the paper's law on ideal actuators at the same 1.5 m/s
    (the idealised copy), both sampled at 10 Hz where not swept."""
    out = {}
    for key, path in (("real", os.path.join(SCEN, "realistic_prism.yaml")),
                      ("idealised", idealised_prism(work))):
        entry = {}
        for name, arg in (("period_s", ["--period-s", "0.25:6:0.25"]),
                          ("loss", ["--loss", "0:0.95:0.05"])):
            d = os.path.join(work, f"frontier_{key}_{name}")
            entry[name] = curves(sweep(auvsim, path, d, arg, seeds))[name]
            if key == "real":
                os.replace(os.path.join(d, "sweep.csv"),
                           os.path.join(HERE, f"frontier_{name}.csv"))
        out[key] = entry
    results["frontier"] = out
    plot_frontier(out)


def control_vs_navigation(auvsim, work, results):
    """realistic_circle and _lawnmower on an ideal link (continuous exchange, as the Show of
    the prism): the pair error of the truth, of the vehicles' own estimates (what the control
    sees: control error) and the relative navigation error between a pair, each the worst max
    after the transient; once with every effect on, once without current and navigation error."""
    ideal = (("mode: sampled", "mode: continuous"), ("link_profile: nominal", "link_profile: ideal"))
    clean = ideal + (("model: dead_reckoning", "model: truth"),
                     ("velocity_mps: [0, 0.1, 0]", "velocity_mps: [0, 0, 0]"),
                     ("gm_sigma_mps: 0.03", "gm_sigma_mps: 0"))
    current_only = ideal + (("model: dead_reckoning", "model: truth"),)
    no_fixes = ideal + (("  fix_period_s: 100", "  #"), ("  fix_sigma_m: 1.0", "  #"),
                        ("  fix_blend_s: 100", "  #"))
    jumps = ideal + (("  fix_blend_s: 100", "  #"),)
    cases = (("every effect", "all", ideal), ("every effect, fixes as jumps", "jump", jumps),
             ("no current, exact navigation", "clean", clean),
             ("current, exact navigation", "current", current_only),
             ("every effect but the position fixes", "nofix", no_fixes))
    out = {}
    for m in ("circle", "lawnmower"):
        for label, tag, subs in cases:
            name = f"cvn_{m}_{tag}"
            path = variant(work, f"realistic_{m}", name, "", None, subs)
            d = os.path.join(work, name)
            run([auvsim, "sim", path, "--out", d, "-q"])
            with open(os.path.join(d, "summary.json"), encoding="utf-8") as f:
                s = json.load(f)
            traj = load_csv(os.path.join(d, "trajectory.csv"))
            t = traj["t"]
            after = t >= s["metrics_window"]["transient_s"]
            est = {k: traj[k] for k in traj}
            for v in s["vehicles"]:
                for c in "xyz":
                    est[f"{v['id']}.{c}"] = traj[f"{v['id']}.{c}e"]
            truth_pe = pair_errors(s, traj)
            est_pe = pair_errors(s, est)
            nav = {f: np.abs(truth_pe[f] - est_pe[f]) for f in truth_pe}
            out[f"{m}, {label}"] = {
                "truth_worst_max_m": float(max(np.nanmax(e[after]) for e in truth_pe.values())),
                "truth_worst_rms_m": float(max(np.sqrt(np.nanmean(e[after] ** 2))
                                               for e in truth_pe.values())),
                "control_worst_max_m": float(max(np.nanmax(e[after]) for e in est_pe.values())),
                "control_worst_rms_m": float(max(np.sqrt(np.nanmean(e[after] ** 2))
                                                 for e in est_pe.values())),
                "nav_effect_max_m": float(max(np.nanmax(e[after]) for e in nav.values())),
            }
    results["control_vs_navigation"] = out


def idealised_prism(work):
    return variant(work, "realistic_prism", "ideal_prism", "", None,
                   (("law: autopilot", "law: paper"), ("model: propeller_fins", "model: ideal")))


def plot_frontier(out):
    fig, ax = plt.subplots(1, 2, figsize=(13, 4.6))
    for k, name in enumerate(("period_s", "loss")):
        for j, key in enumerate(("real", "idealised")):
            c = out[key][name]
            for pol, style in (("hold", "-o"), ("predict", "--s")):
                y = [v if v is not None else np.nan for v in c[pol]["worst_max"]]
                label = ("autopilot, propeller and fins" if key == "real"
                         else "paper's law, ideal actuators") + f", {pol}"
                ax[k].semilogy(c["values"], y, style, color=f"C{j}", ms=4, label=label)
        ax[k].axhline(2.0, color="k", ls=":", lw=1)
        ax[k].set_xlabel({"period_s": "leader update period (s)", "loss": "loss probability"}[name])
        ax[k].set_ylabel("worst pair error max after the transient (m)")
        ax[k].grid(True, which="both", alpha=0.3)
    ax[0].legend(fontsize=8)
    fig.suptitle("realistic_prism at 1.5 m/s: where the formation stops holding (2 m)")
    fig.tight_layout()
    fig.savefig(os.path.join(HERE, "frontier_real_vs_idealised.png"), dpi=100)
    plt.close(fig)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--auvsim", default=os.path.join(ROOT, "build", "bin", "auvsim"))
    p.add_argument("--work", default=os.path.join(ROOT, "runs", "realism"))
    p.add_argument("--seeds", type=int, default=1)
    p.add_argument("--only", choices=("actuators", "missions", "effects", "frontier", "cvn"))
    a = p.parse_args()
    os.makedirs(a.work, exist_ok=True)
    path = os.path.join(HERE, "results.json")
    results = {}
    if os.path.exists(path):
        with open(path, encoding="utf-8") as f:
            results = json.load(f)
    if a.only in (None, "actuators"):
        actuators(a.auvsim, a.work, results)
    if a.only in (None, "missions"):
        missions(a.auvsim, a.work, results, a.seeds)
    if a.only in (None, "effects"):
        effects(a.auvsim, a.work, results, a.seeds)
    if a.only in (None, "cvn"):
        control_vs_navigation(a.auvsim, a.work, results)
    if a.only in (None, "frontier"):
        frontier(a.auvsim, a.work, results, max(a.seeds, 3))
    with open(path, "w", encoding="utf-8") as f:
        json.dump(results, f, indent=1)
    print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
