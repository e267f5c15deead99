#include "common/model/vehicle.hpp"

#include <algorithm>
#include <cmath>

namespace auvsim {

Vec3 EulerFromRotation(const Mat3& R) {
  const double s_theta = std::clamp(-R(2, 0), -1.0, 1.0);
  return {std::atan2(R(2, 1), R(2, 2)), std::asin(s_theta), std::atan2(R(1, 0), R(0, 0))};
}

Mat3 RotationFromEuler(const Vec3& e) {
  const double cf = std::cos(e.x()), sf = std::sin(e.x());
  const double ct = std::cos(e.y()), st = std::sin(e.y());
  const double cp = std::cos(e.z()), sp = std::sin(e.z());
  Mat3 R;                                                        // eq. (3)
  R << cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf,  //
      sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf,   //
      -st, ct * sf, ct * cf;
  return R;
}

Mat3 EulerRateMatrix(const Vec3& e) {
  const double cf = std::cos(e.x()), sf = std::sin(e.x());
  const double ct = std::cos(e.y()), tt = std::tan(e.y());
  Mat3 J2;  // eq. (4)
  J2 << 1.0, sf * tt, cf * tt, 0.0, cf, -sf, 0.0, sf / ct, cf / ct;
  return J2;
}

VehicleModel::VehicleModel(const VehicleParams& p) : params_(p) {
  const double m = p.mass_kg();
  M_RB_.setZero();
  M_RB_.topLeftCorner<3, 3>() = m * Mat3::Identity();
  M_RB_.topRightCorner<3, 3>() = -m * Skew(p.r_g_m);
  M_RB_.bottomLeftCorner<3, 3>() = m * Skew(p.r_g_m);
  M_RB_.bottomRightCorner<3, 3>() = p.inertia_kgm2.asDiagonal();

  // M_A = -[added-mass derivatives] (Prestero Table C.5); symmetric for REMUS.
  M_A_.setZero();
  M_A_(0, 0) = -p.Xudot;
  M_A_(1, 1) = -p.Yvdot;
  M_A_(1, 5) = -p.Yrdot;
  M_A_(2, 2) = -p.Zwdot;
  M_A_(2, 4) = -p.Zqdot;
  M_A_(3, 3) = -p.Kpdot;
  M_A_(4, 2) = -p.Mwdot;
  M_A_(4, 4) = -p.Mqdot;
  M_A_(5, 1) = -p.Nvdot;
  M_A_(5, 5) = -p.Nrdot;

  M_ = M_RB_ + M_A_;
  Minv_ = M_.inverse();
}

Mat6 VehicleModel::C(const Vec6& nu) const {
  // Fossen (2011) eq. 6.43 / 6.53 applied to M = M_RB + M_A (linear in M, both symmetric).
  const Vec6 Mnu = M_ * nu;
  const Vec3 a = Mnu.head<3>();
  const Vec3 b = Mnu.tail<3>();
  Mat6 C = Mat6::Zero();
  C.topRightCorner<3, 3>() = -Skew(a);
  C.bottomLeftCorner<3, 3>() = -Skew(a);
  C.bottomRightCorner<3, 3>() = -Skew(b);
  return C;
}

Vec6 VehicleModel::CoriolisForce(const Vec6& nu) const {
  const Vec6 Mnu = M_ * nu;
  const Vec3 a = Mnu.head<3>();
  const Vec3 b = Mnu.tail<3>();
  const Vec3 v = nu.head<3>();
  const Vec3 w = nu.tail<3>();
  Vec6 f;
  f.head<3>() = w.cross(a);
  f.tail<3>() = v.cross(a) + w.cross(b);
  return f;
}

Vec6 VehicleModel::DampingForce(const Vec6& nu) const {
  const VehicleParams& c = params_;
  const double u = nu(0), v = nu(1), w = nu(2), p = nu(3), q = nu(4), r = nu(5);
  Vec6 hydro;  // Prestero's force sums (drag and lift part); D nu = -hydro
  hydro(0) = c.Xuu * u * std::abs(u);
  hydro(1) = c.Yvv * v * std::abs(v) + c.Yrr * r * std::abs(r) + c.Yuv * u * v + c.Yur * u * r;
  hydro(2) = c.Zww * w * std::abs(w) + c.Zqq * q * std::abs(q) + c.Zuw * u * w + c.Zuq * u * q;
  hydro(3) = c.Kpp * p * std::abs(p);
  hydro(4) = c.Mww * w * std::abs(w) + c.Mqq * q * std::abs(q) + c.Muw * u * w + c.Muq * u * q;
  hydro(5) = c.Nvv * v * std::abs(v) + c.Nrr * r * std::abs(r) + c.Nuv * u * v + c.Nur * u * r;
  return -hydro;
}

Vec6 VehicleModel::RestoringForce(const Mat3& R_NB) const {
  // R^T [0 0 W]: W times the NED down axis in body, the third row of R (no 3x3 product).
  const Vec3 down = R_NB.row(2).transpose();
  const Vec3 f_g = params_.weight_n * down;
  const Vec3 f_b = -(params_.buoyancy_n * down);
  Vec6 g;
  g.head<3>() = -(f_g + f_b);
  g.tail<3>() = -(params_.r_g_m.cross(f_g) + params_.r_b_m.cross(f_b));
  return g;
}

Vec6 VehicleModel::N(const Mat3& R_NB, const Vec6& nu) const {
  return CoriolisForce(nu) + DampingForce(nu) + RestoringForce(R_NB);
}

PlantRates VehicleModel::Rates(const PlantState& x, const Vec6& tau) const {
  const Mat3 R_NB = x.q_NB.toRotationMatrix();
  return Rates(x, R_NB, N(R_NB, x.nu), tau);
}

PlantRates VehicleModel::Rates(const PlantState& x, const Mat3& R_NB, const Vec6& N_val,
                               const Vec6& tau) const {
  PlantRates d;
  d.p_dot = R_NB * x.nu.head<3>();  // eq. (1)
  // q_dot = 0.5 q (x) [0, w_NB_B]: attitude kinematics in place of eq. (2).
  const Quat& q = x.q_NB;
  const Vec3 w = x.nu.tail<3>();
  d.q_dot(0) = -0.5 * (q.x() * w.x() + q.y() * w.y() + q.z() * w.z());
  const Vec3 qv(q.x(), q.y(), q.z());
  d.q_dot.tail<3>() = 0.5 * (q.w() * w + qv.cross(w));
  d.nu_dot = Minv_ * (tau - N_val);  // eq. (5)
  return d;
}

}  // namespace auvsim
