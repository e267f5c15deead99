// FleetKernel against VehicleAgent::Evaluate: the same slope, bit for bit, on random states
// far from and near the paper's, for the global leader and followers, in full and part-full
// batches; the engine's runs the same with and without it (continuous and sampled exchange,
// batches of 8 and a mixed fleet); and which vehicles it refuses.
#include "common/model/fleet_kernel.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "common/config/config.hpp"
#include "common/engine/engine.hpp"
#include "common/experiments/scale_scenario.hpp"

namespace auvsim {
namespace {

Scenario Load(const char* name) {
  return LoadScenario(std::string(AUVSIM_SOURCE_DIR "/deploy/scenarios/") + name + ".yaml");
}

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

/// A state around the paper's: positions of tens of metres, any attitude (a quaternion of
/// any norm near 1), speeds up to a few m/s and rad/s, virtual states of a few metres; with
/// `wild` true every component spans orders of magnitude, so that saturated and unsaturated
/// tanh lanes and large forces all occur.
AgentVector RandomState(std::mt19937_64& g, bool wild) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> e(-6, 3);
  const auto r = [&](double scale) { return scale * u(g) * (wild ? std::pow(10.0, e(g)) : 1.0); };
  AgentVector x;
  for (int i = 0; i < 3; ++i) x(i) = r(30.0);
  for (int i = 3; i < 7; ++i) x(i) = u(g);
  x(3) += 1.5;  // a quaternion well away from zero
  for (int i = 7; i < 13; ++i) x(i) = r(2.0);
  for (int i = 13; i < 19; ++i) x(i) = r(5.0);
  return x;
}

/// Compares the kernel's slopes with Evaluate's for `trials` random batches of the
/// scenario's vehicles (the first `count` of them).
void ExpectSameSlopes(const Scenario& s, std::size_t count, int trials, bool wild) {
  auto trajectory = std::shared_ptr<const DesiredTrajectory>(MakeTrajectory(s.leader_trajectory));
  std::vector<std::unique_ptr<VehicleAgent>> agents;
  std::vector<const VehicleAgent*> ptrs;
  for (std::size_t i = 0; i < count; ++i) {
    agents.push_back(
        std::make_unique<VehicleAgent>(s, s.vehicles[i % s.vehicles.size()], trajectory));
    ptrs.push_back(agents.back().get());
  }
  FleetKernel kernel(ptrs);
  std::mt19937_64 g(20191);
  std::uniform_real_distribution<double> time(0.0, 200.0), u(-40.0, 40.0);
  std::vector<AgentVector> y(count), slope(count);
  std::vector<Vec3> leader(count);
  std::vector<const AgentVector*> yp(count);
  std::vector<AgentVector*> sp(count);
  int differing = 0;
  for (int trial = 0; trial < trials; ++trial) {
    const double t = time(g);
    for (std::size_t i = 0; i < count; ++i) {
      y[i] = RandomState(g, wild);
      leader[i] = Vec3(u(g), u(g), u(g));
      yp[i] = &y[i];
      sp[i] = &slope[i];
    }
    kernel.Slopes(t, yp.data(), leader.data(), sp.data());
    for (std::size_t i = 0; i < count; ++i) {
      const AgentVector ref = agents[i]->Evaluate(t, y[i], leader[i]).x_dot;
      for (int j = 0; j < kAgentStateSize; ++j) {
        if (SameBits(ref(j), slope[i](j))) continue;
        if (++differing <= 10) {
          ADD_FAILURE() << "trial " << trial << " vehicle " << agents[i]->id() << " x_dot(" << j
                        << "): kernel " << slope[i](j) << ", Evaluate " << ref(j);
        }
      }
    }
  }
  EXPECT_EQ(differing, 0);
}

TEST(FleetKernelTest, SameSlopesAsEvaluateBitForBit) {
  ExpectSameSlopes(Load("paper_prism"), 6, 3000, false);
  ExpectSameSlopes(Load("prism_forward"), 6, 3000, false);
}

TEST(FleetKernelTest, SameSlopesOverOrdersOfMagnitude) {
  ExpectSameSlopes(Load("paper_prism"), 6, 3000, true);
}

TEST(FleetKernelTest, FullAndSingleLaneBatches) {
  ExpectSameSlopes(Load("prism_forward"), 8, 500, false);  // vehicles repeat: 1..6, 1, 2
  ExpectSameSlopes(Load("prism_forward"), 1, 500, false);  // the global leader alone
}

TEST(FleetKernelTest, GainsThatDifferPerVehicle) {
  // lambda != mu (the second tanh), and other gains per vehicle, in one batch.
  Scenario s = Load("prism_forward");
  for (std::size_t i = 0; i < s.vehicles.size(); ++i) {
    VehicleSpec& v = s.vehicles[i];
    const double f = 1.0 + 0.1 * static_cast<double>(i);
    v.virtual_gains.mu = v.virtual_gains.lambda * f;
    v.virtual_gains.K *= f;
    v.tracking.k *= f;
    v.tracking.xi *= f;
    v.tracking.kappa *= f;
  }
  ExpectSameSlopes(s, 6, 1000, false);
}

/// Runs `s` with and without the kernel and expects every recorded number to be the same
/// bit for bit.
void ExpectSameRun(const Scenario& s) {
  EngineOptions off;
  off.fleet_kernel = false;
  const RunRecord a = Engine(s).Run(), b = Engine(s, off).Run();
  ASSERT_EQ(a.t.size(), b.t.size());
  ASSERT_FALSE(a.diverged);
  int differing = 0;
  const auto same = [&](const auto& x, const auto& y, std::size_t k, std::size_t i,
                        const char* what) {
    for (int j = 0; j < x.size(); ++j) {
      if (SameBits(x(j), y(j))) continue;
      if (++differing <= 10) {
        ADD_FAILURE() << s.name << " t = " << a.t[k] << " vehicle " << a.ids[i] << " " << what
                      << "(" << j << "): " << x(j) << " with the kernel, " << y(j) << " without";
      }
    }
  };
  for (std::size_t k = 0; k < a.t.size(); ++k) {
    for (std::size_t i = 0; i < a.ids.size(); ++i) {
      const TruthRow &x = a.rows[k][i], &y = b.rows[k][i];
      same(x.p_N, y.p_N, k, i, "p_N");
      same(x.euler, y.euler, k, i, "euler");
      same(x.nu, y.nu, k, i, "nu");
      same(x.u, y.u, k, i, "u");
      same(x.p_desired, y.p_desired, k, i, "p_desired");
    }
  }
  EXPECT_EQ(differing, 0) << s.name;
}

TEST(FleetKernelTest, EngineRunsTheSameWithAndWithoutIt) {
  Scenario paper = Load("paper_prism");
  paper.duration_s = 30.0;
  ExpectSameRun(paper);
  // Sampled exchange at 2 Hz: the followers hold their leaders' samples.
  Scenario sampled = Load("prism_forward");
  sampled.duration_s = 30.0;
  sampled.communication.mode = CommunicationSpec::Mode::kSampled;
  sampled.communication.rate_hz = 2.0;
  ExpectSameRun(sampled);
}

TEST(FleetKernelTest, DivergenceIsReportedAtTheSameStepAsWithoutIt) {
  Scenario s = Load("prism_forward");
  s.step_s = 0.03;  // beyond RK4's stability limit
  s.duration_s = 20.0;
  EngineOptions off;
  off.fleet_kernel = false;
  const RunRecord a = Engine(s).Run(), b = Engine(s, off).Run();
  ASSERT_TRUE(a.diverged);
  EXPECT_EQ(a.failure, b.failure);
  EXPECT_EQ(a.t.size(), b.t.size());
}

TEST(FleetKernelTest, EngineRunsTheSameWithSeveralBatchesAndSingleVehicles) {
  // 20 vehicles: batches of 8, 8 and 3 with vehicle 5 evaluated alone (the backward
  // difference), which the kernel does not take.
  ScaleSpec spec;
  spec.vehicles = 20;
  spec.duration_s = 10.0;
  spec.exchange_hz = 10.0;
  Scenario s =
      MakeScaleScenario(spec, LoadVehicle(AUVSIM_SOURCE_DIR "/deploy/vehicles/remus100.yaml"));
  s.vehicles[4].tracking.nu_dot_d = NuDotDMode::kBackwardDifference;
  ExpectSameRun(s);
}

TEST(FleetKernelTest, RefusesVehiclesOffThePapersPath) {
  Scenario s = Load("prism_forward");
  s.vehicles[1].tracking.nu_dot_d = NuDotDMode::kBackwardDifference;
  auto trajectory = std::shared_ptr<const DesiredTrajectory>(MakeTrajectory(s.leader_trajectory));
  const VehicleAgent leader(s, s.vehicles[0], trajectory), other(s, s.vehicles[1], trajectory);
  EXPECT_TRUE(FleetKernel::Supports(leader));
  EXPECT_FALSE(FleetKernel::Supports(other));
  EXPECT_THROW(FleetKernel({&leader, &other}), std::invalid_argument);
  EXPECT_THROW(FleetKernel(std::vector<const VehicleAgent*>{}), std::invalid_argument);
  EXPECT_THROW(FleetKernel(std::vector<const VehicleAgent*>(9, &leader)), std::invalid_argument);
}

}  // namespace
}  // namespace auvsim
