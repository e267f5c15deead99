// Both engines run the same effects: the in-process engine and the distributed agent's step
// (Rk4Step over the same VehicleAgent, agents/agent_node.cpp) give the same states bit for
// bit with actuators, current and navigation error on; the same seed gives the same run, and
// another seed another one; the paper scenarios are untouched by the new code.
#include <gtest/gtest.h>

#include "common/config/config.hpp"
#include "common/engine/engine.hpp"
#include "common/model/agent.hpp"

namespace auvsim {
namespace {

Scenario Load(const char* name) {
  return LoadScenario(std::string(AUVSIM_SOURCE_DIR "/deploy/scenarios/") + name + ".yaml");
}

/// The scenario's channel resolved, as the commands pass it (the engine reads no files).
EngineOptions Resolved(const Scenario& sc) {
  EngineOptions o;
  o.profile = ResolveScenarioChannel(sc);
  return o;
}

Scenario AllEffects() {
  Scenario sc = Load("realistic_circle");
  sc.duration_s = 30.0;
  return sc;
}

TEST(RealismEngine, SameSeedSameRunOtherSeedOtherRun) {
  const Scenario sc = AllEffects();
  const RunRecord a = Engine(sc, Resolved(sc)).Run(), b = Engine(sc, Resolved(sc)).Run();
  ASSERT_EQ(a.rows.size(), b.rows.size());
  for (std::size_t k = 0; k < a.rows.size(); ++k) {
    for (std::size_t i = 0; i < a.ids.size(); ++i) {
      ASSERT_EQ(a.rows[k][i].p_N, b.rows[k][i].p_N);
      ASSERT_EQ(a.rows[k][i].p_estimate, b.rows[k][i].p_estimate);
      ASSERT_EQ(a.rows[k][i].u_delivered, b.rows[k][i].u_delivered);
    }
  }
  Scenario other = sc;
  other.seed = sc.seed + 1;
  const RunRecord c = Engine(other, Resolved(other)).Run();
  EXPECT_NE(a.rows.back()[0].p_estimate, c.rows.back()[0].p_estimate);
}

// The global leader depends on nobody: stepping its agent alone the way auv_agent does must
// give exactly the engine's trajectory, with every effect on.
TEST(RealismEngine, AgentProcessStepEqualsTheEngine) {
  const Scenario sc = AllEffects();
  Engine engine(sc, Resolved(sc));
  const VehicleSpec& spec = sc.GlobalLeader();
  VehicleAgent agent(sc, spec, MakeTrajectory(sc.leader_trajectory));
  AgentVector x = agent.InitialState();
  const auto no_leader = [](double) { return Vec3::Zero(); };
  const long steps = std::lround(sc.duration_s / sc.step_s);
  for (long k = 0; k < steps; ++k) {
    Rk4Step(agent, static_cast<double>(k) * sc.step_s, sc.step_s, x, no_leader);
    engine.Step();
    ASSERT_EQ(x, engine.states()[0]) << "step " << k;
  }
  EXPECT_EQ(agent.PositionEstimate(x), engine.agent(0).PositionEstimate(engine.states()[0]));
  EXPECT_NE(agent.PositionEstimate(x), Vec3(x.segment<3>(0)));  // navigation error is on
  EXPECT_EQ(agent.actuators().state().thrust, engine.agent(0).actuators().state().thrust);
  // The scenario's leader flies the autopilot: its integrators are the engine's too.
  ASSERT_NE(agent.autopilot(), nullptr);
  EXPECT_EQ(agent.autopilot_memory().speed_i, engine.agent(0).autopilot_memory().speed_i);
  EXPECT_EQ(agent.autopilot_memory().heading_i, engine.agent(0).autopilot_memory().heading_i);
  EXPECT_EQ(agent.autopilot_memory().pitch_i, engine.agent(0).autopilot_memory().pitch_i);
  EXPECT_EQ(agent.autopilot_memory().drift_i, engine.agent(0).autopilot_memory().drift_i);
  EXPECT_EQ(agent.autopilot_memory().v_filtered, engine.agent(0).autopilot_memory().v_filtered);
}

// A follower flies the autopilot on what it received of its leader: stepped alone the way
// auv_agent steps it (Rk4Step, its leader from the LeaderInput, its virtual point held before
// the first sample), on the engine's own deliveries, it gives the engine's states bit for bit,
// with every effect on.
TEST(RealismEngine, FollowerAgentStepEqualsTheEngine) {
  const Scenario sc = AllEffects();
  Engine engine(sc, Resolved(sc));
  const std::size_t i = 1;
  const VehicleSpec& spec = sc.vehicles[i];
  ASSERT_TRUE(spec.leader.has_value());
  VehicleAgent agent(sc, spec, nullptr);
  ASSERT_NE(agent.autopilot(), nullptr);
  AgentVector x = agent.InitialState();
  const long steps = std::lround(sc.duration_s / sc.step_s);
  bool sampled = false;
  for (long k = 0; k < steps; ++k) {
    engine.Step();  // its exchange first: what arrived by t_k is what step k flies on
    const LeaderInput& in = engine.leader_input(i);
    sampled = sampled || in.has_sample();
    Rk4Step(agent, static_cast<double>(k) * sc.step_s, sc.step_s, x, [&](double t) {
      return in.has_sample() ? in.Estimate(t) : agent.NoInformationLeader(x);
    });
    ASSERT_EQ(x, engine.states()[i]) << "step " << k;
  }
  EXPECT_TRUE(sampled);
  EXPECT_EQ(agent.PositionEstimate(x), engine.agent(i).PositionEstimate(engine.states()[i]));
  EXPECT_EQ(agent.autopilot_memory().speed_i, engine.agent(i).autopilot_memory().speed_i);
  EXPECT_EQ(agent.autopilot_memory().heading_i, engine.agent(i).autopilot_memory().heading_i);
  EXPECT_EQ(agent.autopilot_memory().drift_i, engine.agent(i).autopilot_memory().drift_i);
  EXPECT_NE(agent.autopilot_memory().drift_i, Vec3::Zero());  // the circle's drift integral
  EXPECT_EQ(agent.autopilot_memory().v_filtered, engine.agent(i).autopilot_memory().v_filtered);
}

// The effects are off in the paper's scenarios: the ideal path computes what it always did,
// so delivered = asked and estimate = truth in every recorded row.
TEST(RealismEngine, PaperScenariosDeliverWhatIsAsked) {
  for (const char* name : {"paper_prism", "prism_forward"}) {
    Scenario sc = Load(name);
    sc.duration_s = 10.0;
    const RunRecord r = Engine(sc).Run();
    for (const auto& row : r.rows) {
      for (const TruthRow& t : row) {
        ASSERT_EQ(t.u_delivered, t.u) << name;
        ASSERT_EQ(t.p_estimate, t.p_N) << name;
      }
    }
  }
}

// A leader's broadcast is its estimate: in the continuous mode a follower's input is the
// leader's stage estimate, so the follower keeps its formation about the leader's estimate
// with its own: the estimated pair error is the one of the run without navigation error, and
// the true pair error is off from it by the two vehicles' relative navigation error.
TEST(RealismEngine, FollowersFollowTheLeadersEstimate) {
  Scenario exact = Load("prism_forward");
  exact.duration_s = 60.0;
  Scenario sc = exact;
  sc.navigation.model = NavigationSpec::Model::kDeadReckoning;
  sc.navigation.bias_sigma_mps = 0.05;
  const RunRecord r0 = Engine(exact).Run(), r = Engine(sc).Run();
  const Vec3 d = sc.vehicles[1].offset_m;
  const Vec3 pair0 = r0.rows.back()[1].p_N - r0.rows.back()[0].p_N - d;
  const TruthRow& leader = r.rows.back()[0];
  const TruthRow& follower = r.rows.back()[1];
  const Vec3 relative_error =
      (leader.p_estimate - leader.p_N) - (follower.p_estimate - follower.p_N);
  ASSERT_GT(relative_error.norm(), 1.0);  // 60 s of two different biases
  const Vec3 pair_est = follower.p_estimate - leader.p_estimate - d;
  const Vec3 pair = follower.p_N - leader.p_N - d;
  // 0.2 m: the lag of (21)-(22) changes a little with the leader's apparent speed (its true
  // speed plus its drift rate, 0.05 m/s here).
  EXPECT_LT((pair_est - pair0).norm(), 0.2);
  EXPECT_LT((pair - (pair0 + relative_error)).norm(), 0.2);
}

}  // namespace
}  // namespace auvsim
