#include "common/model/fleet_kernel.hpp"

#include <bit>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <utility>

#include "common/base/fast_math.hpp"

namespace auvsim {

namespace {

/// One double per lane. The operators are loops over the lanes, which the compiler turns into
/// vector instructions; each lane computes exactly what the scalar expression would.
struct alignas(64) Lanes {
  double v[kFleetLanes];
};

[[gnu::always_inline]] inline Lanes operator+(const Lanes& a, const Lanes& b) {
  Lanes r;
  for (int k = 0; k < kFleetLanes; ++k) r.v[k] = a.v[k] + b.v[k];
  return r;
}
[[gnu::always_inline]] inline Lanes operator-(const Lanes& a, const Lanes& b) {
  Lanes r;
  for (int k = 0; k < kFleetLanes; ++k) r.v[k] = a.v[k] - b.v[k];
  return r;
}
[[gnu::always_inline]] inline Lanes operator*(const Lanes& a, const Lanes& b) {
  Lanes r;
  for (int k = 0; k < kFleetLanes; ++k) r.v[k] = a.v[k] * b.v[k];
  return r;
}
[[gnu::always_inline]] inline Lanes operator/(const Lanes& a, const Lanes& b) {
  Lanes r;
  for (int k = 0; k < kFleetLanes; ++k) r.v[k] = a.v[k] / b.v[k];
  return r;
}
[[gnu::always_inline]] inline Lanes operator-(const Lanes& a) {
  Lanes r;
  for (int k = 0; k < kFleetLanes; ++k) r.v[k] = -a.v[k];
  return r;
}
[[gnu::always_inline]] inline Lanes operator*(double s, const Lanes& a) {
  Lanes r;
  for (int k = 0; k < kFleetLanes; ++k) r.v[k] = s * a.v[k];
  return r;
}
[[gnu::always_inline]] inline Lanes Broadcast(double s) {
  Lanes r;
  for (double& x : r.v) x = s;
  return r;
}
[[gnu::always_inline]] inline Lanes Abs(const Lanes& a) {
  Lanes r;
  for (int k = 0; k < kFleetLanes; ++k) r.v[k] = std::fabs(a.v[k]);
  return r;
}

/// FastTanh (common/base/fast_math.hpp) of three lane vectors: the same operations in each
/// lane, ExpForTanh's included (in vector instructions: it has no call or branch), and +-1
/// beyond the saturation bound as the scalar version's shortcut gives.
[[gnu::always_inline]] inline void Tanh3(const Lanes (&x)[3], Lanes (&out)[3]) {
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < kFleetLanes; ++k) {
      const double a = std::fabs(x[i].v[k]);
      const bool saturated = a > 20.0;
      const double e = ExpForTanh(saturated ? 0.0 : 2.0 * a);
      out[i].v[k] = std::copysign(saturated ? 1.0 : 1.0 - 2.0 / (e + 1.0), x[i].v[k]);
    }
  }
}

/// A lane mask: all bits set where true.
struct alignas(64) Mask {
  std::uint64_t v[kFleetLanes];
};

/// m ? a : b in each lane, by bits (so that it vectorises).
[[gnu::always_inline]] inline Lanes Select(const Mask& m, const Lanes& a, const Lanes& b) {
  Lanes r;
  for (int k = 0; k < kFleetLanes; ++k) {
    const std::uint64_t bits = (std::bit_cast<std::uint64_t>(a.v[k]) & m.v[k]) |
                               (std::bit_cast<std::uint64_t>(b.v[k]) & ~m.v[k]);
    r.v[k] = std::bit_cast<double>(bits);
  }
  return r;
}

/// Row i of the product of a 3-row (lane-wise) matrix of Cols columns and a vector, summed in
/// Eigen's order for a 3-row result: rows 0 and 1 left to right (the packet path), row 2 by halves
/// (the reduction path: a0 + (a1 + a2), and for six terms (a0 + (a1 + a2)) + (a3 + (a4 + a5))).
template <int Cols, typename Coef>
[[gnu::always_inline]] inline Lanes Row3(int i, Coef&& m, const Lanes* x) {
  if constexpr (Cols == 3) {
    if (i < 2) return (m(i, 0) * x[0] + m(i, 1) * x[1]) + m(i, 2) * x[2];
    return m(i, 0) * x[0] + (m(i, 1) * x[1] + m(i, 2) * x[2]);
  } else {
    static_assert(Cols == 6);
    if (i < 2) {
      return ((((m(i, 0) * x[0] + m(i, 1) * x[1]) + m(i, 2) * x[2]) + m(i, 3) * x[3]) +
              m(i, 4) * x[4]) +
             m(i, 5) * x[5];
    }
    return (m(i, 0) * x[0] + (m(i, 1) * x[1] + m(i, 2) * x[2])) +
           (m(i, 3) * x[3] + (m(i, 4) * x[4] + m(i, 5) * x[5]));
  }
}

/// A 6-row product by a 6-vector, every row left to right (Eigen's packet path for a Vec6).
[[gnu::always_inline]] inline void Mul66(const Lanes (&m)[6][6], const Lanes* x, Lanes* out) {
  for (int i = 0; i < 6; ++i) {
    out[i] =
        ((((m[i][0] * x[0] + m[i][1] * x[1]) + m[i][2] * x[2]) + m[i][3] * x[3]) + m[i][4] * x[4]) +
        m[i][5] * x[5];
  }
}

/// a x b as Eigen's cross writes it.
[[gnu::always_inline]] inline void Cross(const Lanes* a, const Lanes* b, Lanes* out) {
  out[0] = a[1] * b[2] - a[2] * b[1];
  out[1] = a[2] * b[0] - a[0] * b[2];
  out[2] = a[0] * b[1] - a[1] * b[0];
}

/// Every constant of the law and the model, one lane per vehicle (unused lanes repeat the
/// last vehicle, so they compute finite numbers nobody reads).
struct FleetLaneConstants {
  Lanes neg_k, xi, kappa, rho_x, P12, P21, Pinv12, Pinv21;
  Lanes h[3][6], hBt[3][3], H_Minv[3][6], G_inv[3][3];
  Lanes M[6][6], Minv[6][6];
  Lanes Xuu, Yvv, Yrr, Yuv, Yur, Zww, Zqq, Zuw, Zuq, Kpp, Mww, Mqq, Muw, Muq, Nvv, Nrr, Nuv, Nur;
  Lanes weight, buoyancy, r_g[3], r_b[3];
  Lanes lambda[3], mu[3], K[3], offset[3];
  bool lambda_is_mu = true;  // in every lane: the two tanh terms of (21)-(22) are one
};

/// The inputs of one evaluation: the state, the leader's position (followers) and the
/// desired point (the global leader: its trajectory at t).
struct LaneInputs {
  Lanes y[kAgentStateSize];
  Lanes p_leader[3];
  Lanes d_p[3], d_v[3], d_a[3];
  bool follower[kFleetLanes];  // a vehicle's lane with a leader (not a lane past the last)
  Mask follower_mask;          // follower as all-ones / all-zero bits
};

/// What a record takes from an evaluation besides the slope: the control u and the desired
/// point.
struct LaneOutputs {
  Lanes u[3];
  Lanes p_desired[3];
};

/// VehicleAgent::Evaluate on the paper's path, UnpackPlant, VirtualTrajectoryDot,
/// TrackingController::ControlInto (kExact) and VehicleModel::Rates, lane by lane, and into
/// `outputs` (when given) what a record takes. Built for the baseline x86-64, x86-64-v3
/// (AVX2) and x86-64-v4 (AVX-512), one chosen when the program loads.
[[gnu::target_clones("default", "arch=x86-64-v3", "arch=x86-64-v4")]] void EvaluateLanes(
    const FleetLaneConstants& c, const LaneInputs& in, const Lanes (&y)[kAgentStateSize],
    Lanes (&x_dot)[kAgentStateSize], LaneOutputs* outputs) {
  // UnpackPlant: the quaternion normalised as Eigen's Vector4d (x y z w) is: its squared norm
  // by packets, (x^2 + z^2) + (y^2 + w^2), then each coefficient over the root.
  const Lanes& qw0 = y[3];
  const Lanes& qx0 = y[4];
  const Lanes& qy0 = y[5];
  const Lanes& qz0 = y[6];
  const Lanes norm = [&] {
    Lanes sq = (qx0 * qx0 + qz0 * qz0) + (qy0 * qy0 + qw0 * qw0);
    Lanes r;
    for (int k = 0; k < kFleetLanes; ++k) r.v[k] = std::sqrt(sq.v[k]);
    return r;
  }();
  const Lanes qw = qw0 / norm, qx = qx0 / norm, qy = qy0 / norm, qz = qz0 / norm;
  const Lanes* p = y;       // p_N
  const Lanes* nu = y + 7;  // nu
  // Quaternion::toRotationMatrix.
  const Lanes tx = 2.0 * qx, ty = 2.0 * qy, tz = 2.0 * qz;
  const Lanes twx = tx * qw, twy = ty * qw, twz = tz * qw;
  const Lanes txx = tx * qx, txy = ty * qx, txz = tz * qx;
  const Lanes tyy = ty * qy, tyz = tz * qy, tzz = tz * qz;
  const Lanes one = Broadcast(1.0);
  Lanes R[3][3];
  R[0][0] = one - (tyy + tzz);
  R[0][1] = txy - twz;
  R[0][2] = txz + twy;
  R[1][0] = txy + twz;
  R[1][1] = one - (txx + tzz);
  R[1][2] = tyz - twx;
  R[2][0] = txz - twy;
  R[2][1] = tyz + twx;
  R[2][2] = one - (txx + tyy);
  const auto Rt = [&](int i, int j) -> const Lanes& { return R[j][i]; };
  const auto Rn = [&](int i, int j) -> const Lanes& { return R[i][j]; };

  // The desired point: the virtual trajectory (followers, VirtualTrajectoryDot) or the
  // trajectory (the global leader, given).
  const Lanes zero = Broadcast(0.0);
  Lanes d_p[3], d_v[3], d_a[3], eps_dot[3];
  {
    const Lanes* eps = y + 13;
    const Lanes* p_NV = y + 16;
    Lanes t1s[3], t2s[3];
    {
      const Lanes args[3] = {eps[0] / c.lambda[0], eps[1] / c.lambda[1], eps[2] / c.lambda[2]};
      Tanh3(args, t1s);
    }
    if (c.lambda_is_mu) {
      for (int i = 0; i < 3; ++i) t2s[i] = t1s[i];
    } else {
      const Lanes args[3] = {eps[0] / c.mu[0], eps[1] / c.mu[1], eps[2] / c.mu[2]};
      Tanh3(args, t2s);
    }
    for (int i = 0; i < 3; ++i) {
      const Lanes& t1 = t1s[i];
      const Lanes& t2 = t2s[i];
      const Lanes alpha1 = c.lambda[i] * t1;
      const Lanes alpha2 = c.mu[i] * t2;
      const Lanes e_v = p_NV[i] - (in.p_leader[i] + c.offset[i]);
      const Lanes r_e = e_v + eps[i];
      eps_dot[i] = -alpha1 - c.K[i] * r_e;
      const Lanes v_v = alpha1 + alpha2;
      const Lanes v_v_dot = ((one - t1 * t1) + (one - t2 * t2)) * eps_dot[i];
      d_p[i] = Select(in.follower_mask, p_NV[i], in.d_p[i]);
      d_v[i] = Select(in.follower_mask, v_v, in.d_v[i]);
      d_a[i] = Select(in.follower_mask, v_v_dot, in.d_a[i]);
      x_dot[13 + i] = Select(in.follower_mask, eps_dot[i], zero);
      x_dot[16 + i] = Select(in.follower_mask, v_v, zero);
    }
  }

  // TrackingController::ControlInto, nu_dot_d exact.
  const Lanes* w = nu + 3;
  const Lanes Enu[3] = {zero, nu[1], nu[2]};
  Lanes v_d_B[3], sigma[3], y_d[3], s[3], F[3];
  for (int i = 0; i < 3; ++i) v_d_B[i] = Row3<3>(i, Rt, d_v);
  {
    Lanes dp[3];
    for (int i = 0; i < 3; ++i) dp[i] = p[i] - d_p[i];
    sigma[0] = Row3<3>(0, Rt, dp) - c.rho_x;
    sigma[1] = Row3<3>(1, Rt, dp) - zero;
    sigma[2] = Row3<3>(2, Rt, dp) - zero;
  }
  {
    Lanes arg[3];
    for (int i = 0; i < 3; ++i) arg[i] = (c.neg_k * sigma[i] - Enu[i]) + v_d_B[i];
    y_d[0] = arg[0];
    y_d[1] = c.Pinv12 * arg[2];
    y_d[2] = c.Pinv21 * arg[1];
  }
  {
    Lanes nu_e[6] = {nu[0] - y_d[0], nu[1], nu[2], nu[3], nu[4] - y_d[1], nu[5] - y_d[2]};
    const auto h = [&](int i, int j) -> const Lanes& { return c.h[i][j]; };
    for (int i = 0; i < 3; ++i) s[i] = Row3<6>(i, h, nu_e);
  }
  {
    const Lanes args[3] = {s[0] / c.kappa, s[1] / c.kappa, s[2] / c.kappa};
    Tanh3(args, F);
    for (int i = 0; i < 3; ++i) F[i] = c.xi * F[i];
  }

  // VehicleModel::N = CoriolisForce + DampingForce + RestoringForce.
  Lanes N[6];
  {
    Lanes Mnu[6];
    Mul66(c.M, nu, Mnu);
    const Lanes* a = Mnu;
    const Lanes* b = Mnu + 3;
    Lanes cor[6], va[3], wb[3];
    Cross(w, a, cor);
    Cross(nu, a, va);
    Cross(w, b, wb);
    for (int i = 0; i < 3; ++i) cor[3 + i] = va[i] + wb[i];

    const Lanes &u = nu[0], &v = nu[1], &ww = nu[2], &pp = nu[3], &q = nu[4], &r = nu[5];
    const Lanes au = Abs(u), av = Abs(v), aw = Abs(ww), ap = Abs(pp), aq = Abs(q), ar = Abs(r);
    Lanes damp[6];
    damp[0] = -(c.Xuu * u * au);
    damp[1] = -(((c.Yvv * v * av + c.Yrr * r * ar) + c.Yuv * u * v) + c.Yur * u * r);
    damp[2] = -(((c.Zww * ww * aw + c.Zqq * q * aq) + c.Zuw * u * ww) + c.Zuq * u * q);
    damp[3] = -(c.Kpp * pp * ap);
    damp[4] = -(((c.Mww * ww * aw + c.Mqq * q * aq) + c.Muw * u * ww) + c.Muq * u * q);
    damp[5] = -(((c.Nvv * v * av + c.Nrr * r * ar) + c.Nuv * u * v) + c.Nur * u * r);

    const Lanes down[3] = {R[2][0], R[2][1], R[2][2]};
    Lanes f_g[3], f_b[3], g[6], gg[3], gb[3];
    for (int i = 0; i < 3; ++i) {
      f_g[i] = c.weight * down[i];
      f_b[i] = -(c.buoyancy * down[i]);
      g[i] = -(f_g[i] + f_b[i]);
    }
    Cross(c.r_g, f_g, gg);
    Cross(c.r_b, f_b, gb);
    for (int i = 0; i < 3; ++i) g[3 + i] = -(gg[i] + gb[i]);
    for (int i = 0; i < 6; ++i) N[i] = (cor[i] + damp[i]) + g[i];
  }

  Lanes u_out[3];
  {
    const Lanes uqr_P[3] = {nu[0], c.P12 * nu[5], c.P21 * nu[4]};  // MulP(P, [u q r])
    Lanes w_sigma[3], w_vdb[3], sigma_dot[3], c0[3], Pinv_c0[3], HN[3], hBt_c0[3], inner[3];
    Cross(w, sigma, w_sigma);
    Cross(w, v_d_B, w_vdb);
    for (int i = 0; i < 3; ++i) sigma_dot[i] = ((-w_sigma[i] + uqr_P[i]) + Enu[i]) - v_d_B[i];
    for (int i = 0; i < 3; ++i) {
      c0[i] = (c.neg_k * sigma_dot[i] - w_vdb[i]) + Row3<3>(i, Rt, d_a);
    }
    Pinv_c0[0] = c0[0];
    Pinv_c0[1] = c.Pinv12 * c0[2];
    Pinv_c0[2] = c.Pinv21 * c0[1];
    const auto H_Minv = [&](int i, int j) -> const Lanes& { return c.H_Minv[i][j]; };
    const auto hBt = [&](int i, int j) -> const Lanes& { return c.hBt[i][j]; };
    const auto G_inv = [&](int i, int j) -> const Lanes& { return c.G_inv[i][j]; };
    for (int i = 0; i < 3; ++i) HN[i] = Row3<6>(i, H_Minv, N);
    for (int i = 0; i < 3; ++i) hBt_c0[i] = Row3<3>(i, hBt, Pinv_c0);
    for (int i = 0; i < 3; ++i) inner[i] = (-F[i] + HN[i]) + hBt_c0[i];
    for (int i = 0; i < 3; ++i) u_out[i] = Row3<3>(i, G_inv, inner);
  }

  // VehicleModel::Rates with tau = B^T u.
  for (int i = 0; i < 3; ++i) x_dot[i] = Row3<3>(i, Rn, nu);
  x_dot[3] = -0.5 * ((qx * w[0] + qy * w[1]) + qz * w[2]);
  {
    const Lanes qv[3] = {qx, qy, qz};
    Lanes qxw[3];
    Cross(qv, w, qxw);
    for (int i = 0; i < 3; ++i) x_dot[4 + i] = 0.5 * (qw * w[i] + qxw[i]);
  }
  const Lanes tau_N[6] = {u_out[0] - N[0], zero - N[1],     zero - N[2],
                          zero - N[3],     u_out[1] - N[4], u_out[2] - N[5]};
  Mul66(c.Minv, tau_N, x_dot + 7);
  if (outputs != nullptr) {
    for (int i = 0; i < 3; ++i) {
      outputs->u[i] = u_out[i];
      outputs->p_desired[i] = d_p[i];
    }
  }
}

/// RK4's update of Rk4Advance in the lanes: next = x + h k_s (s < 3, h = dt/2, dt/2, dt), or
/// x advanced by dt/6 (k1 + 2 k2 + 2 k3 + k4) (s == 3), each sum in Eigen's order.
[[gnu::target_clones("default", "arch=x86-64-v3", "arch=x86-64-v4")]] void AdvanceLanes(
    int s, double dt, const Lanes (&k)[4][kAgentStateSize], Lanes (&x)[kAgentStateSize],
    Lanes (&next)[kAgentStateSize]) {
  if (s < 3) {
    const double h = s == 2 ? dt : 0.5 * dt;
    for (int j = 0; j < kAgentStateSize; ++j) next[j] = x[j] + h * k[s][j];
    return;
  }
  const double sixth = dt / 6.0;
  for (int j = 0; j < kAgentStateSize; ++j) {
    x[j] = x[j] + sixth * (((k[0][j] + 2.0 * k[1][j]) + 2.0 * k[2][j]) + k[3][j]);
  }
}

/// VehicleAgent::CommitStep on the paper's path in the lanes: the quaternion normalised as
/// Eigen normalises x.segment<4>(3) (its squared norm by packets, then each over the root).
[[gnu::target_clones("default", "arch=x86-64-v3", "arch=x86-64-v4")]] void NormalizeLanes(
    Lanes (&x)[kAgentStateSize]) {
  const Lanes sq = (x[3] * x[3] + x[5] * x[5]) + (x[4] * x[4] + x[6] * x[6]);
  Lanes norm;
  for (int k = 0; k < kFleetLanes; ++k) norm.v[k] = std::sqrt(sq.v[k]);
  for (int j = 3; j < 7; ++j) x[j] = x[j] / norm;
}

/// False when Divergence (agent.hpp) finds every one of the first n lanes' states fine: all
/// finite and a speed well below kDivergedSpeedMps (with a margin far above the rounding by
/// which this sum of squares may differ from Eigen's norm). True means: ask Divergence.
[[gnu::target_clones("default", "arch=x86-64-v3", "arch=x86-64-v4")]] bool MayHaveDiverged(
    const Lanes (&x)[kAgentStateSize], std::size_t n) {
  Lanes probe = Broadcast(0.0);
  for (int j = 0; j < kAgentStateSize; ++j) probe = probe + x[j] * Broadcast(0.0);
  const Lanes speed2 = (x[7] * x[7] + x[8] * x[8]) + x[9] * x[9];
  const double bound = 0.9999 * kDivergedSpeedMps * kDivergedSpeedMps;
  bool suspect = false;
  for (std::size_t k = 0; k < n; ++k) {
    suspect = suspect || std::isnan(probe.v[k]) || !(speed2.v[k] <= bound);
  }
  return suspect;
}

/// The states x[0..n) into the first n lanes, one vehicle per lane.
[[gnu::always_inline]] inline void GatherLanes(const AgentVector* const* x, std::size_t n,
                                               Lanes (&to)[kAgentStateSize]) {
  for (std::size_t i = 0; i < n; ++i) {
    const double* xi = x[i]->data();
#pragma GCC unroll 19
    for (int j = 0; j < kAgentStateSize; ++j) to[j].v[i] = xi[j];
  }
}

/// The first n lanes into the states x[0..n).
[[gnu::always_inline]] inline void ScatterLanes(const Lanes (&from)[kAgentStateSize], std::size_t n,
                                                AgentVector* const* x) {
  for (std::size_t i = 0; i < n; ++i) {
    double* xi = x[i]->data();
#pragma GCC unroll 19
    for (int j = 0; j < kAgentStateSize; ++j) xi[j] = from[j].v[i];
  }
}

}  // namespace

/// The kernel's lanes: its constants, the inputs of the next evaluation, and within a step the
/// step's start state and the slopes of its stages so far.
struct FleetLanes {
  FleetLaneConstants c;
  LaneInputs in;
  Lanes x[kAgentStateSize];
  Lanes k[4][kAgentStateSize];
};

bool FleetKernel::Supports(const VehicleAgent& agent) {
  return agent.autopilot() == nullptr && !agent.has_effects() &&
         agent.spec().tracking.nu_dot_d == NuDotDMode::kExact &&
         (!agent.is_global_leader() || agent.leader_trajectory() != nullptr);
}

FleetKernel::FleetKernel(std::vector<const VehicleAgent*> agents)
    : agents_(std::move(agents)), lanes_(std::make_unique<FleetLanes>()) {
  if (agents_.empty() || agents_.size() > static_cast<std::size_t>(kFleetLanes)) {
    throw std::invalid_argument("FleetKernel: 1 to 8 vehicles");
  }
  FleetLaneConstants& c = lanes_->c;
  LaneInputs& in = lanes_->in;
  for (int k = 0; k < kFleetLanes; ++k) {
    const VehicleAgent& a =
        *agents_[std::min<std::size_t>(static_cast<std::size_t>(k), agents_.size() - 1)];
    if (!Supports(a)) {
      throw std::invalid_argument("FleetKernel: vehicle " + std::to_string(a.id()) +
                                  " is not on the paper's path");
    }
    in.follower[k] = static_cast<std::size_t>(k) < agents_.size() && !a.is_global_leader();
    in.follower_mask.v[k] = in.follower[k] ? ~std::uint64_t{0} : 0;
    // Until loaded, every lane holds a resting vehicle (a unit quaternion): the lanes past
    // the last vehicle stay so and compute finite numbers nobody reads.
    for (int j = 0; j < kAgentStateSize; ++j) {
      in.y[j].v[k] = j == 3 ? 1.0 : 0.0;
      lanes_->x[j].v[k] = in.y[j].v[k];
    }
    for (int j = 0; j < 3; ++j) {
      in.p_leader[j].v[k] = in.d_p[j].v[k] = in.d_v[j].v[k] = in.d_a[j].v[k] = 0.0;
    }
    const TrackingController& ctl = a.controller();
    const TrackingGains& g = ctl.gains_;
    c.neg_k.v[k] = -g.k;
    c.xi.v[k] = g.xi;
    c.kappa.v[k] = g.kappa;
    c.rho_x.v[k] = ctl.rho_(0);
    c.P12.v[k] = ctl.P_(1, 2);
    c.P21.v[k] = ctl.P_(2, 1);
    c.Pinv12.v[k] = ctl.Pinv_(1, 2);
    c.Pinv21.v[k] = ctl.Pinv_(2, 1);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 6; ++j) {
        c.h[i][j].v[k] = g.h(i, j);
        c.H_Minv[i][j].v[k] = ctl.H_Minv_(i, j);
      }
      for (int j = 0; j < 3; ++j) {
        c.hBt[i][j].v[k] = ctl.hBt_(i, j);
        c.G_inv[i][j].v[k] = ctl.G_exact_inv_(i, j);
      }
    }
    const VehicleModel& m = a.model();
    for (int i = 0; i < 6; ++i) {
      for (int j = 0; j < 6; ++j) {
        c.M[i][j].v[k] = m.M()(i, j);
        c.Minv[i][j].v[k] = m.Minv()(i, j);
      }
    }
    const VehicleParams& vp = m.params();
    c.Xuu.v[k] = vp.Xuu;
    c.Yvv.v[k] = vp.Yvv;
    c.Yrr.v[k] = vp.Yrr;
    c.Yuv.v[k] = vp.Yuv;
    c.Yur.v[k] = vp.Yur;
    c.Zww.v[k] = vp.Zww;
    c.Zqq.v[k] = vp.Zqq;
    c.Zuw.v[k] = vp.Zuw;
    c.Zuq.v[k] = vp.Zuq;
    c.Kpp.v[k] = vp.Kpp;
    c.Mww.v[k] = vp.Mww;
    c.Mqq.v[k] = vp.Mqq;
    c.Muw.v[k] = vp.Muw;
    c.Muq.v[k] = vp.Muq;
    c.Nvv.v[k] = vp.Nvv;
    c.Nrr.v[k] = vp.Nrr;
    c.Nuv.v[k] = vp.Nuv;
    c.Nur.v[k] = vp.Nur;
    c.weight.v[k] = vp.weight_n;
    c.buoyancy.v[k] = vp.buoyancy_n;
    const VirtualTrajectoryGains& vg = a.spec().virtual_gains;
    for (int i = 0; i < 3; ++i) {
      c.r_g[i].v[k] = vp.r_g_m(i);
      c.r_b[i].v[k] = vp.r_b_m(i);
      c.lambda[i].v[k] = vg.lambda(i);
      c.mu[i].v[k] = vg.mu(i);
      c.K[i].v[k] = vg.K(i);
      c.offset[i].v[k] = a.spec().offset_m(i);
    }
    // VirtualTrajectoryDot computes the second tanh only when some mu differs from lambda.
    if (!(vg.mu.array() == vg.lambda.array()).all()) c.lambda_is_mu = false;
  }
}

FleetKernel::~FleetKernel() = default;
FleetKernel::FleetKernel(FleetKernel&&) noexcept = default;
FleetKernel& FleetKernel::operator=(FleetKernel&&) noexcept = default;

void FleetKernel::Load(double t, const AgentVector* const* y, const Vec3* p_leader) {
  LaneInputs& in = lanes_->in;
  GatherLanes(y, agents_.size(), in.y);
  for (std::size_t i = 0; i < agents_.size(); ++i) {
    if (in.follower[i]) {
      for (int j = 0; j < 3; ++j) in.p_leader[j].v[i] = p_leader[i](j);
    }
  }
  LoadDesired(t);
}

void FleetKernel::LoadDesired(double t) {
  LaneInputs& in = lanes_->in;
  for (std::size_t i = 0; i < agents_.size(); ++i) {
    if (in.follower[i]) continue;
    const TrajectoryPoint d = agents_[i]->leader_trajectory()->Eval(t);
    for (int j = 0; j < 3; ++j) {
      in.d_p[j].v[i] = d.p(j);
      in.d_v[j].v[i] = d.v(j);
      in.d_a[j].v[i] = d.a(j);
    }
  }
}

void FleetKernel::Slopes(double t, const AgentVector* const* y, const Vec3* p_leader,
                         AgentVector* const* slope) {
  Load(t, y, p_leader);
  Lanes(&k)[kAgentStateSize] = lanes_->k[0];
  EvaluateLanes(lanes_->c, lanes_->in, lanes_->in.y, k, nullptr);
  ScatterLanes(k, agents_.size(), slope);
}

void FleetKernel::Stage(int s, double t, double dt, const AgentVector* const* y,
                        const Vec3* p_leader, AgentVector* const* x, AgentVector* const* next) {
  Load(Rk4StageTime(s, t, dt), y, p_leader);
  FleetLanes& l = *lanes_;
  const std::size_t n = agents_.size();
  if (s == 0) GatherLanes(x, n, l.x);
  EvaluateLanes(l.c, l.in, l.in.y, l.k[s], nullptr);
  Lanes next_lanes[kAgentStateSize];
  AdvanceLanes(s, dt, l.k, l.x, next_lanes);
  ScatterLanes(s < 3 ? next_lanes : l.x, n, s < 3 ? next : x);
}

void FleetKernel::Outputs(double t, const AgentVector* const* y, const Vec3* p_leader, Vec3* u,
                          Vec3* p_desired) {
  Load(t, y, p_leader);
  Lanes x_dot[kAgentStateSize];
  LaneOutputs out;
  EvaluateLanes(lanes_->c, lanes_->in, lanes_->in.y, x_dot, &out);
  for (std::size_t i = 0; i < agents_.size(); ++i) {
    for (int j = 0; j < 3; ++j) {
      u[i](j) = out.u[j].v[i];
      p_desired[i](j) = out.p_desired[j].v[i];
    }
  }
}

bool FleetKernel::Step(double t, double dt, AgentVector* const* x, const int* leader_lane) {
  FleetLanes& l = *lanes_;
  LaneInputs& in = l.in;
  const std::size_t n = agents_.size();
  GatherLanes(x, n, l.x);
  Lanes next[kAgentStateSize];
  for (int s = 0; s < 4; ++s) {
    const Lanes(&y)[kAgentStateSize] = s == 0 ? l.x : next;
    // The continuous exchange: each follower sees its leader's stage position.
    for (std::size_t i = 0; i < n; ++i) {
      if (!in.follower[i]) continue;
      const auto lead = static_cast<std::size_t>(leader_lane[i]);
      for (int j = 0; j < 3; ++j) in.p_leader[j].v[i] = y[j].v[lead];
    }
    LoadDesired(Rk4StageTime(s, t, dt));
    EvaluateLanes(l.c, in, y, l.k[s], nullptr);
    AdvanceLanes(s, dt, l.k, l.x, next);
  }
  NormalizeLanes(l.x);
  ScatterLanes(l.x, n, x);
  return MayHaveDiverged(l.x, n);
}

}  // namespace auvsim
