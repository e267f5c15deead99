// The 6-DOF torpedo AUV model of the paper, eqs. (1)-(5):
//   eta1_dot = J1(eta2) nu1,  attitude kinematics,  M nu_dot = -N(eta, nu) + tau,
//   N = C(nu) nu + D(nu) nu + g(eta),  M = M_RB + M_A,  C = C_RB + C_A built from M.
//
// Attitude is a unit quaternion q_NB (body -> NED) instead of the Euler angles of (2)/(4):
// only the rotation J1 = R_NB and g(eta) enter the controller, and a quaternion has no
// singularity at theta = +-90 deg, which some starts pass through (docs/paper.md item 13).
// Euler angles (ZYX: psi, theta, phi) are derived for output only.
//
// The model is a pure function of (parameters, state, tau) returning the state derivative;
// it allocates nothing. Integration lives elsewhere (engine.hpp).
#pragma once

#include "common/base/types.hpp"
#include "common/model/vehicle_params.hpp"

namespace auvsim {

/// Plant state: position p_NB_N (NED, m), attitude q_NB, and nu = [u v w p q r] (body).
struct PlantState {
  Vec3 p_N = Vec3::Zero();
  Quat q_NB = Quat::Identity();
  Vec6 nu = Vec6::Zero();
};

/// Time derivative of PlantState. q_dot holds (w, x, y, z) of dq/dt.
struct PlantRates {
  Vec3 p_dot = Vec3::Zero();
  Eigen::Vector4d q_dot = Eigen::Vector4d::Zero();
  Vec6 nu_dot = Vec6::Zero();
};

/// ZYX Euler angles [phi, theta, psi] of a rotation (body -> NED), eq. (3).
Vec3 EulerFromRotation(const Mat3& R_NB);
/// Rotation body -> NED from ZYX Euler angles [phi, theta, psi], eq. (3): J1(eta2).
Mat3 RotationFromEuler(const Vec3& euler);
/// J2(eta2) of eq. (4): euler_dot = J2 nu2 (singular at theta = +-90 deg; diagnostics only).
Mat3 EulerRateMatrix(const Vec3& euler);

/// Rigid-body and added-mass matrices and everything derived from them, computed once.
class VehicleModel {
 public:
  explicit VehicleModel(const VehicleParams& params);

  [[nodiscard]] const VehicleParams& params() const { return params_; }
  [[nodiscard]] const Mat6& M_RB() const { return M_RB_; }
  [[nodiscard]] const Mat6& M_A() const { return M_A_; }
  [[nodiscard]] const Mat6& M() const { return M_; }
  [[nodiscard]] const Mat6& Minv() const { return Minv_; }

  /// C(nu) of eq. (5) as a matrix (Fossen's form for a symmetric M = M_RB + M_A).
  [[nodiscard]] Mat6 C(const Vec6& nu) const;
  /// C(nu) nu without forming the matrix: [w x a; v x a + w x b], [a; b] = M nu.
  [[nodiscard]] Vec6 CoriolisForce(const Vec6& nu) const;
  /// D(nu) nu: quadratic drag and speed-linear lift (Prestero's coefficients).
  [[nodiscard]] Vec6 DampingForce(const Vec6& nu) const;
  /// g(eta): gravity and buoyancy restoring forces, expressed in body.
  [[nodiscard]] Vec6 RestoringForce(const Mat3& R_NB) const;
  /// N(eta, nu) = C nu + D nu + g, eq. (5).
  [[nodiscard]] Vec6 N(const Mat3& R_NB, const Vec6& nu) const;

  /// State derivative for generalized force tau (6-vector in body), eqs. (1), (5).
  [[nodiscard]] PlantRates Rates(const PlantState& x, const Vec6& tau) const;
  /// Same with N(eta, nu) already evaluated (the controller needs it too).
  [[nodiscard]] PlantRates Rates(const PlantState& x, const Mat3& R_NB, const Vec6& N,
                                 const Vec6& tau) const;

  /// Kinetic energy 0.5 nu^T M nu (J).
  [[nodiscard]] double KineticEnergy(const Vec6& nu) const { return 0.5 * nu.dot(M_ * nu); }

 private:
  VehicleParams params_;
  Mat6 M_RB_, M_A_, M_, Minv_;
};

}  // namespace auvsim
