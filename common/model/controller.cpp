#include "common/model/controller.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "common/base/fast_math.hpp"

namespace auvsim {

Mat36 InputMap() {
  Mat36 B = Mat36::Zero();  // eq. (14)
  B(0, 0) = 1.0;
  B(1, 4) = 1.0;
  B(2, 5) = 1.0;
  return B;
}

TrackingController::TrackingController(const VehicleModel& model, const TrackingGains& gains)
    : model_(&model), gains_(gains) {
  const double delta = gains.rho_x_m;
  if (!(std::abs(delta) > 0.0)) throw std::invalid_argument("rho_x_m must be non-zero");
  rho_ = Vec3(delta, 0.0, 0.0);                            // eq. (6)
  P_ << 1.0, 0.0, 0.0, 0.0, 0.0, -delta, 0.0, delta, 0.0;  // eq. (10)
  // P^-1 [x, y, z] = [x, z/delta, -y/delta] (docs/paper.md item 4).
  Pinv_ << 1.0, 0.0, 0.0, 0.0, 0.0, 1.0 / delta, 0.0, -1.0 / delta, 0.0;
  E_.setZero();
  E_(1, 1) = 1.0;
  E_(2, 2) = 1.0;

  const Mat36 B = InputMap();
  const Mat36& h = gains.h;
  const Mat6& Minv = model.Minv();
  hBt_ = h * B.transpose();

  // Exact nu_dot_d (docs/paper.md item 6). With y = [u q r]_d from eq. (9),
  // y_dot = P^-1 (c0 - E nu_dot), so s_dot = h nu_dot - h B^T y_dot = H nu_dot - h B^T P^-1 c0
  // with H = h + h B^T P^-1 E. Setting s_dot = -F with nu_dot = M^-1 (B^T u - N) gives
  // (H M^-1 B^T) u = -F + H M^-1 N + h B^T P^-1 c0: a constant 3x3 matrix, inverted once.
  const Mat36 H = h + hBt_ * Pinv_ * E_;
  H_Minv_ = H * Minv;
  const Mat3 G = H_Minv_ * B.transpose();
  // The paper's (18) with the corrected dimensions: u = (A B^T)^-1 (-F + A N + h nu_dot_d).
  A_ = h * Minv;
  const Mat3 ABt = A_ * B.transpose();

  const auto invert = [](const Mat3& m, const char* what) {
    Eigen::FullPivLU<Mat3> lu(m);
    if (!lu.isInvertible()) {
      throw std::invalid_argument(std::string(what) +
                                  " is singular: the controller's h does not act on [u q r]");
    }
    return Mat3(lu.inverse());
  };
  G_exact_inv_ = invert(G, "(h + h B^T P^-1 E) M^-1 B^T");
  ABt_inv_ = invert(ABt, "h M^-1 B^T");
}

namespace {

// P, P^-1 and E have a fixed pattern (the constructor sets them): their products written out.
// Each keeps the one multiplication by a non-zero entry that the dense product makes, so the
// results are the same doubles (the dense product only adds exact zeros to it).

/// P [u q r] = [u, -delta r, delta q], eq. (10).
Vec3 MulP(const Mat3& P, const Vec3& v) { return {v(0), P(1, 2) * v(2), P(2, 1) * v(1)}; }

/// P^-1 [x y z] = [x, z / delta, -y / delta] (docs/paper.md item 4), with P^-1's entries.
Vec3 MulPinv(const Mat3& Pinv, const Vec3& v) {
  return {v(0), Pinv(1, 2) * v(2), Pinv(2, 1) * v(1)};
}

/// E nu = [0, v, w].
Vec3 MulE(const Vec6& nu) { return {0.0, nu(1), nu(2)}; }

}  // namespace

Vec3 TrackingController::DesiredRates(const PlantState& x, const Mat3& R_NB,
                                      const TrajectoryPoint& d) const {
  const Vec3 sigma = R_NB.transpose() * (x.p_N - d.p) - rho_;  // eqs. (6)-(7), J1^-1 = J1^T
  return MulPinv(Pinv_, -gains_.k * sigma - MulE(x.nu) + R_NB.transpose() * d.v);  // eq. (9)
}

void TrackingController::ControlInto(double t, const PlantState& x, const Mat3& R_NB,
                                     const TrajectoryPoint& d, const DesiredRateMemory& memory,
                                     TrackingOutput& out) const {
  const Mat3 Rt = R_NB.transpose();
  const Vec3 w = x.nu.tail<3>();
  const Vec3 uqr(x.nu(0), x.nu(4), x.nu(5));
  const Vec3 Enu = MulE(x.nu);
  const Vec3 v_d_B = Rt * d.v;  // J1^T eta1d_dot

  out.sigma = Rt * (x.p_N - d.p) - rho_;                          // eqs. (6)-(7)
  out.y_d = MulPinv(Pinv_, -gains_.k * out.sigma - Enu + v_d_B);  // eq. (9)
  Vec6 nu_e = x.nu;  // nu - nu_d, nu_d = B^T y_d = [u_d 0 0 0 q_d r_d], eq. (12)
  nu_e(0) -= out.y_d(0);
  nu_e(4) -= out.y_d(1);
  nu_e(5) -= out.y_d(2);
  out.s = gains_.h * nu_e;                                          // eq. (13)
  const Vec3 F = gains_.xi * FastTanh(Vec3(out.s / gains_.kappa));  // eq. (17)
  out.N = model_->N(R_NB, x.nu);                                    // eq. (5)

  switch (gains_.nu_dot_d) {
    case NuDotDMode::kExact: {
      // sigma_dot of eq. (8), final form (docs/paper.md item 3).
      const Vec3 sigma_dot = -w.cross(out.sigma) + MulP(P_, uqr) + Enu - v_d_B;
      // d/dt (J1^T eta1d_dot) = -w x (J1^T eta1d_dot) + J1^T eta1d_ddot (Property 1).
      const Vec3 c0 = -gains_.k * sigma_dot - w.cross(v_d_B) + Rt * d.a;
      out.u = G_exact_inv_ * (-F + H_Minv_ * out.N + hBt_ * MulPinv(Pinv_, c0));
      break;
    }
    case NuDotDMode::kBackwardDifference: {
      Vec3 y_dot = Vec3::Zero();
      const double dt = t - memory.t_prev;
      if (memory.count >= 2 && dt > 0.0) y_dot = (out.y_d - memory.y_prev) / dt;
      out.u = ABt_inv_ * (-F + A_ * out.N + hBt_ * y_dot);  // eq. (18), corrected
      break;
    }
    case NuDotDMode::kZero:
      out.u = ABt_inv_ * (-F + A_ * out.N);
      break;
  }
  out.tau.setZero();  // tau = B^T u (docs/paper.md item 1)
  out.tau(0) = out.u(0);
  out.tau(4) = out.u(1);
  out.tau(5) = out.u(2);
}

VirtualTrajectoryRates VirtualTrajectoryDot(const VirtualTrajectoryGains& k,
                                            const VirtualTrajectoryState& x, const Vec3& p_NL_N,
                                            const Vec3& d_N) {
  VirtualTrajectoryRates r;
  const Eigen::Array3d t1 = FastTanh(Vec3(x.eps.cwiseQuotient(k.lambda))).array();
  // lambda = mu (the paper's choice) makes both tanh terms the same: compute them once.
  const Eigen::Array3d t2 = (k.mu.array() == k.lambda.array()).all()
                                ? t1
                                : FastTanh(Vec3(x.eps.cwiseQuotient(k.mu))).array();
  const Eigen::Array3d alpha1 = k.lambda.array() * t1;         // alpha_1(eps), eq. (21)
  const Eigen::Array3d alpha2 = k.mu.array() * t2;             // alpha_2(eps), eq. (22)
  const Vec3 e_v = x.p_NV - (p_NL_N + d_N);                    // e_v = eta1v - eta1fd
  const Vec3 r_e = e_v + x.eps;                                // eq. (20)
  r.eps_dot = (-alpha1 - k.K.array() * r_e.array()).matrix();  // eq. (21)
  r.v_v = (alpha1 + alpha2).matrix();                          // eq. (22)
  r.v_v_dot = ((1.0 - t1.square()) + (1.0 - t2.square())).matrix().cwiseProduct(r.eps_dot);  // (32)
  return r;
}

Vec3 SteadyVirtualLag(const VirtualTrajectoryGains& k, const Vec3& V) {
  Vec3 lag;
  for (int i = 0; i < 3; ++i) {
    const double lam = k.lambda(i), mu = k.mu(i), target = V(i);
    if (std::abs(target) >= lam + mu) {
      lag(i) = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    // Solve lam tanh(e/lam) + mu tanh(e/mu) = V for e (monotone in e) by bisection.
    const auto f = [&](double e) { return lam * std::tanh(e / lam) + mu * std::tanh(e / mu); };
    double lo = -1.0, hi = 1.0;
    while (f(lo) > target) lo *= 2.0;
    while (f(hi) < target) hi *= 2.0;
    for (int it = 0; it < 200; ++it) {
      const double mid = 0.5 * (lo + hi);
      (f(mid) < target ? lo : hi) = mid;
    }
    const double eps = 0.5 * (lo + hi);
    const double alpha1 = lam * std::tanh(eps / lam);
    lag(i) = -(eps + alpha1 / k.K(i));  // e_v = -(eps + alpha1(eps)/k), docs/paper.md item 10
  }
  return lag;
}

}  // namespace auvsim
