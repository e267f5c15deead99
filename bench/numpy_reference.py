#!/usr/bin/env python3
"""An independent numpy implementation of the paper scenario's equations, the reference that
`deploy/bench.sh sim` times `auvsim sim` against, and a check of auvsim's trajectory.

What it implements (Bian & Xiang 2019 with the corrections of docs/paper.md), written from the
equations, not from the C++: the 6-DOF model M nu_dot = tau - C(nu) nu - D(nu) nu - g(eta)
with M = M_RB + M_A (Prestero's REMUS coefficients, the scenario's vehicle file), attitude as
a unit quaternion; the global leader's tracking law (6)-(18) with the exact nu_dot_d; each
follower's virtual trajectory (19)-(22), (32) tracked by the same law (31); continuous
communication (a follower sees its leader's position at every RK4 stage); classical RK4 over
all vehicles at once, the quaternion normalised after each step. Only what the paper scenario
uses: a line trajectory, `communication.mode: continuous`, `nu_dot_d: exact`, ideal actuators,
no current, no navigation error.

Usage:
  numpy_reference.py SCENARIO.yaml [--out CSV] [--compare TRAJECTORY_CSV] [--tolerance M]
--out writes t and each vehicle's x y z at the record rate; --compare checks every recorded
position of auvsim's trajectory.csv against this run (exit 1 beyond --tolerance, default
1e-6 m) and prints the largest difference.
"""
import argparse
import csv
import math
import os
import sys
import time

import numpy as np
import yaml


def load_scenario(path):
    with open(path, encoding="utf-8") as f:
        sc = yaml.safe_load(f)
    vpath = os.path.join(os.path.dirname(os.path.abspath(path)), sc["vehicle_file"])
    with open(vpath, encoding="utf-8") as f:
        veh = yaml.safe_load(f)
    if sc["leader_trajectory"]["type"] != "line":
        sys.exit("numpy_reference: only a line trajectory is implemented")
    if sc["communication"]["mode"] != "continuous":
        sys.exit("numpy_reference: only continuous communication is implemented")
    if sc["controller"].get("nu_dot_d", "exact") != "exact":
        sys.exit("numpy_reference: only nu_dot_d: exact is implemented")
    return sc, veh


def skew(a):
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


class Model:
    """The REMUS model's constant matrices and the controller's constant matrices."""

    def __init__(self, veh, ctl):
        m = veh["weight_n"] / veh["gravity_mps2"]
        rg = np.array(veh["r_g_m"], dtype=float)
        self.rg, self.rb = rg, np.array(veh["r_b_m"], dtype=float)
        self.W, self.B = veh["weight_n"], veh["buoyancy_n"]
        mrb = np.zeros((6, 6))
        mrb[:3, :3] = m * np.eye(3)
        mrb[:3, 3:] = -m * skew(rg)
        mrb[3:, :3] = m * skew(rg)
        mrb[3:, 3:] = np.diag(veh["inertia_kgm2"])
        a = veh["added_mass"]
        ma = np.zeros((6, 6))
        for (i, j), name in {(0, 0): "Xudot", (1, 1): "Yvdot", (1, 5): "Yrdot",
                             (2, 2): "Zwdot", (2, 4): "Zqdot", (3, 3): "Kpdot",
                             (4, 2): "Mwdot", (4, 4): "Mqdot", (5, 1): "Nvdot",
                             (5, 5): "Nrdot"}.items():
            ma[i, j] = -a[name]
        self.M = mrb + ma
        self.Minv = np.linalg.inv(self.M)
        self.drag, self.lift = veh["drag"], veh["lift"]
        # Controller: sigma = J1^T (eta1 - eta1d) - rho, rho = [delta 0 0].
        delta = float(ctl["rho_x_m"])
        self.rho = np.array([delta, 0.0, 0.0])
        self.P = np.array([[1.0, 0, 0], [0, 0, -delta], [0, delta, 0]])
        self.Pinv = np.linalg.inv(self.P)
        self.E = np.zeros((3, 6))
        self.E[1, 1] = self.E[2, 2] = 1.0
        Bm = np.zeros((3, 6))
        Bm[0, 0] = Bm[1, 4] = Bm[2, 5] = 1.0
        self.Bm = Bm
        self.h = np.array(ctl["h"], dtype=float)
        self.k, self.xi, self.kappa = float(ctl["k"]), float(ctl["xi"]), float(ctl["kappa"])
        self.lam = np.array(ctl["lambda"], dtype=float)
        self.mu = np.array(ctl["mu"], dtype=float)
        self.K = np.array(ctl["K"], dtype=float)
        # s_dot = h nu_dot - h B^T y_dot, y_dot = P^-1 (c0 - E nu_dot), nu_dot = M^-1 (B^T u - N):
        # u = G^-1 (-F + H M^-1 N + h B^T P^-1 c0), H = h + h B^T P^-1 E, G = H M^-1 B^T.
        hbt = self.h @ Bm.T
        H = self.h + hbt @ self.Pinv @ self.E
        self.HMinv = H @ self.Minv
        self.Ginv = np.linalg.inv(self.HMinv @ Bm.T)
        self.hbtPinv = hbt @ self.Pinv

    def N(self, R, nu):
        """C(nu) nu + D(nu) nu + g(eta) for every vehicle (rows), R: (n, 3, 3) body -> NED."""
        Mnu = nu @ self.M.T
        a, b = Mnu[:, :3], Mnu[:, 3:]
        v, w = nu[:, :3], nu[:, 3:]
        cor = np.concatenate([np.cross(w, a), np.cross(v, a) + np.cross(w, b)], axis=1)
        d, l = self.drag, self.lift
        u, vv, ww, p, q, r = nu.T
        hyd = np.stack([
            d["Xuu"] * u * np.abs(u),
            d["Yvv"] * vv * np.abs(vv) + d["Yrr"] * r * np.abs(r) + l["Yuv"] * u * vv
            + l["Yur"] * u * r,
            d["Zww"] * ww * np.abs(ww) + d["Zqq"] * q * np.abs(q) + l["Zuw"] * u * ww
            + l["Zuq"] * u * q,
            d["Kpp"] * p * np.abs(p),
            d["Mww"] * ww * np.abs(ww) + d["Mqq"] * q * np.abs(q) + l["Muw"] * u * ww
            + l["Muq"] * u * q,
            d["Nvv"] * vv * np.abs(vv) + d["Nrr"] * r * np.abs(r) + l["Nuv"] * u * vv
            + l["Nur"] * u * r], axis=1)
        down = R[:, 2, :]  # R^T e_z: the NED down axis in body
        f_g = self.W * down
        f_b = -self.B * down
        g = np.concatenate([-(f_g + f_b), -(np.cross(self.rg, f_g) + np.cross(self.rb, f_b))],
                           axis=1)
        return cor - hyd + g


def rotation(q):
    """(n, 3, 3) body -> NED from unit quaternions (w, x, y, z) in rows."""
    w, x, y, z = q.T
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], axis=1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], axis=1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], axis=1)],
        axis=1)


class Formation:
    def __init__(self, sc, model):
        self.m = model
        vs = sc["vehicles"]
        ids = [v["id"] for v in vs]
        self.ids = ids
        self.n = len(vs)
        self.leader = np.array([ids.index(v["leader"]) if "leader" in v else -1 for v in vs])
        self.follower = self.leader >= 0
        self.offset = np.array([v.get("offset_m", [0, 0, 0]) for v in vs], dtype=float)
        lt = sc["leader_trajectory"]
        self.origin = np.array(lt["origin_m"], dtype=float)
        self.velocity = np.array(lt["velocity_mps"], dtype=float)
        x = np.zeros((self.n, 19))
        for i, v in enumerate(vs):
            init = v.get("initial", {})
            if any(init.get("euler_deg", [0, 0, 0])):
                sys.exit("numpy_reference: only zero initial attitudes are implemented")
            x[i, 0:3] = init.get("position_m", [0, 0, 0])
            x[i, 3] = 1.0
            x[i, 7:13] = init.get("nu", [0] * 6)
            if self.follower[i] and v.get("virtual_init", "follower_position") == "follower_position":
                x[i, 16:19] = x[i, 0:3]
        self.x = x

    def evaluate(self, t, x):
        """State derivative of every vehicle and its commanded [tauX tauM tauN]."""
        m = self.m
        q = x[:, 3:7] / np.linalg.norm(x[:, 3:7], axis=1, keepdims=True)
        R = rotation(q)
        Rt = np.transpose(R, (0, 2, 1))
        p, nu = x[:, 0:3], x[:, 7:13]
        xdot = np.zeros_like(x)
        # Desired point: the leader's line, eq. (36); a follower's virtual trajectory (19)-(22).
        pd = np.empty((self.n, 3))
        vd = np.empty((self.n, 3))
        ad = np.zeros((self.n, 3))
        pd[:] = self.origin + self.velocity * t
        vd[:] = self.velocity
        f = self.follower
        eps, pv = x[f, 13:16], x[f, 16:19]
        t1 = np.tanh(eps / m.lam)
        t2 = np.tanh(eps / m.mu)
        a1, a2 = m.lam * t1, m.mu * t2
        e_v = pv - (p[self.leader[f]] + self.offset[f])
        eps_dot = -a1 - m.K * (e_v + eps)
        pd[f], vd[f] = pv, a1 + a2
        ad[f] = ((1 - t1 ** 2) + (1 - t2 ** 2)) * eps_dot
        xdot[f, 13:16] = eps_dot
        xdot[f, 16:19] = a1 + a2
        # Tracking law, eqs. (6)-(18), exact nu_dot_d.
        w = nu[:, 3:]
        uqr = nu[:, [0, 4, 5]]
        Enu = nu @ m.E.T
        vdb = np.einsum("nij,nj->ni", Rt, vd)
        sigma = np.einsum("nij,nj->ni", Rt, p - pd) - m.rho
        y_d = (-m.k * sigma - Enu + vdb) @ m.Pinv.T
        nu_e = nu - y_d @ m.Bm
        s = nu_e @ m.h.T
        F = m.xi * np.tanh(s / m.kappa)
        N = m.N(R, nu)
        sigma_dot = -np.cross(w, sigma) + uqr @ m.P.T + Enu - vdb
        c0 = -m.k * sigma_dot - np.cross(w, vdb) + np.einsum("nij,nj->ni", Rt, ad)
        u = (-F + N @ m.HMinv.T + c0 @ m.hbtPinv.T) @ m.Ginv.T
        tau = u @ m.Bm
        # Plant, eqs. (1), (5) and the quaternion kinematics.
        xdot[:, 0:3] = np.einsum("nij,nj->ni", R, nu[:, :3])
        qw, qv = q[:, 0], q[:, 1:]
        xdot[:, 3] = -0.5 * np.sum(qv * w, axis=1)
        xdot[:, 4:7] = 0.5 * (qw[:, None] * w + np.cross(qv, w))
        xdot[:, 7:13] = (tau - N) @ m.Minv.T
        return xdot, u

    def step(self, t, dt):
        x = self.x
        k1, _ = self.evaluate(t, x)
        k2, _ = self.evaluate(t + 0.5 * dt, x + 0.5 * dt * k1)
        k3, _ = self.evaluate(t + 0.5 * dt, x + 0.5 * dt * k2)
        k4, _ = self.evaluate(t + dt, x + dt * k3)
        x = x + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        x[:, 3:7] /= np.linalg.norm(x[:, 3:7], axis=1, keepdims=True)
        self.x = x


def run(sc, veh):
    model = Model(veh, sc["controller"])
    fm = Formation(sc, model)
    dt = sc["step_ms"] / 1000.0 if "step_ms" in sc else float(sc["step_s"])
    steps = round(float(sc["duration_s"]) / dt)
    every = max(1, round(1.0 / (float(sc.get("record_hz", 10)) * dt)))
    times, rows = [], []
    for k in range(steps + 1):
        if k % every == 0:
            times.append(k * dt)
            rows.append(fm.x[:, 0:3].copy())
        if k < steps:
            fm.step(k * dt, dt)
    return fm.ids, np.array(times), np.array(rows)


def compare(path, ids, times, rows, tolerance):
    with open(path, newline="", encoding="utf-8") as f:
        reader = csv.reader(f)
        header = next(reader)
        data = [r for r in reader if r]
    col = {name: i for i, name in enumerate(header)}
    if len(data) != len(times):
        print("numpy_reference: %s has %d rows, the reference %d" % (path, len(data), len(times)))
        return 1
    worst, where = 0.0, None
    for k, r in enumerate(data):
        if abs(float(r[col["t"]]) - times[k]) > 1e-9:
            print("numpy_reference: row %d: t = %s, the reference %.17g" % (k, r[0], times[k]))
            return 1
        for i, vid in enumerate(ids):
            for j, axis in enumerate("xyz"):
                d = abs(float(r[col["%d.%s" % (vid, axis)]]) - rows[k, i, j])
                if not d <= worst:
                    worst, where = d, (times[k], vid, axis)
    ok = worst <= tolerance
    print("numpy_reference: largest position difference %.3g m (t = %.1f s, vehicle %d, %s); "
          "tolerance %.3g m: %s" % (worst, where[0], where[1], where[2], tolerance,
                                    "ok" if ok else "FAILED"))
    return 0 if ok else 1


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario")
    ap.add_argument("--out", help="write t and each vehicle's x y z (CSV)")
    ap.add_argument("--compare", help="auvsim's trajectory.csv to check")
    ap.add_argument("--tolerance", type=float, default=1e-6, help="metres (default 1e-6)")
    a = ap.parse_args()
    sc, veh = load_scenario(a.scenario)
    t0 = time.perf_counter()
    ids, times, rows = run(sc, veh)
    elapsed = time.perf_counter() - t0
    print("numpy_reference: %s, %d vehicles, %.1f s simulated in %.2f s" % (
        sc["name"], len(ids), times[-1], elapsed))
    if a.out:
        with open(a.out, "w", newline="", encoding="utf-8") as f:
            w = csv.writer(f)
            w.writerow(["t"] + ["%d.%s" % (i, c) for i in ids for c in "xyz"])
            for k, t in enumerate(times):
                w.writerow([repr(t)] + [repr(float(v)) for v in rows[k].ravel()])
    return compare(a.compare, ids, times, rows, a.tolerance) if a.compare else 0


if __name__ == "__main__":
    sys.exit(main())
