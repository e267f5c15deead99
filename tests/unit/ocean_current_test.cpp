// The ocean current: with the actuators off a vehicle drifts at the current's speed; the
// Gauss-Markov component has the configured variance and correlation time (fixed seed, bounds
// of four standard errors); the same seed gives the same current, another seed another one.
#include "common/model/ocean_current.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "common/config/config.hpp"
#include "common/engine/engine.hpp"

namespace auvsim {
namespace {

Scenario Drifting() {
  Scenario sc = LoadScenario(AUVSIM_SOURCE_DIR "/deploy/scenarios/prism_forward.yaml");
  sc.actuators.model = ActuatorSpec::Model::kOff;  // the controller's tau never reaches the plant
  sc.current.velocity_mps = Vec3(0.3, -0.2, 0.0);
  sc.duration_s = 20.0;
  return sc;
}

TEST(OceanCurrent, ControllerOffVehicleDriftsAtTheCurrentSpeed) {
  // The vehicle is not at rest in the water (its net buoyancy of 9 N lifts it, and the heave-
  // pitch added mass Zqdot couples the rise into pitch and surge), but that motion through
  // the water is the same with and without the current: over ground the current adds c t.
  const Scenario with = Drifting();
  Scenario without = with;
  without.current = CurrentSpec{};
  const RunRecord a = Engine(with).Run(), b = Engine(without).Run();
  ASSERT_FALSE(a.diverged);
  const double T = a.t.back() - a.t.front();
  for (std::size_t i = 0; i < a.ids.size(); ++i) {
    const Vec3 drift = (a.rows.back()[i].p_N - a.rows.front()[i].p_N) -
                       (b.rows.back()[i].p_N - b.rows.front()[i].p_N);
    EXPECT_NEAR(drift.x() / T, 0.3, 1e-9) << "vehicle " << a.ids[i];
    EXPECT_NEAR(drift.y() / T, -0.2, 1e-9) << "vehicle " << a.ids[i];
    EXPECT_NEAR(drift.z() / T, 0.0, 1e-9) << "vehicle " << a.ids[i];
    EXPECT_EQ(a.rows.back()[i].nu, b.rows.back()[i].nu);  // relative motion unchanged
  }
}

TEST(OceanCurrent, TheControllerDoesNotKnowTheCurrent) {
  // With the actuators on, the same current pushes the leader off its line: the controller
  // only sees its position error, and the steady error it leaves is not zero.
  Scenario calm = LoadScenario(AUVSIM_SOURCE_DIR "/deploy/scenarios/prism_forward.yaml");
  calm.duration_s = 40.0;
  Scenario windy = calm;
  windy.current.velocity_mps = Vec3(0.0, 0.3, 0.0);
  const RunRecord a = Engine(calm).Run(), b = Engine(windy).Run();
  const Vec3 ea = a.rows.back()[0].p_N - a.rows.back()[0].p_desired;
  const Vec3 eb = b.rows.back()[0].p_N - b.rows.back()[0].p_desired;
  EXPECT_GT((eb - ea).norm(), 1e-3);
}

struct Moments {
  double var = 0.0;
  double lag1 = 0.0;  // autocorrelation at one step
  double lagT = 0.0;  // at the correlation time
};

Moments Measure(const CurrentSpec& spec, std::uint64_t seed, double dt, long n, int axis) {
  OceanCurrent c(spec, seed, dt);
  std::vector<double> x(static_cast<std::size_t>(n));
  for (long k = 0; k < n; ++k) {
    x[static_cast<std::size_t>(k)] = c.gauss_markov()(axis);
    c.Advance();
  }
  double mean = 0.0;
  for (const double v : x) mean += v;
  mean /= static_cast<double>(n);
  const auto lag = static_cast<std::size_t>(std::lround(spec.gm_time_constant_s / dt));
  double s0 = 0.0, s1 = 0.0, sT = 0.0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    const double a = x[k] - mean;
    s0 += a * a;
    if (k + 1 < x.size()) s1 += a * (x[k + 1] - mean);
    if (k + lag < x.size()) sT += a * (x[k + lag] - mean);
  }
  return {s0 / static_cast<double>(n), s1 / s0, sT / s0};
}

TEST(OceanCurrent, GaussMarkovVarianceAndCorrelationTime) {
  CurrentSpec spec;
  spec.gm_sigma_mps = 0.1;
  spec.gm_time_constant_s = 10.0;
  const double dt = 0.1;
  const long n = 2000000;
  const double a = std::exp(-dt / spec.gm_time_constant_s);
  // Standard errors of an AR(1) sample of length n: variance sigma^2 sqrt(2 (1+a^2)/(1-a^2)/n),
  // lag-1 autocorrelation sqrt((1 - a^2) / n).
  const double var_se = 0.01 * std::sqrt(2.0 * (1 + a * a) / (1 - a * a) / static_cast<double>(n));
  const double lag1_se = std::sqrt((1 - a * a) / static_cast<double>(n));
  for (int axis = 0; axis < 2; ++axis) {
    const Moments m = Measure(spec, 42, dt, n, axis);
    EXPECT_NEAR(m.var, 0.01, 4.0 * var_se) << "axis " << axis;
    EXPECT_NEAR(m.lag1, a, 4.0 * lag1_se) << "axis " << axis;
    const double T_hat = -dt / std::log(m.lag1);
    EXPECT_NEAR(T_hat, 10.0, 0.6) << "axis " << axis;  // 4 x dT/da x lag1_se = 0.57 s
    // At the correlation time the autocorrelation is 1/e (the definition of T); the estimate
    // over an effective n dt / (2 T) = 10^4 independent stretches scatters by ~0.01.
    EXPECT_NEAR(m.lagT, std::exp(-1.0), 0.04) << "axis " << axis;
  }
  OceanCurrent c(spec, 42, dt);
  EXPECT_EQ(c.gauss_markov().z(), 0.0);  // horizontal only
}

TEST(OceanCurrent, SeededAndInterpolatedWithinAStep) {
  CurrentSpec spec;
  spec.velocity_mps = Vec3(0.2, 0.0, 0.0);
  spec.gm_sigma_mps = 0.05;
  OceanCurrent a(spec, 5, 0.01), b(spec, 5, 0.01), c(spec, 6, 0.01);
  EXPECT_EQ(a.At(0.0), b.At(0.0));
  EXPECT_NE(a.At(0.0), c.At(0.0));
  const Vec3 start = a.At(0.0), end = a.At(0.01), mid = a.At(0.005);
  EXPECT_LT((mid - 0.5 * (start + end)).norm(), 1e-15);
  a.Advance();
  EXPECT_EQ(a.At(0.01), end);
  // Without a Gauss-Markov part the current is the constant.
  OceanCurrent constant(CurrentSpec{Vec3(0.1, 0.2, 0.0), 0.0, 60.0}, 1, 0.01);
  EXPECT_EQ(constant.At(3.0), Vec3(0.1, 0.2, 0.0));
}

}  // namespace
}  // namespace auvsim
