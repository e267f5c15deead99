// Dead-reckoning navigation: the drift grows as configured (bias: linearly at |b|; noise: as a
// random walk of variance q^2 t; statistical over many vehicles with a fixed seed), fixes reset
// it, depth has no error, and in a run the controller and the broadcast use the estimate
// while the metrics stay on the truth.
#include "common/model/navigation.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "common/config/config.hpp"
#include "common/engine/engine.hpp"
#include "common/experiments/metrics.hpp"

namespace auvsim {
namespace {

constexpr double kDt = 0.01;

NavigationSpec Dr(double bias, double noise) {
  NavigationSpec n;
  n.model = NavigationSpec::Model::kDeadReckoning;
  n.bias_sigma_mps = bias;
  n.noise_mps_rthz = noise;
  return n;
}

TEST(Navigation, TruthModelHasNoError) {
  DeadReckoning nav(NavigationSpec{}, 1, 1);
  nav.Advance(kDt, Mat3::Identity());
  EXPECT_FALSE(nav.enabled());
  EXPECT_EQ(nav.error(), Vec3::Zero());
}

TEST(Navigation, BiasDriftsLinearlyAtItsSpeed) {
  DeadReckoning nav(Dr(0.05, 0.0), 3, 2);
  const double b = nav.bias_B().norm();
  ASSERT_GT(b, 0.0);
  for (int k = 1; k <= 6000; ++k) nav.Advance(kDt, Mat3::Identity());
  EXPECT_NEAR(nav.error().norm(), b * 60.0, 1e-9);
  EXPECT_EQ(nav.error().z(), 0.0);  // depth is measured
}

TEST(Navigation, BiasAndRandomWalkSpreadAsConfigured) {
  // Over 4000 vehicles: E|b|^2 = 2 sigma^2 (two horizontal components), and the noise-only
  // error after t has variance q^2 t per axis. Bounds: 4 standard errors of a chi-square mean.
  const int n = 4000;
  const double sigma = 0.02, q = 0.01, t = 50.0;
  double sum_b2 = 0.0, sum_e2 = 0.0;
  for (int id = 1; id <= n; ++id) {
    DeadReckoning with_bias(Dr(sigma, 0.0), 9, id);
    sum_b2 += with_bias.bias_B().squaredNorm();
    DeadReckoning noisy(Dr(0.0, q), 9, id);
    const Mat3 R = Eigen::AngleAxisd(0.3 * id, Vec3::UnitZ()).toRotationMatrix();
    for (int k = 1; k <= 5000; ++k) noisy.Advance(kDt, R);
    sum_e2 += noisy.error().head<2>().squaredNorm();
  }
  const double se = std::sqrt(2.0 / (2.0 * n));  // relative sd of a mean of 2n chi2(1) / 1
  EXPECT_NEAR(sum_b2 / n / (2 * sigma * sigma), 1.0, 4 * se);
  EXPECT_NEAR(sum_e2 / n / (2 * q * q * t), 1.0, 4 * se);
}

TEST(Navigation, FixesResetTheError) {
  NavigationSpec spec = Dr(0.1, 0.0);
  spec.fix_period_s = 10.0;
  spec.fix_sigma_m = 0.5;
  DeadReckoning nav(spec, 4, 1);
  double worst = 0.0;
  for (int k = 1; k <= 10000; ++k) {
    nav.Advance(kDt, Mat3::Identity());
    worst = std::max(worst, nav.error().norm());
  }
  // Between fixes the drift is at most |b| x 10 s plus the fix's own error.
  EXPECT_LT(worst, nav.bias_B().norm() * 10.0 + 4.0 * 0.5);
  DeadReckoning unfixed(Dr(0.1, 0.0), 4, 1);
  for (int k = 1; k <= 10000; ++k) unfixed.Advance(kDt, Mat3::Identity());
  EXPECT_GT(unfixed.error().norm(), 2.0 * worst);
}

// A fix blended in over tau: with no drift and no noise, the error after a fix at t_f moves
// from its value e0 towards the fix f as e0 + (f - e0)(1 - exp(-(t - t_f) / tau)), exact per
// step; with tau = 0 the same draws give the jump (the same fix value).
TEST(Navigation, BlendedFixSlidesInExponentially) {
  NavigationSpec spec = Dr(0.1, 0.0);
  spec.fix_period_s = 10.0;
  spec.fix_sigma_m = 0.5;
  NavigationSpec blended = spec;
  blended.fix_blend_s = 4.0;
  DeadReckoning jump(spec, 7, 2), blend(blended, 7, 2);
  // Level, heading north: e grows at b_N per second until the fix at 10 s (1000 steps).
  for (int k = 1; k <= 999; ++k) {
    jump.Advance(kDt, Mat3::Identity());
    blend.Advance(kDt, Mat3::Identity());
  }
  EXPECT_EQ(jump.error(), blend.error());                // no fix yet: the same drift
  const Vec3 e0 = blend.error() + blend.bias_B() * kDt;  // the drift of the fix's own step
  jump.Advance(kDt, Mat3::Identity());
  blend.Advance(kDt, Mat3::Identity());
  const Vec3 fix = jump.error();                         // the jump takes the fix at once
  EXPECT_NEAR((blend.error() - e0).norm(), 0.0, 1e-12);  // applied from the next step on
  for (int k = 1; k <= 400; ++k) {                       // 4 s = tau
    jump.Advance(kDt, Mat3::Identity());
    blend.Advance(kDt, Mat3::Identity());
  }
  // The drift since the fix is in both; what differs is the part of f - e0 still to come.
  const Vec3 expected = fix + (e0 - fix) * std::exp(-1.0);
  EXPECT_NEAR((blend.error() - jump.error() - (expected - fix)).norm(), 0.0, 1e-9);
  EXPECT_GT((e0 - fix).norm(), 0.1);  // the check is not of a zero correction
}

TEST(Navigation, ControllerAndBroadcastUseTheEstimateMetricsTheTruth) {
  Scenario sc = LoadScenario(AUVSIM_SOURCE_DIR "/deploy/scenarios/prism_forward.yaml");
  sc.duration_s = 60.0;
  sc.navigation = Dr(0.05, 0.0);
  const RunRecord rec = Engine(sc).Run();
  ASSERT_FALSE(rec.diverged);
  const TruthRow& leader = rec.rows.back()[0];
  const Vec3 e = leader.p_estimate - leader.p_N;
  ASSERT_GT(e.norm(), 1.0);  // 60 s of drift
  // The leader tracks its trajectory with its estimate: the estimate sits where the
  // controller wants it (the rho offset of 0.1 m aside), the truth is off by the error.
  EXPECT_LT((leader.p_estimate - leader.p_desired).norm(), 0.2);
  EXPECT_GT((leader.p_N - leader.p_desired).norm(), e.norm() - 0.2);
  // The metrics are on the truth: the leader's tracking error includes the drift.
  const RunMetrics m = ComputeMetrics(sc, rec);
  EXPECT_GT(m.vehicles[0].tracking.max, 1.0);
}

}  // namespace
}  // namespace auvsim
