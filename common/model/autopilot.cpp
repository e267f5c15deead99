// The speed, heading and pitch autopilot (see autopilot.hpp).
#include "common/model/autopilot.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "common/model/actuators.hpp"

namespace auvsim {
namespace {

double Clamp(double v, double lo, double hi) { return std::min(std::max(v, lo), hi); }

/// An angle in (-pi, pi].
double WrapAngle(double a) {
  a = std::remainder(a, 2.0 * std::numbers::pi);
  return a <= -std::numbers::pi ? a + 2.0 * std::numbers::pi : a;
}

double Sign(double v) { return v < 0.0 ? -1.0 : 1.0; }

/// The approach velocity of constant-bearing guidance (Breivik & Fossen 2009):
/// v_max e / sqrt(|e|^2 + D^2) with D = v_max T_c, so e / T_c near the point and v_max far away.
Vec3 Correction(const Vec3& e, double closing_time_s, double v_max) {
  const double D = v_max * closing_time_s;
  return e * (v_max / std::sqrt(e.squaredNorm() + D * D));
}

/// Turn rate of a desired horizontal velocity v with acceleration a (rad/s): d/dt atan2(vy, vx).
double TurnRate(const Vec3& v, const Vec3& a) {
  const double v2 = v.x() * v.x() + v.y() * v.y();
  return v2 > 1e-6 ? (v.x() * a.y() - v.y() * a.x()) / v2 : 0.0;
}

constexpr double kDepthIntegrationZone = 1.0;  // m: the depth integrator's band
constexpr double kTrimLow = 0.2;               // m/s: the table's first speed
constexpr double kTrimStep = 0.05;             // m/s

/// Heave and pitch residuals [Z, M] of level flight at (u, theta) with the stern planes at
/// delta: N(eta, nu) minus what the planes give (zero at the trim), and the surge N_X.
Eigen::Vector3d TrimResidual(const VehicleModel& model, double u, double theta, double delta) {
  const Mat3 R = RotationFromEuler(Vec3(0.0, theta, 0.0));
  Vec6 nu = Vec6::Zero();
  nu(0) = u;
  nu(2) = u * std::tan(theta);
  const Vec6 N = model.N(R, nu);
  const FinParams& f = model.params().actuators.fins;
  const double uu = u * std::abs(u);
  return {N(2) - f.Zuuds * uu * delta, N(4) - f.Muuds * uu * delta, N(0)};
}

}  // namespace

LevelTrim SolveLevelTrim(const VehicleModel& model, double u) {
  LevelTrim t;
  t.u = u;
  Eigen::Vector2d x = Eigen::Vector2d::Zero();  // theta, delta_s
  constexpr double h = 1e-7;
  for (int it = 0; it < 50; ++it) {
    const Eigen::Vector3d r = TrimResidual(model, u, x(0), x(1));
    if (r.head<2>().norm() < 1e-10) {
      t.converged = true;
      break;
    }
    Eigen::Matrix2d J;
    J.col(0) = (TrimResidual(model, u, x(0) + h, x(1)) - r).head<2>() / h;
    J.col(1) = (TrimResidual(model, u, x(0), x(1) + h) - r).head<2>() / h;
    const Eigen::FullPivLU<Eigen::Matrix2d> lu(J);
    if (!lu.isInvertible()) break;
    x -= lu.solve(Eigen::Vector2d(r.head<2>()));
    x(0) = Clamp(x(0), -1.2, 1.2);  // keep tan(theta) finite while it converges
  }
  t.theta = x(0);
  t.delta_s = x(1);
  t.thrust = TrimResidual(model, u, x(0), x(1))(2);
  return t;
}

std::string AutopilotUnsupported(const VehicleParams& params) {
  if (!params.actuators.present) {
    return "the vehicle '" + params.name +
           "' has no 'actuators' block (propeller and fins) to steer with";
  }
  if (!(params.Xuu < 0.0)) {
    return "the vehicle '" + params.name + "' has no axial drag (drag.Xuu must be < 0)";
  }
  return {};
}

double AutopilotTopSpeed(const VehicleParams& params) {
  if (!AutopilotUnsupported(params).empty()) return 0.0;
  const double t_max = ThrustRange(params.actuators.propeller)(1);
  return t_max > 0.0 ? std::sqrt(t_max / -params.Xuu) : 0.0;
}

Autopilot::Autopilot(const VehicleModel& model, const AutopilotGains& gains)
    : model_(&model), gains_(gains), act_(model.params().actuators) {
  const std::string why = AutopilotUnsupported(model.params());
  if (!why.empty()) throw std::invalid_argument("autopilot: " + why);
  const Eigen::Vector2d range = ThrustRange(act_.propeller);
  thrust_min_ = range(0);
  thrust_max_ = range(1);
  top_speed_ = AutopilotTopSpeed(model.params());
  max_command_speed_ = (1.0 - gains.speed_margin) * top_speed_;
  const double limit = act_.fins.deflection_limit;
  const int n = std::max(1, static_cast<int>(std::floor((top_speed_ - kTrimLow) / kTrimStep)) + 1);
  for (int i = 0; i < n; ++i) trims_.push_back(SolveLevelTrim(model, kTrimLow + i * kTrimStep));
  // The slowest speed from which every faster one trims within the planes' limit (below about
  // 0.5 m/s the trim is a steep dive whose plane angle is not monotone in the speed).
  const auto within = [&](const LevelTrim& t) {
    return t.converged && std::abs(t.delta_s) <= limit;
  };
  min_level_speed_ = HUGE_VAL;
  int i = n - 1;
  while (i >= 0 && within(trims_[static_cast<std::size_t>(i)])) --i;  // the table's own trims
  if (i < n - 1) {  // bisect between the last speed that does not trim and the first that does
    double lo = i >= 0 ? trims_[static_cast<std::size_t>(i)].u : 0.0;
    double hi = trims_[static_cast<std::size_t>(i + 1)].u;
    for (int it = 0; it < 30 && i >= 0; ++it) {
      const double mid = 0.5 * (lo + hi);
      (within(SolveLevelTrim(model, mid)) ? hi : lo) = mid;
    }
    min_level_speed_ = hi;
  }
}

LevelTrim Autopilot::TrimAt(double u) const {
  const double s = Clamp((u - kTrimLow) / kTrimStep, 0.0, static_cast<double>(trims_.size() - 1));
  const auto i = std::min(static_cast<std::size_t>(s), trims_.size() - 1);
  const std::size_t j = std::min(i + 1, trims_.size() - 1);
  const double f = s - static_cast<double>(i);
  const LevelTrim &a = trims_[i], &b = trims_[j];
  LevelTrim t;
  t.u = u;
  t.theta = a.theta + f * (b.theta - a.theta);
  t.delta_s = a.delta_s + f * (b.delta_s - a.delta_s);
  t.thrust = a.thrust + f * (b.thrust - a.thrust);
  t.converged = a.converged && b.converged;
  return t;
}

AutopilotOutput Autopilot::Control(const PlantState& x, const Mat3& R_NB, const TrajectoryPoint& d,
                                   const AutopilotMemory& memory) const {
  AutopilotOutput o;
  const AutopilotGains& g = gains_;
  const Vec3 euler = EulerFromRotation(R_NB);
  const double u = x.nu(0), q = x.nu(4), r = x.nu(5);

  // Guidance: pursue the desired point, its own velocity (filtered) fed forward.
  o.v_desired = d.v;
  const bool filtered = g.velocity_filter_s > 0.0 && memory.filter_started;
  const Vec3 v_ff = filtered ? memory.v_filtered : d.v;
  const Vec3 a_ff = filtered ? Vec3((d.v - memory.v_filtered) / g.velocity_filter_s) : d.a;
  const Vec3 e = d.p - x.p_N;
  o.position_error = e;
  const Vec3 v_ref = v_ff + Correction(e, g.closing_time_s, g.catch_up_mps) + memory.drift_i;
  o.psi_d = std::atan2(v_ref.y(), v_ref.x());
  o.heading_error = WrapAngle(o.psi_d - euler.z());
  const double u_max = std::max(max_command_speed_, g.min_speed_mps);
  const double along = std::max(0.0, std::cos(o.heading_error));
  o.u_d = g.min_speed_mps + (Clamp(v_ref.norm(), g.min_speed_mps, u_max) - g.min_speed_mps) * along;
  const LevelTrim trim = TrimAt(o.u_d);
  const double climb = Clamp(-v_ref.z() / o.u_d, -1.0, 1.0);
  o.theta_d = Clamp(trim.theta + std::asin(climb) + memory.pitch_i, -g.max_pitch, g.max_pitch);
  o.depth_error = e.z();

  // Surge: the trim thrust at the commanded speed plus PI, within the propeller's range.
  o.speed_error = o.u_d - u;
  const double thrust_ask = trim.thrust + g.speed_kp * o.speed_error + memory.speed_i;
  const double thrust = Clamp(thrust_ask, thrust_min_, thrust_max_);
  o.thrust_saturated_high = thrust_ask >= thrust_max_;
  o.thrust_saturated_low = thrust_ask <= thrust_min_;

  // Fins: PD (+ I on heading) on the deflection, within the deflection limit.
  const double limit = act_.fins.deflection_limit;
  const double r_ff = TurnRate(v_ff, a_ff);
  const double yaw_cmd =
      g.heading_kp * o.heading_error + g.heading_kd * (r_ff - r) + memory.heading_i;
  // The trim's plane angle fed forward, in the command's sign (a positive command raises the bow).
  const double pitch_cmd = Sign(act_.fins.Muuds) * trim.delta_s +
                           g.pitch_kp * WrapAngle(o.theta_d - euler.y()) - g.pitch_kd * q;
  o.rudder_saturated = yaw_cmd >= limit ? 1 : (yaw_cmd <= -limit ? -1 : 0);
  o.delta_r = Sign(act_.fins.Nuudr) * Clamp(yaw_cmd, -limit, limit);
  o.delta_s = Sign(act_.fins.Muuds) * Clamp(pitch_cmd, -limit, limit);

  const double uu = u * std::abs(u);
  o.u = Vec3(thrust, act_.fins.Muuds * uu * o.delta_s, act_.fins.Nuudr * uu * o.delta_r);
  return o;
}

void Autopilot::Update(const AutopilotOutput& out, double dt, AutopilotMemory* memory) const {
  const AutopilotGains& g = gains_;
  if (g.velocity_filter_s > 0.0) {  // exact for an input held over the step
    memory->v_filtered = memory->filter_started
                             ? Vec3(memory->v_filtered + (out.v_desired - memory->v_filtered) *
                                                             -std::expm1(-dt / g.velocity_filter_s))
                             : out.v_desired;
    memory->filter_started = true;
  }
  // Conditional integration: no growth in the direction of a saturated actuator.
  const double ds = g.speed_ki * out.speed_error * dt;
  if (!(ds > 0.0 && out.thrust_saturated_high) && !(ds < 0.0 && out.thrust_saturated_low)) {
    memory->speed_i = Clamp(memory->speed_i + ds, thrust_min_, thrust_max_);
  }
  const double limit = act_.fins.deflection_limit;
  const double dh = g.heading_ki * out.heading_error * dt;
  if (!(dh > 0.0 && out.rudder_saturated > 0) && !(dh < 0.0 && out.rudder_saturated < 0)) {
    memory->heading_i = Clamp(memory->heading_i + dh, -limit, limit);
  }
  // The drift integrator only where the guidance is linear (|e| below v_c T_c: not while a
  // follower catches up), bounded by half the catch-up speed.
  if (g.drift_ki > 0.0) {
    Vec3 e_h = out.position_error;
    e_h.z() = 0.0;
    const double zone = g.catch_up_mps * g.closing_time_s;
    if (e_h.norm() < zone) {
      memory->drift_i += g.drift_ki * e_h * dt;
      const double cap = 0.5 * g.catch_up_mps;
      const double n = memory->drift_i.norm();
      if (n > cap) memory->drift_i *= cap / n;
    }
  }
  // Deeper than desired (depth_error < 0) asks for a higher pitch, and the other way round;
  // only near the desired depth (a dive or climb of several metres would wind it up).
  if (std::abs(out.depth_error) < kDepthIntegrationZone) {
    const double half = 0.5 * g.max_pitch;
    memory->pitch_i = Clamp(memory->pitch_i - g.depth_ki * out.depth_error * dt, -half, half);
  }
}

TrackingOutput Autopilot::Track(const PlantState& x, const Mat3& R_NB, const TrajectoryPoint& d,
                                const AutopilotMemory& memory) const {
  TrackingOutput t;
  t.u = Control(x, R_NB, d, memory).u;
  t.tau = InputMap().transpose() * t.u;
  t.N = model_->N(R_NB, x.nu);
  return t;
}

}  // namespace auvsim
