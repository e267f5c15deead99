// The sweep's effect axes: range checks, what each does to a run's scenario (the helix keeps
// its start point when its turn rate changes), the baseline channel from a profile, and one
// small real sweep over the current with hold and predict.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "common/config/config.hpp"
#include "common/experiments/sweep.hpp"

namespace auvsim::sweep {
namespace {

Scenario Load(const char* name) {
  return LoadScenario(std::string(AUVSIM_SOURCE_DIR "/deploy/scenarios/") + name + ".yaml");
}

SweepSpec OneAxis(Axis axis, std::vector<double> values) {
  SweepSpec spec;
  spec.axes.push_back({axis, std::move(values)});
  return spec;
}

TEST(SweepEffects, RangeChecksNameTheOption) {
  const Scenario line = Load("prism_forward");
  const auto fails = [&](Axis axis, double v, const Scenario& sc, const char* fragment) {
    try {
      MakeBaseline(sc, OneAxis(axis, {v}));
    } catch (const SweepError& e) {
      EXPECT_EQ(e.option(), AxisOption(axis));
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
      return;
    }
    ADD_FAILURE() << AxisName(axis) << " " << v << " accepted";
  };
  fails(Axis::kCurrentMps, -0.1, line, "negative");
  fails(Axis::kNavDriftMps, -0.1, line, "negative");
  fails(Axis::kActuatorScale, 0.0, line, "> 0");
  fails(Axis::kTurnRateDps, 2.0, line, "straight line");
  fails(Axis::kTurnRateDps, -1.0, Load("realistic_circle"), "> 0");
  EXPECT_NO_THROW(MakeBaseline(Load("realistic_circle"), OneAxis(Axis::kTurnRateDps, {2.0})));
}

TEST(SweepEffects, ApplyEachEffect) {
  Scenario sc = Load("realistic_helix");
  const TrajectoryPoint start = MakeTrajectory(sc.leader_trajectory)->Eval(0.0);
  PointParams p;
  p.current_mps = 0.25;
  p.nav_drift_mps = 0.02;
  p.actuator_scale = 2.0;
  p.turn_rate_dps = 4.0;
  const double fin = sc.vehicle.actuators.fins.Muuds;
  const double thrust = sc.vehicle.actuators.propeller.max_thrust_n;
  ApplyEffects(p, sc);
  EXPECT_EQ(sc.current.velocity_mps, Vec3(0.0, 0.25, 0.0));
  EXPECT_EQ(sc.navigation.model, NavigationSpec::Model::kDeadReckoning);
  EXPECT_EQ(sc.navigation.bias_sigma_mps, 0.02);
  EXPECT_EQ(sc.actuators.model, ActuatorSpec::Model::kPropellerFins);
  EXPECT_EQ(sc.vehicle.actuators.fins.Muuds, 2.0 * fin);
  EXPECT_EQ(sc.vehicle.actuators.propeller.max_thrust_n, 2.0 * thrust);
  const double omega = 4.0 * std::numbers::pi / 180.0;
  EXPECT_NEAR(sc.leader_trajectory.radius_m, sc.leader_trajectory.speed_mps / omega, 1e-12);
  const auto traj = MakeTrajectory(sc.leader_trajectory);
  EXPECT_LT((traj->Eval(0.0).p - start.p).norm(), 1e-9);
  EXPECT_LT((traj->Eval(0.0).v - start.v).norm(), 1e-9);
  EXPECT_NEAR(traj->Eval(3.0).a.head<2>().norm(), sc.leader_trajectory.speed_mps * omega, 1e-9);
}

TEST(SweepEffects, BaselineChannelFromAProfile) {
  SweepSpec spec = OneAxis(Axis::kLoss, {0.0, 0.2});
  spec.link_profile = "nominal";
  const Baseline b = MakeBaseline(Load("realistic_circle"), spec);
  EXPECT_EQ(b.profile.name, "nominal");
  PointParams none;
  const channel::LinkProfile same = MakeProfile(none, 0.3, b.profile);
  EXPECT_EQ(same.latency_s, b.profile.latency_s);
  EXPECT_EQ(same.loss.probability, b.profile.loss.probability);
  PointParams lossy;
  lossy.loss = 0.2;
  EXPECT_EQ(MakeProfile(lossy, 0.3, b.profile).loss.probability, 0.2);
  spec.link_profile = "no_such_profile";
  EXPECT_THROW(MakeBaseline(Load("realistic_circle"), spec), SweepError);
}

TEST(SweepEffects, SmallCurrentSweepRunsAndRecordsTheAxis) {
  SweepSpec spec = OneAxis(Axis::kCurrentMps, {0.0, 0.3});
  spec.duration_s = 40.0;
  Scenario sc = Load("prism_forward");
  sc.metrics.transient_s = 20.0;
  const Baseline base = MakeBaseline(sc, spec);
  const std::vector<SweepPoint> points = BuildPoints(spec, base.period_s);
  ASSERT_EQ(points.size(), 2U);
  std::vector<RunResult> results;
  for (const Job& j : MakeJobs(points.size(), spec.policies.size(), spec.seeds)) {
    results.push_back(RunOne(base, spec, points, j));
  }
  ASSERT_EQ(results.size(), 4U);
  for (const RunResult& r : results) EXPECT_TRUE(r.error.empty()) << r.error;
  // The current moves the formation: the worst pair error changes with it.
  EXPECT_NE(results[0].worst_pair_rms, results[2].worst_pair_rms);
  const std::string csv = ToCsv(spec, points, results);
  EXPECT_NE(csv.find("current_mps,nav_drift_mps,actuator_scale,turn_rate_dps\n"),
            std::string::npos);
  EXPECT_NE(csv.find("current_mps,0.3,hold"), std::string::npos) << csv;
}

}  // namespace
}  // namespace auvsim::sweep
