// The paper's controllers.
//
// TrackingController: the global leader's backstepping + sliding-mode tracker, eqs. (6)-(18),
// with the corrections of docs/paper.md: tau = B^T u (item 1), s_dot = h nu_dot - h nu_dot_d
// (item 2), P^-1 [x y z] = [x, z/delta, -y/delta] (item 4), and an exact nu_dot_d that closes
// the algebraic loop through M^-1 (item 6). A follower uses the same law, eq. (31), to track
// its virtual trajectory: the desired point is eta1v with derivatives v_v and v_v_dot.
//
// VirtualTrajectory: the follower's virtual trajectory, eqs. (19)-(22) and (32), whose only
// input is the leader's position. eta1v(0) is explicit (item 5).
//
// Both are pure: their only memory is the state the caller owns (and, for the
// backward-difference variant of nu_dot_d, the previous desired velocity, also caller-owned).
#pragma once

#include "common/base/types.hpp"
#include "common/model/scenario.hpp"
#include "common/model/trajectory.hpp"
#include "common/model/vehicle.hpp"

namespace auvsim {

/// B of eq. (14): u = [tauX, tauM, tauN] enters as tau = B^T u.
Mat36 InputMap();

/// Memory needed only by NuDotDMode::kBackwardDifference: the desired [u q r] at the last two
/// completed steps. A stage at time t in the current step differences against the older one,
/// so the difference spans at least one step. Updated once per step (not per stage).
struct DesiredRateMemory {
  Vec3 y_prev = Vec3::Zero();  // at t_prev (one step before the current step's start)
  double t_prev = 0.0;
  Vec3 y_last = Vec3::Zero();  // at t_last (the current step's start)
  double t_last = 0.0;
  int count = 0;  // completed updates; the difference is used from 2 on
  void Push(const Vec3& y, double t) {
    y_prev = y_last;
    t_prev = t_last;
    y_last = y;
    t_last = t;
    ++count;
  }
};

/// Everything the tracking law computes, for logging and tests.
struct TrackingOutput {
  Vec3 u = Vec3::Zero();      // [tauX, tauM, tauN], eq. (15)
  Vec6 tau = Vec6::Zero();    // B^T u
  Vec3 sigma = Vec3::Zero();  // eq. (6)
  Vec3 y_d = Vec3::Zero();    // desired [u q r], eq. (9)
  Vec3 s = Vec3::Zero();      // sliding surface, eq. (13)
  Vec6 N = Vec6::Zero();      // N(eta, nu), eq. (5), reused by the plant
};

class TrackingController {
 public:
  TrackingController(const VehicleModel& model, const TrackingGains& gains);

  /// The control law at state x (with R_NB = J1 precomputed), desired point `d`.
  [[nodiscard]] TrackingOutput Control(double t, const PlantState& x, const Mat3& R_NB,
                                       const TrajectoryPoint& d,
                                       const DesiredRateMemory& memory) const {
    TrackingOutput out;
    ControlInto(t, x, R_NB, d, memory, out);
    return out;
  }
  /// The same into `out` (every field written): the RK4 stage's path, no copy.
  void ControlInto(double t, const PlantState& x, const Mat3& R_NB, const TrajectoryPoint& d,
                   const DesiredRateMemory& memory, TrackingOutput& out) const;

  /// Desired [u q r] of eq. (9) at a state; for the backward-difference memory.
  [[nodiscard]] Vec3 DesiredRates(const PlantState& x, const Mat3& R_NB,
                                  const TrajectoryPoint& d) const;

  [[nodiscard]] const TrackingGains& gains() const { return gains_; }

 private:
  friend class FleetKernel;  // copies the constants below into its lanes (fleet_kernel.hpp)

  const VehicleModel* model_;
  TrackingGains gains_;
  Vec3 rho_;
  Mat3 P_, Pinv_;
  Mat36 E_;           // E nu = [0, v, w]
  Mat3 hBt_;          // h B^T (identity for the paper's h)
  Mat36 H_Minv_;      // (h + h B^T P^-1 E) M^-1
  Mat3 G_exact_inv_;  // ((h + h B^T P^-1 E) M^-1 B^T)^-1
  Mat36 A_;           // h M^-1
  Mat3 ABt_inv_;      // (A B^T)^-1, eq. (18) corrected
};

/// Follower virtual-trajectory state: eps of (20)-(21) and eta1v of (19), in NED.
struct VirtualTrajectoryState {
  Vec3 eps = Vec3::Zero();
  Vec3 p_NV = Vec3::Zero();
};

struct VirtualTrajectoryRates {
  Vec3 eps_dot = Vec3::Zero();  // eq. (21)
  Vec3 v_v = Vec3::Zero();      // eq. (22) = d/dt eta1v, eq. (19)
  Vec3 v_v_dot = Vec3::Zero();  // eq. (32)
};

/// Eqs. (19)-(22), (32): the virtual trajectory's derivatives given the leader position
/// p_NL_N and the desired offset d_N (eta1_fd = eta1_l + d, the paper's notation).
VirtualTrajectoryRates VirtualTrajectoryDot(const VirtualTrajectoryGains& k,
                                            const VirtualTrajectoryState& x, const Vec3& p_NL_N,
                                            const Vec3& d_N);

/// Closed-form steady state of (21)-(22) for a leader moving at constant velocity V
/// (docs/paper.md item 10): per axis 2 lambda tanh(eps/lambda) = V (lambda = mu) and the
/// virtual point lags the desired point by e_v = -(eps + alpha1(eps)/k). General lambda != mu
/// is solved by bisection. Returns e_v (NED, m); components are NaN where |V| cannot be
/// reached (|V| >= lambda + mu: the virtual trajectory falls behind without bound).
Vec3 SteadyVirtualLag(const VirtualTrajectoryGains& k, const Vec3& V);

}  // namespace auvsim
