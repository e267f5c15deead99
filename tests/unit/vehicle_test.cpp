// Physics properties of the vehicle model, each with the conditions under which it holds.
#include "common/model/vehicle.hpp"

#include <gtest/gtest.h>

#include <random>

#include "common/config/config.hpp"

namespace auvsim {
namespace {

VehicleParams Remus() { return LoadVehicle(AUVSIM_SOURCE_DIR "/deploy/vehicles/remus100.yaml"); }

Vec3 RandomEuler(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> roll(-3.1, 3.1), pitch(-1.5, 1.5);
  return {roll(rng), pitch(rng), roll(rng)};
}

Vec6 RandomNu(std::mt19937_64& rng, double scale) {
  std::uniform_real_distribution<double> d(-scale, scale);
  Vec6 nu;
  for (int i = 0; i < 6; ++i) nu(i) = d(rng);
  return nu;
}

TEST(VehicleTest, MassMatrixMatchesPresteroTable) {
  const VehicleModel m(Remus());
  // M = M_RB + M_A worked out by hand from the coefficients (docs/paper.md item 15).
  EXPECT_NEAR(m.M()(0, 0), 31.4091, 1e-3);
  EXPECT_NEAR(m.M()(1, 1), 65.9791, 1e-3);
  EXPECT_NEAR(m.M()(0, 4), 0.5974, 1e-4);
  EXPECT_NEAR(m.M()(1, 3), -0.5974, 1e-4);
  EXPECT_NEAR(m.M()(1, 5), -1.93, 1e-12);
  EXPECT_NEAR(m.M()(2, 4), 1.93, 1e-12);
  EXPECT_NEAR(m.M()(3, 3), 0.2474, 1e-4);
  EXPECT_NEAR(m.M()(4, 4), 8.33, 1e-12);
}

// Holds for any vehicle file whose added-mass derivatives are symmetric (Yrdot = Nvdot,
// Zqdot = Mwdot) and whose rigid-body inertia is positive: REMUS 100's are.
TEST(VehicleTest, MassMatrixSymmetricPositiveDefinite) {
  const VehicleModel m(Remus());
  EXPECT_TRUE(m.M().isApprox(m.M().transpose(), 1e-14));
  const Eigen::SelfAdjointEigenSolver<Mat6> eig(m.M());
  EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
  EXPECT_TRUE((m.M() * m.Minv()).isApprox(Mat6::Identity(), 1e-12));
}

// J1 is a rotation for every attitude (orthonormal, det +1), as Euler (3) or as a quaternion.
TEST(VehicleTest, J1Orthonormal) {
  std::mt19937_64 rng(7);
  for (int i = 0; i < 1000; ++i) {
    const Mat3 R = RotationFromEuler(RandomEuler(rng));
    EXPECT_TRUE((R * R.transpose()).isApprox(Mat3::Identity(), 1e-12));
    EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
  }
}

TEST(VehicleTest, EulerRoundTripAwayFromGimbalLock) {
  std::mt19937_64 rng(8);
  for (int i = 0; i < 1000; ++i) {
    const Vec3 e = RandomEuler(rng);
    EXPECT_TRUE(EulerFromRotation(RotationFromEuler(e)).isApprox(e, 1e-9)) << e.transpose();
  }
}

// Property 1, d/dt J1 = J1 S(nu2), by central finite differences along the attitude
// kinematics: both the quaternion kinematics the model integrates and Euler rates (4).
// Tolerance: the central difference error is O(h^2 |w|^3) ~ 1e-9 with h = 1e-5.
TEST(VehicleTest, J1DerivativeIsJ1TimesSkewOfRates) {
  const VehicleModel m(Remus());
  std::mt19937_64 rng(9);
  const double h = 1e-5;
  for (int i = 0; i < 200; ++i) {
    PlantState x;
    const Vec3 e = RandomEuler(rng);
    x.q_NB = Quat(RotationFromEuler(e));
    x.nu = RandomNu(rng, 1.0);
    const Vec3 w = x.nu.tail<3>();
    const PlantRates d = m.Rates(x, Vec6::Zero());
    const Eigen::Vector4d qv(x.q_NB.w(), x.q_NB.x(), x.q_NB.y(), x.q_NB.z());
    const Eigen::Vector4d qp = qv + h * d.q_dot, qm = qv - h * d.q_dot;
    const Mat3 Rp = Quat(qp(0), qp(1), qp(2), qp(3)).normalized().toRotationMatrix();
    const Mat3 Rm = Quat(qm(0), qm(1), qm(2), qm(3)).normalized().toRotationMatrix();
    const Mat3 expected = RotationFromEuler(e) * Skew(w);
    EXPECT_LT(((Rp - Rm) / (2 * h) - expected).norm(), 1e-7);
    if (std::abs(std::cos(e.y())) > 0.2) {  // J2 (4) is singular at theta = +-90 deg
      const Vec3 e_dot = EulerRateMatrix(e) * w;
      const Mat3 fd =
          (RotationFromEuler(e + h * e_dot) - RotationFromEuler(e - h * e_dot)) / (2 * h);
      EXPECT_LT((fd - expected).norm(), 1e-6);
    }
  }
}

// The Coriolis and centripetal terms do no work: nu^T C(nu) nu = 0, for any nu, because C
// built from a symmetric M by Fossen's formula is skew-symmetric.
TEST(VehicleTest, CoriolisDoesNoWork) {
  const VehicleModel m(Remus());
  std::mt19937_64 rng(10);
  for (int i = 0; i < 1000; ++i) {
    const Vec6 nu = RandomNu(rng, 3.0);
    const Mat6 C = m.C(nu);
    EXPECT_NEAR(nu.dot(C * nu), 0.0, 1e-9);
    EXPECT_TRUE((C + C.transpose()).isZero(1e-12));
    EXPECT_TRUE(m.CoriolisForce(nu).isApprox(C * nu, 1e-12));
  }
}

// With no input, neutral restoring (B = W, r_g = r_b = 0) and dissipative terms only (the
// diagonal quadratic drag; the speed-linear lift and the cross drag terms Yrr, Zqq, Mww, Nvv
// can feed energy between axes), kinetic energy never grows: dT/dt = -nu^T D nu <= 0.
TEST(VehicleTest, KineticEnergyNeverGrowsWithoutInput) {
  VehicleParams p = Remus();
  p.buoyancy_n = p.weight_n;
  p.r_g_m.setZero();
  p.Yrr = p.Zqq = p.Mww = p.Nvv = 0.0;
  p.Yuv = p.Yur = p.Zuw = p.Zuq = p.Muw = p.Muq = p.Nuv = p.Nur = 0.0;
  const VehicleModel m(p);
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    PlantState x;
    x.q_NB = Quat(RotationFromEuler(RandomEuler(rng)));
    x.nu = RandomNu(rng, 2.0);
    double T = m.KineticEnergy(x.nu);
    const double dt = 1e-3;
    for (int k = 0; k < 5000; ++k) {
      // RK4 on nu only (attitude does not enter with neutral restoring).
      const auto f = [&](const Vec6& nu) {
        PlantState s = x;
        s.nu = nu;
        return m.Rates(s, Vec6::Zero()).nu_dot;
      };
      const Vec6 k1 = f(x.nu), k2 = f(x.nu + 0.5 * dt * k1), k3 = f(x.nu + 0.5 * dt * k2),
                 k4 = f(x.nu + dt * k3);
      x.nu += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
      const double T_new = m.KineticEnergy(x.nu);
      ASSERT_LE(T_new, T * (1 + 1e-12) + 1e-15) << "trial " << trial << " step " << k;
      T = T_new;
    }
  }
}

// A vehicle at rest, level, in neutral trim (B = W, CG straight below CB) stays at rest.
TEST(VehicleTest, RestInNeutralTrimStaysAtRest) {
  VehicleParams p = Remus();
  p.buoyancy_n = p.weight_n;
  const VehicleModel m(p);
  PlantState x;
  const PlantRates d = m.Rates(x, Vec6::Zero());
  EXPECT_TRUE(d.nu_dot.isZero(1e-14));
  EXPECT_TRUE(d.p_dot.isZero(1e-14));
  EXPECT_TRUE(d.q_dot.isZero(1e-14));
}

// REMUS is 9 N positively buoyant: at rest it accelerates upward (negative z in NED), and a
// rolled vehicle feels a righting moment of about zg W sin(phi).
TEST(VehicleTest, BuoyancyAndRightingMoment) {
  const VehicleModel m(Remus());
  PlantState x;
  const Vec6 g = m.RestoringForce(Mat3::Identity());
  EXPECT_NEAR(g(2), 308.0 - 299.0, 1e-9);  // g = -(f_g + f_b); M nu_dot = -g: net 9 N up
  const Mat3 R = RotationFromEuler(Vec3(0.1, 0.0, 0.0));
  const Vec6 gr = m.RestoringForce(R);
  EXPECT_NEAR(gr(3), 0.0196 * 299.0 * std::sin(0.1), 1e-9);
  EXPECT_LT(m.Rates(x, Vec6::Zero()).nu_dot(2), 0.0);
}

}  // namespace
}  // namespace auvsim
