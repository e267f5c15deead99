// Actuators: the limits are never exceeded, the rate limits hold, the allocation gives back
// the asked tau when it is reachable, the first-order thrust response, the per-axis
// saturation, and a whole run with the REMUS 100's propeller and fins.
#include "common/model/actuators.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "common/base/rng.hpp"
#include "common/config/config.hpp"
#include "common/engine/engine.hpp"
#include "common/model/controller.hpp"

namespace auvsim {
namespace {

ActuatorParams Remus() {
  return LoadVehicle(AUVSIM_SOURCE_DIR "/deploy/vehicles/remus100.yaml").actuators;
}

// Slack for comparisons against a limit: the limits are applied by min/max, exactly.
constexpr double kExact = 0.0;

TEST(Actuators, VehicleFileHasPresteroValues) {
  const ActuatorParams a = Remus();
  ASSERT_TRUE(a.present);
  EXPECT_NEAR(a.fins.deflection_limit, 13.6 * std::numbers::pi / 180.0, 1e-15);
  EXPECT_EQ(a.fins.Muuds, -6.15);
  EXPECT_EQ(a.fins.Nuudr, -6.15);
  EXPECT_NEAR(a.propeller.roll_torque_per_thrust_m, -0.543 / 3.86, 1e-4);
}

TEST(Actuators, LimitsAndRateLimitsHoldForRandomCommands) {
  const ActuatorParams a = Remus();
  const Eigen::Vector2d range = ThrustRange(a.propeller);
  channel::Rng rng(7);
  ActuatorState x;
  const double dt = 0.01;
  for (int k = 0; k < 200000; ++k) {
    // Commands far beyond every limit, and speeds from tail-first to fast.
    const Vec3 asked(channel::Uniform(rng, -1e5, 1e5), channel::Uniform(rng, -1e5, 1e5),
                     channel::Uniform(rng, -1e5, 1e5));
    const double u = channel::Uniform(rng, -2.0, 3.0);
    const ActuatorCommand c = Allocate(a, asked, u);
    const ActuatorState next = StepActuators(a, x, c, dt);
    ASSERT_LE(next.thrust, range(1) + kExact);
    ASSERT_GE(next.thrust, range(0) - kExact);
    ASSERT_LE(std::abs(next.delta_s), a.fins.deflection_limit + kExact);
    ASSERT_LE(std::abs(next.delta_r), a.fins.deflection_limit + kExact);
    // The rate limit, with the rounding of one subtraction.
    ASSERT_LE(std::abs(next.delta_s - x.delta_s), a.fins.rate_limit * dt * (1 + 1e-12));
    ASSERT_LE(std::abs(next.delta_r - x.delta_r), a.fins.rate_limit * dt * (1 + 1e-12));
    const Vec6 tau = ActuatorForce(a, next, u);
    ASSERT_LE(std::abs(tau(3)), a.propeller.max_torque_nm + 1e-12);
    x = next;
  }
}

TEST(Actuators, AllocationGivesBackTheAskedTauWhenReachable) {
  const ActuatorParams a = Remus();
  channel::Rng rng(11);
  for (int k = 0; k < 10000; ++k) {
    const double u = channel::Uniform(rng, 0.3, 2.5) * (k % 2 == 0 ? 1.0 : -1.0);
    const double fin_max = std::abs(a.fins.Muuds) * u * u * a.fins.deflection_limit;
    const Vec3 asked(channel::Uniform(rng, -4.0, 9.0), channel::Uniform(rng, -0.99, 0.99) * fin_max,
                     channel::Uniform(rng, -0.99, 0.99) * fin_max);
    const ActuatorCommand c = Allocate(a, asked, u);
    // At rest (the actuators where they were told to be), the force is the one asked.
    const Vec3 got = ControlAxes(ActuatorForce(a, c, u));
    ASSERT_NEAR(got(0), asked(0), 1e-12);
    ASSERT_NEAR(got(1), asked(1), 1e-12 * fin_max);
    ASSERT_NEAR(got(2), asked(2), 1e-12 * fin_max);
  }
}

TEST(Actuators, UnreachableAsksSaturateWithTheRightSign) {
  const ActuatorParams a = Remus();
  const ActuatorCommand c = Allocate(a, Vec3(1e4, 1e4, -1e4), 1.5);
  EXPECT_EQ(c.thrust, ThrustRange(a.propeller)(1));
  const Vec3 got = ControlAxes(ActuatorForce(a, c, 1.5));
  EXPECT_GT(got(1), 0.0);
  EXPECT_LT(got(2), 0.0);
  EXPECT_NEAR(std::abs(got(1)), 6.15 * 2.25 * a.fins.deflection_limit, 1e-12);
  // No flow, no fin authority: the deflection command stays 0.
  const ActuatorCommand still = Allocate(a, Vec3(0, 5, 5), 0.0);
  EXPECT_EQ(still.delta_s, 0.0);
  EXPECT_EQ(still.delta_r, 0.0);
}

TEST(Actuators, ThrustFollowsAFirstOrderResponse) {
  ActuatorParams a = Remus();
  ActuatorState x;
  const ActuatorCommand c{4.0, 0.0, 0.0};
  const double dt = 0.01;
  const long n = std::lround(a.propeller.time_constant_s / dt);
  for (long k = 0; k < n; ++k) x = StepActuators(a, x, c, dt);
  // After one time constant: 1 - 1/e of the step.
  EXPECT_NEAR(x.thrust, 4.0 * (1.0 - std::exp(-1.0)), 1e-9);
  a.propeller.time_constant_s = 0.0;  // instant
  EXPECT_EQ(StepActuators(a, ActuatorState{}, c, dt).thrust, 4.0);
}

TEST(Actuators, FinsReachTheirCommandAtTheRateLimit) {
  const ActuatorParams a = Remus();
  ActuatorState x;
  const ActuatorCommand c{0.0, a.fins.deflection_limit, -a.fins.deflection_limit};
  const double dt = 0.01;
  const double t_needed = a.fins.deflection_limit / a.fins.rate_limit;
  double t = 0.0;
  while (x.delta_s < a.fins.deflection_limit) {
    x = StepActuators(a, x, c, dt);
    t += dt;
    ASSERT_LT(t, 10.0);
  }
  EXPECT_NEAR(t, t_needed, dt + 1e-9);
  EXPECT_EQ(x.delta_r, -a.fins.deflection_limit);
}

TEST(Actuators, PerAxisSaturation) {
  const Vec3 lim(10.0, 3.0, 2.0);
  const Vec6 tau = SaturateAxes(lim, Vec3(25.0, -1.0, -7.0));
  EXPECT_EQ(ControlAxes(tau), Vec3(10.0, -1.0, -2.0));
  EXPECT_EQ(tau(1), 0.0);
  EXPECT_EQ(tau(2), 0.0);
  EXPECT_EQ(tau(3), 0.0);
}

// A whole run of the paper's formation and law on the REMUS 100's actuators: what is delivered
// never exceeds what the fins can give at the vehicle's speed, nor the thrust range, while
// what was asked does (the paper's start-up forces of 1e4 N).
TEST(Actuators, RealisticRunNeverExceedsTheLimits) {
  Scenario sc = LoadScenario(AUVSIM_SOURCE_DIR "/deploy/scenarios/realistic_prism.yaml");
  ASSERT_EQ(sc.actuators.model, ActuatorSpec::Model::kPropellerFins);
  for (VehicleSpec& v : sc.vehicles) v.law = ControlLaw::kPaper;  // the law that asks too much
  sc.duration_s = 60.0;
  const ActuatorParams& a = sc.vehicle.actuators;
  const Eigen::Vector2d range = ThrustRange(a.propeller);
  const RunRecord rec = Engine(sc).Run();
  double max_asked = 0.0;
  for (const auto& row : rec.rows) {
    for (const TruthRow& r : row) {
      const double u = r.nu(0);
      const double fin_max = std::abs(a.fins.Muuds) * u * u * a.fins.deflection_limit;
      ASSERT_LE(r.u_delivered(0), range(1));
      ASSERT_GE(r.u_delivered(0), range(0));
      ASSERT_LE(std::abs(r.u_delivered(1)), fin_max * (1 + 1e-12));
      ASSERT_LE(std::abs(r.u_delivered(2)), fin_max * (1 + 1e-12));
      max_asked = std::max(max_asked, r.u.cwiseAbs().maxCoeff());
    }
  }
  EXPECT_GT(max_asked, 100.0);  // the limits were in play
}

TEST(Actuators, OffDeliversNothing) {
  ActuatorModel m(ActuatorSpec{ActuatorSpec::Model::kOff}, Remus());
  EXPECT_EQ(m.Delivered(Vec3(100, 100, 100), 1.5), Vec6::Zero());
  ActuatorModel ideal(ActuatorSpec{}, Remus());
  EXPECT_EQ(ideal.Delivered(Vec3(1, 2, 3), 1.5), InputMap().transpose() * Vec3(1, 2, 3));
}

}  // namespace
}  // namespace auvsim
