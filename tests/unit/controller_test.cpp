// The paper's controllers: the leader's convergence (Section IV, Fig. 4), the followers'
// closed-form steady lag (docs/paper.md item 10), and the virtual trajectory equations.
#include "common/model/controller.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common/config/config.hpp"
#include "common/engine/engine.hpp"
#include "common/experiments/metrics.hpp"

namespace auvsim {
namespace {

Scenario Paper(const char* name = "paper_prism") {
  return LoadScenario(std::string(AUVSIM_SOURCE_DIR "/deploy/scenarios/") + name + ".yaml");
}

struct PaperRun {
  Scenario sc;
  RunRecord rec;
};

const PaperRun& PaperRunOnce(const char* name) {
  static std::map<std::string, PaperRun> cache;
  auto it = cache.find(name);
  if (it == cache.end()) {
    PaperRun r;
    r.sc = Paper(name);
    Engine e(r.sc);
    r.rec = e.Run();
    it = cache.emplace(name, std::move(r)).first;
  }
  return it->second;
}

TEST(VirtualTrajectoryTest, EquationsAtAKnownPoint) {
  VirtualTrajectoryGains k;  // Section IV: lambda = mu = [2, 1, 0.1], K = [50, 45, 40]
  VirtualTrajectoryState x;
  x.eps = Vec3(0.3, -0.2, 0.05);
  x.p_NV = Vec3(1.0, 2.0, 3.0);
  const Vec3 p_L(0.5, 1.0, 2.0), d(0.2, 0.3, 0.4);
  const VirtualTrajectoryRates r = VirtualTrajectoryDot(k, x, p_L, d);
  for (int i = 0; i < 3; ++i) {
    const double a1 = k.lambda(i) * std::tanh(x.eps(i) / k.lambda(i));
    const double a2 = k.mu(i) * std::tanh(x.eps(i) / k.mu(i));
    const double re = x.p_NV(i) - p_L(i) - d(i) + x.eps(i);
    const double eps_dot = -a1 - k.K(i) * re;
    EXPECT_DOUBLE_EQ(r.eps_dot(i), eps_dot);
    EXPECT_DOUBLE_EQ(r.v_v(i), a1 + a2);
    // (32): d/dt [lambda tanh(eps/lambda)] = eps_dot (1 - tanh^2(eps/lambda))
    const double t1 = std::tanh(x.eps(i) / k.lambda(i)), t2 = std::tanh(x.eps(i) / k.mu(i));
    EXPECT_NEAR(r.v_v_dot(i), eps_dot * (1 - t1 * t1) + eps_dot * (1 - t2 * t2), 1e-12);
  }
}

TEST(VirtualTrajectoryTest, SteadyLagClosedForm) {
  VirtualTrajectoryGains k;
  const Vec3 lag = SteadyVirtualLag(k, Vec3(1.0, 0.5, 0.0));
  // Per axis with lambda = mu: eps = lambda atanh(V / (2 lambda)), e_v = -(eps + V/(2k)).
  EXPECT_NEAR(lag(0), -(2.0 * std::atanh(0.25) + 0.5 / 50.0), 1e-9);
  EXPECT_NEAR(lag(1), -(1.0 * std::atanh(0.25) + 0.25 / 45.0), 1e-9);
  EXPECT_NEAR(lag(2), 0.0, 1e-12);
  // |V| at or above lambda + mu cannot be followed.
  EXPECT_TRUE(std::isnan(SteadyVirtualLag(k, Vec3(0.0, 0.0, 0.25))(2)));
}

TEST(TrackingControllerTest, RejectsZeroRhoAndSingularH) {
  const VehicleModel m(Paper().vehicle);
  TrackingGains g;
  g.rho_x_m = 0.0;
  EXPECT_THROW(TrackingController(m, g), std::invalid_argument);
  g.rho_x_m = 0.1;
  g.h.setZero();
  EXPECT_THROW(TrackingController(m, g), std::invalid_argument);
}

// The exact nu_dot_d closes the loop: along a closed-loop trajectory, the sliding surface
// obeys s_dot = -F (eq. 16-17) when s_dot is measured by finite differences of s.
TEST(TrackingControllerTest, ExactNuDotDGivesReachingLaw) {
  const Scenario sc = Paper("prism_forward");
  auto traj = std::shared_ptr<const DesiredTrajectory>(MakeTrajectory(sc.leader_trajectory));
  VehicleAgent agent(sc, sc.vehicles[0], traj);
  AgentVector x = agent.InitialState();
  const double dt = 1e-3;
  for (int k = 0; k < 3000; ++k) {
    Rk4Step(agent, k * dt, dt, x, [](double) { return Vec3::Zero(); });
  }
  const double t = 3.0, h = 1e-6;
  const AgentEval e0 = agent.Evaluate(t, x, Vec3::Zero());
  const AgentVector xp = x + h * e0.x_dot;
  const AgentEval e1 = agent.Evaluate(t + h, xp, Vec3::Zero());
  const Vec3 s_dot = (e1.control.s - e0.control.s) / h;
  const Vec3 F = 50.0 * (e0.control.s / 0.5).array().tanh().matrix();
  EXPECT_LT((s_dot + F).norm(), 1e-3 * (1.0 + F.norm()))
      << s_dot.transpose() << " / " << F.transpose();
}

// The desired rates of eq. (9) as the dense products P^-1 (-k sigma - E nu + J1^T eta1d_dot)
// would give them: the controller writes the products with P^-1 and E out (their fixed
// pattern), and must give the same doubles, bit for bit, for either sign of delta.
TEST(TrackingControllerTest, DesiredRatesEqualTheDenseProductsBitForBit) {
  const VehicleModel m(Paper().vehicle);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (double delta : {0.1, -0.1, 0.37}) {
    TrackingGains g;
    g.rho_x_m = delta;
    const TrackingController c(m, g);
    Mat3 Pinv;
    Pinv << 1.0, 0.0, 0.0, 0.0, 0.0, 1.0 / delta, 0.0, -1.0 / delta, 0.0;
    Mat36 E = Mat36::Zero();
    E(1, 1) = E(2, 2) = 1.0;
    for (int k = 0; k < 200; ++k) {
      PlantState x;
      x.p_N = Vec3(u(rng), u(rng), u(rng));
      x.q_NB = Quat(u(rng), u(rng), u(rng), u(rng)).normalized();
      for (int i = 0; i < 6; ++i) x.nu(i) = u(rng);
      TrajectoryPoint d{Vec3(u(rng), u(rng), u(rng)), Vec3(u(rng), u(rng), u(rng)),
                        Vec3(u(rng), u(rng), u(rng))};
      const Mat3 R = x.q_NB.toRotationMatrix();
      const Vec3 rho(delta, 0.0, 0.0);
      // As Control evaluates it (J1^T materialised) and as DesiredRates does (an expression).
      const Mat3 Rt = R.transpose();
      const Vec3 sigma = Rt * (x.p_N - d.p) - rho;
      const Vec3 dense = Pinv * (-g.k * sigma - E * x.nu + Rt * d.v);
      const Vec3 sigma_expr = R.transpose() * (x.p_N - d.p) - rho;
      const Vec3 dense_expr = Pinv * (-g.k * sigma_expr - E * x.nu + R.transpose() * d.v);
      const Vec3 y_d = c.Control(0.0, x, R, d, DesiredRateMemory{}).y_d;
      const Vec3 rates = c.DesiredRates(x, R, d);
      for (int i = 0; i < 3; ++i) {
        EXPECT_EQ(y_d(i), dense(i)) << "delta " << delta << " sample " << k << " row " << i;
        EXPECT_EQ(rates(i), dense_expr(i)) << "delta " << delta << " sample " << k << " row " << i;
      }
    }
  }
}

// Section IV, Fig. 4: the leader's error falls below 0.5 m in about 5 s and below 0.2 m within
// 10 s ("converges to zero at around 10 second"), then stays at |delta| = 0.1 m: the rho offset.
void CheckLeaderConvergence(const PaperRun& r) {
  const std::vector<Vec3> e = PairErrorSeries(r.sc, r.rec, 0);
  double last_above_05 = 0.0, last_above_02 = 0.0;
  for (std::size_t k = 0; k < e.size(); ++k) {
    if (e[k].norm() > 0.5) last_above_05 = r.rec.t[k];
    if (e[k].norm() > 0.2) last_above_02 = r.rec.t[k];
  }
  EXPECT_LT(last_above_05, 6.0);
  EXPECT_GT(last_above_05, 3.0);  // "about 5 s": it does take a few seconds
  EXPECT_LT(last_above_02, 10.0);
  for (std::size_t k = 0; k < e.size(); ++k) {
    if (r.rec.t[k] >= 20.0) {
      ASSERT_NEAR(e[k].norm(), 0.1, 2e-3) << "t = " << r.rec.t[k];
    }
  }
}

TEST(PaperScenarioTest, LeaderConvergesThenStaysAtRho) {
  CheckLeaderConvergence(PaperRunOnce("paper_prism"));
}
TEST(PaperScenarioTest, LeaderConvergesForwardVariant) {
  CheckLeaderConvergence(PaperRunOnce("prism_forward"));
}

// Each pair error settles to the closed-form lag of (21)-(22) plus the follower's own rho
// offset J1 rho (its tracked point is J1 rho away from its origin when sigma = 0), computed
// here from the formula and the recorded attitude, not copied from an output.
void CheckPairLags(const PaperRun& r) {
  const Vec3 V = r.sc.leader_trajectory.velocity_mps;
  for (std::size_t i = 1; i < r.rec.ids.size(); ++i) {
    const VehicleSpec& spec = *r.sc.Find(r.rec.ids[i]);
    const Vec3 lag = SteadyVirtualLag(spec.virtual_gains, V);
    const std::vector<Vec3> e = PairErrorSeries(r.sc, r.rec, i);
    for (std::size_t k = 0; k < e.size(); ++k) {
      if (r.rec.t[k] < 60.0) continue;
      const TruthRow& row = r.rec.rows[k][i];
      const Vec3 rho_N = RotationFromEuler(row.euler) * Vec3(spec.tracking.rho_x_m, 0, 0);
      // 5 mm: the residual of the inner loop (sigma is not exactly 0 and v, w not exactly 0).
      ASSERT_LT((e[k] - (lag + rho_N)).norm(), 5e-3)
          << "vehicle " << spec.id << " t = " << r.rec.t[k] << " e = " << e[k].transpose()
          << " expected " << (lag + rho_N).transpose();
    }
  }
}

TEST(PaperScenarioTest, PairErrorsSettleToClosedFormLag) {
  CheckPairLags(PaperRunOnce("paper_prism"));
}
TEST(PaperScenarioTest, PairErrorsSettleToClosedFormLagForward) {
  CheckPairLags(PaperRunOnce("prism_forward"));
}

// The prism forms: the shape error against the global leader is the sum of the pair lags
// along the chain (follower i's pair errors add up from the global leader down).
TEST(PaperScenarioTest, ShapeErrorIsSumOfPairLagsAlongChain) {
  const PaperRun& r = PaperRunOnce("paper_prism");
  for (std::size_t i = 1; i < r.rec.ids.size(); ++i) {
    const std::vector<Vec3> shape = ShapeErrorSeries(r.sc, r.rec, i);
    for (std::size_t k = 0; k < shape.size(); k += 50) {
      if (r.rec.t[k] < 60.0) continue;
      Vec3 sum = Vec3::Zero();
      for (const VehicleSpec* v = r.sc.Find(r.rec.ids[i]); v->leader; v = r.sc.Find(*v->leader)) {
        sum += PairErrorSeries(r.sc, r.rec, static_cast<std::size_t>(r.rec.IndexOf(v->id)))[k];
      }
      EXPECT_LT((shape[k] - sum).norm(), 1e-9);
      // and each pair contributes about 0.68 m: the error grows along the chain
      const int depth = static_cast<int>(i);  // the paper's topology is a chain 1-2-3-4-5-6
      EXPECT_NEAR(shape[k].norm(), depth * 0.68, depth * 0.03);
    }
  }
  // The prism: final positions relative to the leader match the offsets up to the lags.
  const std::size_t last = r.rec.t.size() - 1;
  const Vec3 p1 = r.rec.rows[last][0].p_N;
  // F3 three metres shallower; each of the 3 pairs above it adds the vertical part of its rho
  // offset (a pitched body axis: ~3.5 cm), hence the 0.15 m.
  EXPECT_NEAR(r.rec.rows[last][3].p_N.z() - p1.z(), -3.0, 0.15);
  EXPECT_NEAR(r.rec.rows[last][2].p_N.y() - p1.y(), -8.0, 2.0);  // F2 at d1 + d2 = [8, -8, 0]
}

// docs/paper.md item 9: with rho = +delta every vehicle ends up tail first; with -delta, forward.
TEST(PaperScenarioTest, TravelDirectionFollowsRhoSign) {
  for (const auto& [name, sign] :
       {std::pair{"paper_prism", -1.0}, std::pair{"prism_forward", 1.0}}) {
    const PaperRun& r = PaperRunOnce(name);
    const RunMetrics m = ComputeMetrics(r.sc, r.rec);
    for (const VehicleMetrics& v : m.vehicles) {
      EXPECT_EQ(v.travel, sign > 0 ? "forward" : "tail_first") << name << " vehicle " << v.id;
      EXPECT_NEAR(std::abs(v.mean_u_mps), std::sqrt(1.25), 0.08) << name << " vehicle " << v.id;
    }
  }
}

// Roll is unactuated and lightly damped: after ringing it settles below half a degree.
TEST(PaperScenarioTest, RollSettles) {
  const PaperRun& r = PaperRunOnce("prism_forward");
  for (std::size_t k = 0; k < r.rec.t.size(); ++k) {
    if (r.rec.t[k] < 60.0) continue;
    for (const TruthRow& row : r.rec.rows[k]) ASSERT_LT(std::abs(row.euler.x()), 0.5 * M_PI / 180);
  }
}

// The documented alternative to the exact nu_dot_d, a backward difference, agrees in steady
// state; nu_dot_d = 0 is measurably worse in the transient (docs/paper.md item 6) yet still runs.
TEST(PaperScenarioTest, BackwardDifferenceNuDotDAgreesWithExact) {
  const PaperRun& exact = PaperRunOnce("prism_forward");
  Scenario sc = Paper("prism_forward");
  for (auto& v : sc.vehicles) v.tracking.nu_dot_d = NuDotDMode::kBackwardDifference;
  Engine e(sc);
  const RunRecord rec = e.Run();
  ASSERT_FALSE(rec.diverged) << rec.failure;
  const RunMetrics a = ComputeMetrics(exact.sc, exact.rec), b = ComputeMetrics(sc, rec);
  for (std::size_t i = 0; i < a.vehicles.size(); ++i) {
    EXPECT_LT((a.vehicles[i].tracking.mean_vector - b.vehicles[i].tracking.mean_vector).norm(),
              0.01);
  }
}

}  // namespace
}  // namespace auvsim
