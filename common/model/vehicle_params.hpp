// Parameters of a torpedo AUV in Prestero's (2001) coefficient convention.
// Body origin at the centre of buoyancy; x forward, y starboard, z down.
// Force on the vehicle is X = Xuu u|u| + ..., so drag coefficients are negative.
#pragma once

#include <string>

#include "common/base/types.hpp"

namespace auvsim {

/// The propeller (vehicle file `actuators.propeller`). Thrust T acts along body x; the
/// propeller's reaction torque K = roll_torque_per_thrust_m * T acts about body x.
struct PropellerParams {
  double max_thrust_n = 0.0;              // forward thrust limit (N)
  double min_thrust_n = 0.0;              // reverse thrust limit (N, <= 0)
  double time_constant_s = 0.0;           // first-order thrust response (s), 0 = instant
  double roll_torque_per_thrust_m = 0.0;  // K / T (N m per N)
  double max_torque_nm = 0.0;             // |K| limit (N m): bounds the thrust too
};

/// The fins (vehicle file `actuators.fins`): stern planes delta_s (pitch) and rudder delta_r
/// (yaw), each with a deflection and a rate limit, lift in Prestero's coefficients:
/// Y = Yuudr u|u| delta_r, N = Nuudr u|u| delta_r, Z = Zuuds u|u| delta_s, M = Muuds u|u| delta_s.
struct FinParams {
  double deflection_limit = 0.0;  // |delta| limit (rad; file: deflection_limit_deg)
  double rate_limit = 0.0;        // |delta_dot| limit (rad/s; file: rate_limit_dps)
  double Yuudr = 0.0, Nuudr = 0.0, Zuuds = 0.0, Muuds = 0.0;  // kg/(m rad), kg/rad
};

/// Everything the actuator models of actuators.hpp need from the vehicle file.
struct ActuatorParams {
  bool present = false;  // the vehicle file has an `actuators:` block
  PropellerParams propeller;
  FinParams fins;
  Vec3 axis_limits = Vec3::Zero();  // saturation model: |tauX| (N), |tauM|, |tauN| (N m)
};

struct VehicleParams {
  std::string name;
  double weight_n = 0.0;    // W (N)
  double buoyancy_n = 0.0;  // B (N)
  double gravity_mps2 = 9.81;
  Vec3 r_g_m = Vec3::Zero();         // centre of gravity w.r.t. the body origin (m)
  Vec3 r_b_m = Vec3::Zero();         // centre of buoyancy w.r.t. the body origin (m)
  Vec3 inertia_kgm2 = Vec3::Zero();  // Ixx, Iyy, Izz about the body origin (kg m^2)

  // Added mass (M_A = -[these]), Prestero Table C.5.
  double Xudot = 0, Yvdot = 0, Yrdot = 0, Zwdot = 0, Zqdot = 0;
  double Kpdot = 0, Mwdot = 0, Mqdot = 0, Nvdot = 0, Nrdot = 0;

  // Quadratic drag, Prestero Tables C.1-C.3.
  double Xuu = 0, Yvv = 0, Yrr = 0, Zww = 0, Zqq = 0, Kpp = 0, Mww = 0, Mqq = 0, Nvv = 0, Nrr = 0;

  // Speed-linear body and fin lift: the part of Prestero's totals NOT already produced by the
  // added-mass Coriolis matrix C_A(nu) (see the vehicle file for the split).
  double Yuv = 0, Yur = 0, Zuw = 0, Zuq = 0, Muw = 0, Muq = 0, Nuv = 0, Nur = 0;

  ActuatorParams actuators;  // optional in the file; needed by the non-ideal actuator models

  [[nodiscard]] double mass_kg() const { return weight_n / gravity_mps2; }
};

}  // namespace auvsim
