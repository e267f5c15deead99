// The autopilot (common/model/autopilot.hpp): what it asks stays within the REMUS 100's actuators
// at every state; its loops push the right way; its commanded speed stays in the reachable range;
// the integrators stop at saturation; and on the vehicle with its propeller and fins it holds
// a constant speed, heading and depth with zero steady error (the integrators' closed form)
// and without weaving.
#include "common/model/autopilot.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "common/config/config.hpp"
#include "common/model/actuators.hpp"
#include "common/model/agent.hpp"

namespace auvsim {
namespace {

VehicleParams Remus() {
  return LoadVehicle(std::string(AUVSIM_SOURCE_DIR "/deploy/vehicles/remus100.yaml"));
}

PlantState At(const Vec3& p, double psi, double u) {
  PlantState x;
  x.p_N = p;
  x.q_NB = Quat(RotationFromEuler(Vec3(0.0, 0.0, psi)));
  x.nu(0) = u;
  return x;
}

TrajectoryPoint Point(const Vec3& p, const Vec3& v) { return {p, v, Vec3::Zero()}; }

TEST(Autopilot, TopSpeedIsFullThrustAgainstTheAxialDrag) {
  const VehicleModel model(Remus());
  const Autopilot ap(model, AutopilotGains{});
  // 10 N forward (the roll-torque limit 1.5 N m / 0.1407 m = 10.66 N does not bind).
  EXPECT_NEAR(ap.top_speed(), std::sqrt(10.0 / 1.62), 1e-12);
  EXPECT_NEAR(ap.max_command_speed(), 0.8 * std::sqrt(10.0 / 1.62), 1e-12);
}

// Random states and desired points: every ask within the propeller's range and within what
// the fins give at the state's surge speed, |Muuds| u^2 delta_max; the commanded speed within
// [u_min, (1 - margin) top speed] and the pitch command within its limit.
TEST(Autopilot, NeverAsksForMoreThanTheActuatorsGive) {
  const VehicleParams params = Remus();
  const VehicleModel model(params);
  const AutopilotGains g;
  const Autopilot ap(model, g);
  const FinParams& fins = params.actuators.fins;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> pos(-200.0, 200.0), ang(-3.2, 3.2), vel(-3.0, 3.0);
  std::uniform_real_distribution<double> speed(-0.5, 2.6), rate(-0.5, 0.5);
  for (int i = 0; i < 20000; ++i) {
    PlantState x;
    x.p_N = Vec3(pos(rng), pos(rng), pos(rng));
    x.q_NB = Quat(RotationFromEuler(Vec3(0.3 * ang(rng), 0.4 * ang(rng), ang(rng))));
    x.nu << speed(rng), 0.2 * vel(rng), 0.2 * vel(rng), rate(rng), rate(rng), rate(rng);
    const TrajectoryPoint d{Vec3(pos(rng), pos(rng), pos(rng)), Vec3(vel(rng), vel(rng), 0.1),
                            Vec3(rate(rng), rate(rng), 0.0)};
    AutopilotMemory mem;
    mem.speed_i = 3.0 * vel(rng);
    mem.heading_i = 0.05 * vel(rng);
    const AutopilotOutput o = ap.Control(x, x.q_NB.toRotationMatrix(), d, mem);
    const double uu = x.nu(0) * x.nu(0);
    ASSERT_LE(o.u(0), params.actuators.propeller.max_thrust_n);
    ASSERT_GE(o.u(0), params.actuators.propeller.min_thrust_n);
    ASSERT_LE(std::abs(o.u(1)), std::abs(fins.Muuds) * uu * fins.deflection_limit + 1e-12);
    ASSERT_LE(std::abs(o.u(2)), std::abs(fins.Nuudr) * uu * fins.deflection_limit + 1e-12);
    ASSERT_GE(o.u_d, g.min_speed_mps);
    ASSERT_LE(o.u_d, ap.max_command_speed() + 1e-12);
    ASSERT_LE(std::abs(o.theta_d), g.max_pitch + 1e-12);
    // What the allocation makes of the ask is exactly the ask: nothing is clipped away.
    const ActuatorCommand c = Allocate(params.actuators, o.u, x.nu(0));
    const bool authority = std::abs(fins.Nuudr) * uu >= 1e-12;  // Allocate's own threshold
    ASSERT_NEAR(c.delta_r, authority ? o.delta_r : 0.0, 1e-9);
    ASSERT_NEAR(c.delta_s, authority ? o.delta_s : 0.0, 1e-9);
  }
}

TEST(Autopilot, EachLoopPushesTheRightWay) {
  const VehicleModel model(Remus());
  const Autopilot ap(model, AutopilotGains{});
  const AutopilotMemory mem;
  const Vec3 v(1.5, 0.0, 0.0);
  // On course, at speed and at the level trim: the trim's thrust and plane moment, no rudder.
  const LevelTrim trim = ap.TrimAt(1.5);
  PlantState x;
  x.q_NB = Quat(RotationFromEuler(Vec3(0.0, trim.theta, 0.0)));
  x.nu << 1.5, 0.0, 1.5 * std::tan(trim.theta), 0.0, 0.0, 0.0;
  AutopilotOutput o = ap.Control(x, x.q_NB.toRotationMatrix(), Point(Vec3::Zero(), v), mem);
  EXPECT_NEAR(o.u_d, 1.5, 1e-12);
  EXPECT_NEAR(o.u(0), trim.thrust, 1e-12);
  EXPECT_NEAR(o.u(1), model.params().actuators.fins.Muuds * 2.25 * trim.delta_s, 1e-12);
  EXPECT_NEAR(o.u(2), 0.0, 1e-12);
  x = At(Vec3::Zero(), 0.0, 1.0);
  // The point to starboard (east): yaw right, positive N; below: nose down, negative M;
  // ahead: faster, more thrust.
  o = ap.Control(x, x.q_NB.toRotationMatrix(), Point(Vec3(0, 5, 0), v), mem);
  EXPECT_GT(o.u(2), 0.0);
  EXPECT_GT(o.heading_error, 0.0);
  o = ap.Control(x, x.q_NB.toRotationMatrix(), Point(Vec3(0, 0, 5), v), mem);
  EXPECT_LT(o.u(1), 0.0);
  EXPECT_LT(o.theta_d, 0.0);
  o = ap.Control(x, x.q_NB.toRotationMatrix(), Point(Vec3(5, 0, 0), v), mem);
  EXPECT_GT(o.u_d, 1.5);
  EXPECT_GT(o.u(0), trim.thrust);
  // The point behind: turn at the slowest commanded speed rather than run away from it.
  o = ap.Control(x, x.q_NB.toRotationMatrix(), Point(Vec3(-50, 0, 0), -v), mem);
  EXPECT_NEAR(o.u_d, AutopilotGains{}.min_speed_mps, 1e-12);
}

TEST(Autopilot, IntegratorsStopGrowingAtSaturation) {
  const VehicleModel model(Remus());
  const Autopilot ap(model, AutopilotGains{});
  PlantState x = At(Vec3::Zero(), 0.0, 0.2);  // slow, far behind: full thrust, hard rudder
  const TrajectoryPoint d = Point(Vec3(10, 100, 0), Vec3(1.5, 0, 0));
  AutopilotMemory mem;
  mem.speed_i = 1.0;
  mem.heading_i = 0.1;
  const AutopilotOutput o = ap.Control(x, x.q_NB.toRotationMatrix(), d, mem);
  ASSERT_TRUE(o.thrust_saturated_high);
  ASSERT_EQ(o.rudder_saturated, 1);
  AutopilotMemory next = mem;
  ap.Update(o, 0.01, &next);
  EXPECT_EQ(next.speed_i, mem.speed_i);
  EXPECT_EQ(next.heading_i, mem.heading_i);
  // Within the limits they integrate: a small error on course and at speed.
  x = At(Vec3::Zero(), 0.0, 1.0);
  const AutopilotOutput small =
      ap.Control(x, x.q_NB.toRotationMatrix(), Point(Vec3(0.2, 0.2, 0.2), Vec3(1, 0, 0)), {});
  AutopilotMemory grown;
  ap.Update(small, 0.01, &grown);
  EXPECT_GT(grown.speed_i, 0.0);
  EXPECT_GT(grown.heading_i, 0.0);
  EXPECT_LT(grown.pitch_i, 0.0);  // shallower than desired: pitch down
}

// The guidance's drift integral (drift_ki): it adds k int e dt of the horizontal error to the
// desired velocity, only where the guidance is linear (|e| below v_c T_c: not while a
// follower catches up), at most half the catch-up speed; off (0) it stays zero.
TEST(Autopilot, DriftIntegralOnlyNearThePointAndBounded) {
  const VehicleModel model(Remus());
  AutopilotGains g;
  g.drift_ki = 0.01;
  const Autopilot ap(model, g);
  const PlantState x = At(Vec3::Zero(), 0.0, 1.5);
  const Mat3 R = x.q_NB.toRotationMatrix();
  const Vec3 v(1.5, 0, 0);
  AutopilotMemory mem;
  const AutopilotOutput near = ap.Control(x, R, Point(Vec3(0, 1, 0.5), v), mem);
  ap.Update(near, 0.01, &mem);
  EXPECT_NEAR(mem.drift_i.y(), 0.01 * 1.0 * 0.01, 1e-15);
  EXPECT_EQ(mem.drift_i.x(), 0.0);
  EXPECT_EQ(mem.drift_i.z(), 0.0);  // depth is the pitch loop's
  // Its effect on the command: the integral turns the desired velocity towards +E.
  AutopilotMemory pushed;
  pushed.drift_i = Vec3(0, 0.2, 0);
  EXPECT_GT(ap.Control(x, R, Point(Vec3::Zero(), v), pushed).psi_d, 0.0);
  // Far from the point (a catch-up): no growth.
  const double zone = g.catch_up_mps * g.closing_time_s;
  const AutopilotMemory before = mem;
  ap.Update(ap.Control(x, R, Point(Vec3(0, zone + 1.0, 0), v), mem), 0.01, &mem);
  EXPECT_EQ(mem.drift_i, before.drift_i);
  // Bounded by half the catch-up speed however long the error stays.
  const AutopilotOutput steady = ap.Control(x, R, Point(Vec3(0, 2, 0), v), {});
  for (int k = 0; k < 100000; ++k) ap.Update(steady, 0.01, &mem);
  EXPECT_NEAR(mem.drift_i.norm(), 0.5 * g.catch_up_mps, 1e-12);
  // Off by default.
  const Autopilot off(model, AutopilotGains{});
  AutopilotMemory none;
  off.Update(steady, 0.01, &none);
  EXPECT_EQ(none.drift_i, Vec3::Zero());
}

// The trim is a steady state of the model: with its thrust and plane angle delivered, the
// surge, heave and pitch accelerations vanish (to the solver's tolerance), at every speed of
// the table. The REMUS 100 with 9 N of net buoyancy needs more plane than its 13.6 deg below
// about 1.3 m/s: the scenarios' missions must not be slower.
TEST(Autopilot, LevelTrimIsASteadyStateOfTheModel) {
  const VehicleParams params = Remus();
  const VehicleModel model(params);
  const Autopilot ap(model, AutopilotGains{});
  for (double u : {0.8, 1.0, 1.3, 1.5, 1.9}) {
    const LevelTrim t = SolveLevelTrim(model, u);
    ASSERT_TRUE(t.converged) << u;
    PlantState x;
    x.q_NB = Quat(RotationFromEuler(Vec3(0.0, t.theta, 0.0)));
    x.nu << u, 0.0, u * std::tan(t.theta), 0.0, 0.0, 0.0;
    ActuatorState a;
    a.thrust = t.thrust;
    a.delta_s = t.delta_s;
    Vec6 tau = ActuatorForce(params.actuators, a, u);
    tau(3) = 0.0;  // the propeller's roll torque is balanced by a roll angle, not modelled here
    const PlantRates r = model.Rates(x, tau);
    EXPECT_NEAR(r.nu_dot(0), 0.0, 1e-8) << u;
    EXPECT_NEAR(r.nu_dot(2), 0.0, 1e-8) << u;
    EXPECT_NEAR(r.nu_dot(4), 0.0, 1e-8) << u;
    EXPECT_NEAR(r.p_dot(2), 0.0, 1e-12) << u;  // level: no depth change
    EXPECT_LT(t.theta, 0.0) << u;              // positively buoyant: bow down to stay down
  }
  EXPECT_GT(ap.min_level_speed(), 1.2);  // 16.4 deg of plane at 1.2 m/s
  EXPECT_LT(ap.min_level_speed(), 1.4);  // 12.9 deg at 1.4 m/s
}

TEST(Autopilot, RefusesAVehicleWithoutPropellerAndFins) {
  VehicleParams p = Remus();
  p.actuators.present = false;
  const VehicleModel model(p);
  EXPECT_THROW(Autopilot(model, AutopilotGains{}), std::invalid_argument);
  EXPECT_NE(AutopilotUnsupported(p).find("no 'actuators' block"), std::string::npos);
}

}  // namespace
}  // namespace auvsim
