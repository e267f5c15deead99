// A control law for a vehicle with a propeller and fins: a speed, heading and pitch autopilot
// under a pursuit guidance law, beside the paper's backstepping + sliding-mode tracker
// (controller.hpp). docs/realism/README.md "Control on real actuators" gives each decision
// with its source. In short:
//
//   guidance  v_ref = v_d + v_c e / sqrt(|e|^2 + (v_c T_c)^2)     e = p_d - p (NED): constant-
//                   + k_drift int e_horizontal dt
//             psi_d = atan2(v_ref_E, v_ref_N)                       bearing guidance towards the
//             theta_d = asin(-v_ref_D / U_d) + pitch_i               desired point, its velocity
//                                                                   fed forward (Breivik & Fossen
//                                                                   2009)
//             U_d = clamp(|v_ref|, u_min, (1 - margin) u_top), slowed while the heading is
//             far off (cos of the heading error)
//   surge     T = -Xuu U_d |U_d| + kp (U_d - u) + speed_i             (drag feed-forward + PI)
//   fins      delta_r = sgn(Nuudr) sat(kp_psi e_psi + kd_psi (r_ff - r) + heading_i)
//             delta_s = sgn(Muuds) sat(kp_theta (theta_d - theta) - kd_theta q)
//
// The fin loops act on the deflection, so the moment they ask is Nuudr u|u| delta_r (Muuds
// u|u| delta_s): the gain follows the fins' authority, which grows with u|u| (gain scheduling
// on the dynamic pressure), and the ask never exceeds what the fins give at the present speed.
// The thrust is clamped to the propeller's range. The integrators (speed, heading, depth) are
// advanced once per step by Update, with conditional integration as anti-windup: an
// integrator stops growing in the direction its actuator is saturated (Astrom & Murray 2008,
// sec. 10.4). The velocity fed forward may pass a first-order filter (velocity_filter_s): a
// follower's virtual trajectory (eqs. 19-22) runs at up to lambda + mu after each leader
// sample and stops until the next, which a propeller with a 0.5 s response cannot follow.
//
// Pure: the only memory is AutopilotMemory, which the caller owns and advances.
#pragma once

#include <string>
#include <vector>

#include "common/base/types.hpp"
#include "common/model/controller.hpp"
#include "common/model/trajectory.hpp"
#include "common/model/vehicle.hpp"
#include "common/model/vehicle_params.hpp"

namespace auvsim {

/// The autopilot's integrators, advanced once per completed step (not per stage).
struct AutopilotMemory {
  double speed_i = 0.0;         // N
  double heading_i = 0.0;       // rad of rudder
  double pitch_i = 0.0;         // rad of pitch command
  Vec3 drift_i = Vec3::Zero();  // m/s, NED horizontal: the guidance's estimate of -current
  // The desired velocity through a first-order filter (velocity_filter_s > 0): a follower's
  // virtual point moves in bursts after each sample of a sampled leader.
  Vec3 v_filtered = Vec3::Zero();
  bool filter_started = false;
};

/// What the autopilot computes at one state, for the integrators and for tests.
struct AutopilotOutput {
  Vec3 u = Vec3::Zero();  // [tauX, tauM, tauN] asked: within the actuators' reach
  double u_d = 0.0;       // commanded surge speed (m/s)
  double psi_d = 0.0;     // commanded heading (rad)
  double theta_d = 0.0;   // commanded pitch (rad)
  double speed_error = 0.0, heading_error = 0.0, depth_error = 0.0;  // m/s, rad, m (down +)
  double delta_r = 0.0, delta_s = 0.0;  // the fin angles the ask corresponds to (rad)
  Vec3 v_desired = Vec3::Zero();        // the desired point's velocity (the filter's input)
  Vec3 position_error = Vec3::Zero();   // p_d - p (NED, m)
  bool thrust_saturated_high = false, thrust_saturated_low = false;
  int rudder_saturated = 0;  // +1 / -1: at the + / - limit of its command, 0: within
};

/// Straight, level, steady flight at surge speed u: the pitch theta (w = u tan theta, so the
/// path is horizontal), the stern-plane angle delta_s and the thrust at which the vehicle
/// model's heave, pitch and surge balance (M nu_dot = tau - N = 0). The vehicle's net
/// buoyancy and its destabilising Munk moment make it need both an angle of attack and a
/// stern-plane angle, which grow as the speed falls.
struct LevelTrim {
  double u = 0.0;
  double theta = 0.0;
  double delta_s = 0.0;
  double thrust = 0.0;
  bool converged = false;
};

/// The trim at surge speed u, solved by Newton's method on the model's own N(eta, nu).
LevelTrim SolveLevelTrim(const VehicleModel& model, double u);

class Autopilot {
 public:
  /// Throws std::invalid_argument where the vehicle has no propeller and fins to steer with.
  Autopilot(const VehicleModel& model, const AutopilotGains& gains);

  /// The law at the measured state `x` (R_NB = J1 precomputed), desired point `d`.
  [[nodiscard]] AutopilotOutput Control(const PlantState& x, const Mat3& R_NB,
                                        const TrajectoryPoint& d,
                                        const AutopilotMemory& memory) const;

  /// One step of length dt of the integrators, with conditional integration.
  void Update(const AutopilotOutput& out, double dt, AutopilotMemory* memory) const;

  /// The same law in the tracker's output form (u, tau = B^T u, N for the plant).
  [[nodiscard]] TrackingOutput Track(const PlantState& x, const Mat3& R_NB,
                                     const TrajectoryPoint& d, const AutopilotMemory& memory) const;

  /// The trim at u (interpolated in a table solved at construction; clamped to its range).
  [[nodiscard]] LevelTrim TrimAt(double u) const;
  /// The slowest surge speed whose level trim needs at most the stern planes' limit (m/s): a
  /// mission slower than this cannot keep its depth.
  [[nodiscard]] double min_level_speed() const { return min_level_speed_; }

  /// Steady speed at full forward thrust against the axial drag: sqrt(T_max / -Xuu) (m/s).
  [[nodiscard]] double top_speed() const { return top_speed_; }
  /// The fastest commanded speed, (1 - speed_margin) top_speed (m/s).
  [[nodiscard]] double max_command_speed() const { return max_command_speed_; }
  [[nodiscard]] const AutopilotGains& gains() const { return gains_; }

 private:
  const VehicleModel* model_;
  AutopilotGains gains_;
  ActuatorParams act_;
  double thrust_min_ = 0.0, thrust_max_ = 0.0;
  double top_speed_ = 0.0, max_command_speed_ = 0.0;
  std::vector<LevelTrim> trims_;  // at kTrimStep intervals from kTrimLow
  double min_level_speed_ = 0.0;
};

/// Why a vehicle cannot fly the autopilot (empty: it can): no actuators block, no axial drag.
std::string AutopilotUnsupported(const VehicleParams& params);

/// The top speed the autopilot would compute for this vehicle (0 where unsupported).
double AutopilotTopSpeed(const VehicleParams& params);

}  // namespace auvsim
