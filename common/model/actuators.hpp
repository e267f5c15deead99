// Actuators between the controller and the plant. The paper applies the controller's
// tau = B^T [tauX, tauM, tauN] directly; a REMUS 100 has a propeller (surge thrust, with a
// roll reaction torque) and cruciform fins whose lift grows with the square of the speed
// (Prestero 2001, Tables C.9 and C.10: Xprop, Kprop, Yuudr, Zuuds, Muuds, Nuudr).
//
// Models (ActuatorSpec::Model):
//   ideal           tau delivered = tau asked (the paper; paper_prism and prism_forward)
//   saturation      each of tauX, tauM, tauN clipped to the vehicle file's axis_limits
//   propeller_fins  allocation of [tauX, tauM, tauN] to a thrust and two fin deflections,
//                   saturated, then first-order thrust response and rate-limited fins;
//                   the fin forces and moments are evaluated at the plant's surge speed
//   off             nothing delivered (the vehicle drifts: tests and diagnostics)
//
// The allocation and the actuator step are pure functions; ActuatorModel holds the state
// (thrust, deflections) of one vehicle, advanced once per integration step.
#pragma once

#include "common/base/types.hpp"
#include "common/model/vehicle_params.hpp"

namespace auvsim {

struct ActuatorSpec {
  enum class Model { kIdeal, kSaturation, kPropellerFins, kOff };
  Model model = Model::kIdeal;
};

/// What the actuators are told to do: a thrust (N) and the stern-plane (delta_s, pitch) and
/// rudder (delta_r, yaw) deflections (rad), Prestero's names.
struct ActuatorCommand {
  double thrust = 0.0;
  double delta_s = 0.0;
  double delta_r = 0.0;
};

/// Where the actuators are: the same three quantities after their dynamics.
using ActuatorState = ActuatorCommand;

/// The thrust range after both the thrust and the roll-torque limits, [min, max] (N).
Eigen::Vector2d ThrustRange(const PropellerParams& p);

/// The command that produces `asked` = [tauX, tauM, tauN] at surge speed `u` (m/s), each part
/// saturated at its limit (thrust range, +-deflection_limit). Where the fins have no authority
/// (u = 0) the deflection command is 0.
ActuatorCommand Allocate(const ActuatorParams& a, const Vec3& asked, double u);

/// One step of length dt: exact first-order thrust response (time constant, 0 = instant), fins
/// moving towards their command at most rate_limit * dt, and every quantity kept in its limits.
ActuatorState StepActuators(const ActuatorParams& a, const ActuatorState& x,
                            const ActuatorCommand& cmd, double dt);

/// The generalized force (body, [X Y Z K M N]) of actuators in state x at surge speed u:
/// X = T, K = roll_torque_per_thrust T, and the fin lift Prestero's way, growing with u|u|
/// (u^2 in forward flight, reversed with the flow when going tail first).
Vec6 ActuatorForce(const ActuatorParams& a, const ActuatorState& x, double u);

/// B^T clamp(asked, -limits, limits): the per-axis saturation model.
Vec6 SaturateAxes(const Vec3& limits, const Vec3& asked);

/// The actuators of one vehicle: a model, the vehicle's parameters and the state.
class ActuatorModel {
 public:
  ActuatorModel(const ActuatorSpec& spec, const ActuatorParams& params)
      : model_(spec.model), params_(params) {}

  [[nodiscard]] bool ideal() const { return model_ == ActuatorSpec::Model::kIdeal; }
  [[nodiscard]] ActuatorSpec::Model model() const { return model_; }
  [[nodiscard]] const ActuatorParams& params() const { return params_; }
  [[nodiscard]] const ActuatorState& state() const { return state_; }

  /// The generalized force delivered for the controller's ask (tau = B^T asked) at surge
  /// speed u. Not to be called for the ideal model (the caller uses tau as is).
  [[nodiscard]] Vec6 Delivered(const Vec3& asked, double u) const;

  /// Once per step: the controller's ask at the step's end drives the actuators over the
  /// next step (one step of latency, as in a sampled autopilot).
  void Update(const Vec3& asked, double u, double dt);

 private:
  ActuatorSpec::Model model_;
  ActuatorParams params_;
  ActuatorState state_;
};

/// [tauX, tauM, tauN] of a generalized force (the rows of B).
inline Vec3 ControlAxes(const Vec6& tau) { return {tau(0), tau(4), tau(5)}; }

}  // namespace auvsim
