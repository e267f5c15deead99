// The autopilot on the REMUS 100's propeller and fins, in whole runs of the in-process engine:
// a lone vehicle asked for a constant speed, heading and depth within the fins' reach settles
// on them with zero steady error (integral action) and without weaving; the paper's prism
// forms and holds within 2 m on an ideal link, every ask within what the actuators give.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "common/config/config.hpp"
#include "common/engine/engine.hpp"
#include "common/experiments/metrics.hpp"
#include "common/model/agent.hpp"

namespace auvsim {
namespace {

std::string Src(const std::string& rel) { return std::string(AUVSIM_SOURCE_DIR "/") + rel; }

/// Sign changes of `v` beyond +-band (a hysteresis: dithering inside the band is not weaving).
int SignChanges(const std::vector<double>& v, double band) {
  int changes = 0, sign = 0;
  for (double x : v) {
    const int s = x > band ? 1 : (x < -band ? -1 : 0);
    if (s != 0 && sign != 0 && s != sign) ++changes;
    if (s != 0) sign = s;
  }
  return changes;
}

/// One REMUS 100 on a straight line at `speed` along heading 30 deg, 10 m down, starting on it
/// at rest: the autopilot alone.
Scenario Lone(double speed) {
  const double psi = 30.0 * std::numbers::pi / 180.0;
  const std::string text =
      "name: lone\nduration_s: 300\nstep_ms: 10\nvehicle_file: ../vehicles/remus100.yaml\n"
      "controller: {law: autopilot}\nactuators: {model: propeller_fins}\n"
      "leader_trajectory: {type: line, origin_m: [0, 0, 10], velocity_mps: [" +
      std::to_string(speed * std::cos(psi)) + ", " + std::to_string(speed * std::sin(psi)) +
      ", 0]}\ncommunication: {mode: continuous}\n"
      "vehicles:\n  - id: 1\n    initial: {position_m: [0, 0, 10], euler_deg: [0, 0, 30]}\n";
  return ParseScenario(text, "lone.yaml", Src("deploy/scenarios"));
}

// Integral action on speed, heading and depth: on a constant command the steady error is zero
// (the closed form of a type-1 loop), here to 1 mm/s, 0.05 deg and 1 cm after 300 s, and the
// fins stop moving from side to side.
TEST(AutopilotScenario, ConstantSpeedHeadingDepthWithZeroSteadyError) {
  for (const double speed : {1.5, 1.8}) {
    const Scenario sc = Lone(speed);
    VehicleAgent agent(sc, sc.vehicles[0], MakeTrajectory(sc.leader_trajectory));
    ASSERT_NE(agent.autopilot(), nullptr);
    AgentVector x = agent.InitialState();
    const auto none = [](double) { return Vec3::Zero(); };
    std::vector<double> rudder, planes;
    const long steps = std::lround(sc.duration_s / sc.step_s);
    for (long k = 0; k < steps; ++k) {
      Rk4Step(agent, static_cast<double>(k) * sc.step_s, sc.step_s, x, none);
      if (static_cast<double>(k) * sc.step_s >= 120.0) {
        rudder.push_back(agent.actuators().state().delta_r);
        planes.push_back(agent.actuators().state().delta_s -
                         agent.autopilot()->TrimAt(speed).delta_s);
      }
    }
    const double t_end = sc.duration_s;
    const PlantState plant = UnpackPlant(x);
    const AutopilotOutput o = agent.autopilot()->Control(
        plant, plant.q_NB.toRotationMatrix(), MakeTrajectory(sc.leader_trajectory)->Eval(t_end),
        agent.autopilot_memory());
    EXPECT_LT(std::abs(o.speed_error), 1e-3) << speed;
    EXPECT_LT(std::abs(o.heading_error), 0.05 * std::numbers::pi / 180.0) << speed;
    EXPECT_LT(std::abs(o.depth_error), 0.01) << speed;
    // 0.1 deg: far below the 13.6 deg limit; a weaving loop crosses it every few seconds.
    const double band = 0.1 * std::numbers::pi / 180.0;
    EXPECT_LE(SignChanges(rudder, band), 2) << speed;
    EXPECT_LE(SignChanges(planes, band), 2) << speed;
  }
}

// The paper's formation (realistic_prism: Section IV's offsets and starts, a 1.5 m/s mission)
// forms on real actuators: after the transient every pair stays within 2 m, no command asks
// more than the actuators give at the row's speed, and the fins do not weave (at most 2 sign
// changes a minute beyond 1 % of their authority, per vehicle).
TEST(AutopilotScenario, RealisticPrismFormsWithinTheActuators) {
  const Scenario sc = LoadScenario(Src("deploy/scenarios/realistic_prism.yaml"));
  EngineOptions o;
  o.profile = ResolveScenarioChannel(sc);
  const RunRecord rec = Engine(sc, o).Run();
  const RunMetrics m = ComputeMetrics(sc, rec);
  EXPECT_LT(m.worst_pair_max, 2.0);
  EXPECT_LT(m.leader_rms, 0.5);
  const FinParams& fins = sc.vehicle.actuators.fins;
  for (std::size_t i = 0; i < sc.vehicles.size(); ++i) {
    std::vector<double> yaw, pitch;
    for (std::size_t k = 0; k < rec.rows.size(); ++k) {
      const TruthRow& r = rec.rows[k][i];
      const double reach = std::abs(fins.Nuudr) * r.nu(0) * r.nu(0) * fins.deflection_limit;
      ASSERT_LE(std::abs(r.u(2)), reach * (1.0 + 1e-9) + 1e-12) << "vehicle " << i << " row " << k;
      ASSERT_LE(r.u(0), sc.vehicle.actuators.propeller.max_thrust_n);
      if (rec.t[k] >= sc.metrics.transient_s) {
        yaw.push_back(r.u(2));
        pitch.push_back(r.u(1));
      }
    }
    // The planes hold a trim moment: their weaving is about its mean.
    double mean = 0.0;
    for (double v : pitch) mean += v / static_cast<double>(pitch.size());
    for (double& v : pitch) v -= mean;
    const double minutes = (sc.duration_s - sc.metrics.transient_s) / 60.0;
    const double band = 0.01 * std::abs(fins.Nuudr) * 2.25 * fins.deflection_limit;
    EXPECT_LE(SignChanges(yaw, band), 2.0 * minutes) << "vehicle " << sc.vehicles[i].id;
    EXPECT_LE(SignChanges(pitch, band), 2.0 * minutes) << "vehicle " << sc.vehicles[i].id;
  }
}

}  // namespace
}  // namespace auvsim
