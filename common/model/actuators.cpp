// Actuator allocation and dynamics (see actuators.hpp).
#include "common/model/actuators.hpp"

#include <algorithm>
#include <cmath>

#include "common/model/controller.hpp"

namespace auvsim {
namespace {

// Below this |u| u|u| * coefficient (N m per rad) the fins are treated as having no authority.
constexpr double kMinFinGain = 1e-12;

double Clamp(double v, double lo, double hi) { return std::min(std::max(v, lo), hi); }

/// The deflection that gives `want` from a fin of gain `gain` (force per rad), saturated.
double FinDeflection(double want, double gain, double limit) {
  if (std::abs(gain) < kMinFinGain) return 0.0;
  return Clamp(want / gain, -limit, limit);
}

}  // namespace

Eigen::Vector2d ThrustRange(const PropellerParams& p) {
  double lo = p.min_thrust_n;
  double hi = p.max_thrust_n;
  const double k = std::abs(p.roll_torque_per_thrust_m);
  if (k > 0.0) {
    lo = std::max(lo, -p.max_torque_nm / k);
    hi = std::min(hi, p.max_torque_nm / k);
  }
  return {lo, hi};
}

ActuatorCommand Allocate(const ActuatorParams& a, const Vec3& asked, double u) {
  const Eigen::Vector2d range = ThrustRange(a.propeller);
  const double uu = u * std::abs(u);
  const double limit = a.fins.deflection_limit;
  ActuatorCommand c;
  c.thrust = Clamp(asked(0), range(0), range(1));
  c.delta_s = FinDeflection(asked(1), a.fins.Muuds * uu, limit);  // tauM by the stern planes
  c.delta_r = FinDeflection(asked(2), a.fins.Nuudr * uu, limit);  // tauN by the rudder
  return c;
}

ActuatorState StepActuators(const ActuatorParams& a, const ActuatorState& x,
                            const ActuatorCommand& cmd, double dt) {
  const Eigen::Vector2d range = ThrustRange(a.propeller);
  const double limit = a.fins.deflection_limit;
  const double max_move = a.fins.rate_limit * dt;
  ActuatorState next;
  // Exact solution of T_dot = (T_cmd - T) / time_constant over dt for a held command.
  const double tc = a.propeller.time_constant_s;
  const double gain = tc > 0.0 ? -std::expm1(-dt / tc) : 1.0;
  next.thrust = Clamp(x.thrust + gain * (cmd.thrust - x.thrust), range(0), range(1));
  const auto move = [&](double from, double to) {
    const double target = Clamp(to, -limit, limit);
    return Clamp(from + Clamp(target - from, -max_move, max_move), -limit, limit);
  };
  next.delta_s = move(x.delta_s, cmd.delta_s);
  next.delta_r = move(x.delta_r, cmd.delta_r);
  return next;
}

Vec6 ActuatorForce(const ActuatorParams& a, const ActuatorState& x, double u) {
  const double uu = u * std::abs(u);
  Vec6 tau;
  tau << x.thrust, a.fins.Yuudr * uu * x.delta_r, a.fins.Zuuds * uu * x.delta_s,
      a.propeller.roll_torque_per_thrust_m * x.thrust, a.fins.Muuds * uu * x.delta_s,
      a.fins.Nuudr * uu * x.delta_r;
  return tau;
}

Vec6 SaturateAxes(const Vec3& limits, const Vec3& asked) {
  const Vec3 u = asked.cwiseMax(-limits).cwiseMin(limits);
  return InputMap().transpose() * u;
}

Vec6 ActuatorModel::Delivered(const Vec3& asked, double u) const {
  switch (model_) {
    case ActuatorSpec::Model::kIdeal:
      return InputMap().transpose() * asked;
    case ActuatorSpec::Model::kSaturation:
      return SaturateAxes(params_.axis_limits, asked);
    case ActuatorSpec::Model::kPropellerFins:
      return ActuatorForce(params_, state_, u);
    case ActuatorSpec::Model::kOff:
      break;
  }
  return Vec6::Zero();
}

void ActuatorModel::Update(const Vec3& asked, double u, double dt) {
  if (model_ != ActuatorSpec::Model::kPropellerFins) return;
  state_ = StepActuators(params_, state_, Allocate(params_, asked, u), dt);
}

}  // namespace auvsim
