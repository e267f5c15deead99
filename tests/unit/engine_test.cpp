// The in-process engine: step-size agreement, determinism, sampled vs continuous exchange,
// divergence reporting, and the run directory it writes.
#include "common/engine/engine.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/config/config.hpp"
#include "common/experiments/metrics.hpp"
#include "common/experiments/run_output.hpp"
#include "tests/unit/run_dir_test_support.hpp"

namespace auvsim {
namespace {

Scenario Paper(const char* name = "prism_forward") {
  return LoadScenario(std::string(AUVSIM_SOURCE_DIR "/deploy/scenarios/") + name + ".yaml");
}

using run_dir_test::ReadFile;

std::string TempDir(const std::string& name) {
  return run_dir_test::TempDir("auvsim_engine_test", name);
}

// Steps of 1 ms and 10 ms agree (docs/paper.md item 8). The start-up transient is violent
// (forces of 1e4 N in the first 0.25 s) and not robust to numerical choices, so positions are
// compared after it: within 2 cm from 10 s on, and the steady pair errors within 1 mm.
TEST(EngineTest, OneAndTenMillisecondStepsAgree) {
  for (const char* name : {"prism_forward", "paper_prism"}) {
    Scenario a = Paper(name), b = Paper(name);
    a.duration_s = b.duration_s = 60.0;
    a.step_s = 0.01;
    b.step_s = 0.001;
    const RunRecord ra = Engine(a).Run(), rb = Engine(b).Run();
    ASSERT_EQ(ra.t.size(), rb.t.size());
    double worst = 0.0;
    for (std::size_t k = 0; k < ra.t.size(); ++k) {
      ASSERT_NEAR(ra.t[k], rb.t[k], 1e-9);
      if (ra.t[k] < 10.0) continue;
      for (std::size_t i = 0; i < ra.ids.size(); ++i) {
        worst = std::max(worst, (ra.rows[k][i].p_N - rb.rows[k][i].p_N).norm());
      }
    }
    EXPECT_LT(worst, 0.02) << name;
    const RunMetrics ma = ComputeMetrics(a, ra), mb = ComputeMetrics(b, rb);
    for (std::size_t i = 0; i < ma.vehicles.size(); ++i) {
      EXPECT_LT((ma.vehicles[i].tracking.mean_vector - mb.vehicles[i].tracking.mean_vector).norm(),
                1e-3)
          << name << " vehicle " << ma.vehicles[i].id;
    }
  }
}

// Two runs of one scenario give byte-identical run directories.
TEST(EngineTest, Deterministic) {
  const Scenario sc = Paper("paper_prism");
  const std::string d1 = TempDir("det1"), d2 = TempDir("det2");
  WriteRunDirectory(d1, sc, Engine(sc).Run());
  WriteRunDirectory(d2, sc, Engine(sc).Run());
  for (const char* f : {"trajectory.csv", "summary.json", "scenario.yaml"}) {
    EXPECT_EQ(ReadFile(d1 + "/" + f), ReadFile(d2 + "/" + f)) << f;
  }
  std::filesystem::remove_all(d1);
  std::filesystem::remove_all(d2);
}

// Sampling the leader's position at 100 Hz through an ideal link instead of seeing it at
// every stage changes the steady pair error by well under a millimetre: a held sample is at
// most one step (10 ms) old, i.e. about 1 cm of leader motion, which the virtual trajectory
// filters (its K of 40-50 1/s responds in ~20 ms).
TEST(EngineTest, SampledIdealLinkMatchesContinuous) {
  Scenario c = Paper(), s = Paper();
  s.communication.mode = CommunicationSpec::Mode::kSampled;
  s.communication.rate_hz = 100.0;
  const RunRecord rc = Engine(c).Run(), rs = Engine(s).Run();
  const RunMetrics mc = ComputeMetrics(c, rc), ms = ComputeMetrics(s, rs);
  for (std::size_t i = 1; i < mc.vehicles.size(); ++i) {
    EXPECT_NEAR(mc.vehicles[i].tracking.rms, ms.vehicles[i].tracking.rms, 0.02);
  }
  // every link carried every sample
  ASSERT_EQ(rs.links.size(), 5u);
  for (const LinkRecord& l : rs.links) {
    EXPECT_EQ(l.counters.sent, 10000u);
    EXPECT_EQ(l.counters.delivered, 10000u);
    EXPECT_EQ(l.counters.dropped, 0u);
  }
}

// communication.first_send_s: nothing is sent before it; from it on every 1/rate_hz, so a run
// of 100 s at 10 Hz whose first sample is at 5 s sends 950 samples on every link.
TEST(EngineTest, NothingIsSentBeforeTheFirstSendTime) {
  Scenario s = Paper();
  s.communication.mode = CommunicationSpec::Mode::kSampled;
  s.communication.rate_hz = 10.0;
  s.communication.first_send_s = 5.0;
  Engine e(s);
  while (e.time() < 4.99) {
    e.Step();
    for (std::size_t i = 1; i < e.size(); ++i) ASSERT_FALSE(e.leader_input(i).has_sample());
  }
  while (e.time() < 5.005) e.Step();
  for (std::size_t i = 1; i < e.size(); ++i) EXPECT_TRUE(e.leader_input(i).has_sample()) << i;
  const RunRecord r = Engine(s).Run();
  ASSERT_EQ(r.links.size(), 5u);
  for (const LinkRecord& l : r.links) EXPECT_EQ(l.counters.sent, 950u);
}

// A slow update (1 Hz, held) degrades the formation measurably but it still converges.
TEST(EngineTest, SlowUpdatesDegradeButConverge) {
  Scenario s = Paper();
  s.communication.mode = CommunicationSpec::Mode::kSampled;
  s.communication.rate_hz = 1.0;
  const RunRecord r = Engine(s).Run();
  ASSERT_FALSE(r.diverged);
  const RunMetrics m = ComputeMetrics(s, r);
  const RunMetrics ideal = ComputeMetrics(Paper(), Engine(Paper()).Run());
  EXPECT_GT(m.worst_pair_rms, ideal.worst_pair_rms + 0.05);
  EXPECT_LT(m.worst_pair_rms, 2.0);
}

// A step beyond RK4's stability limit is reported as a divergence, not a crash or a hang.
TEST(EngineTest, DivergenceIsReported) {
  Scenario s = Paper();
  s.step_s = 0.03;
  s.duration_s = 20.0;
  const RunRecord r = Engine(s).Run();
  EXPECT_TRUE(r.diverged);
  EXPECT_FALSE(r.complete);
  EXPECT_NE(r.failure.find("diverged"), std::string::npos) << r.failure;
}

TEST(EngineTest, RunDirectoryContract) {
  const Scenario sc = Paper("paper_prism");
  const std::string dir = TempDir("contract");
  WriteRunDirectory(dir, sc, Engine(sc).Run());
  std::ifstream csv(dir + "/trajectory.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(
      header.rfind("t,1.x,1.y,1.z,1.phi,1.theta,1.psi,1.u,1.v,1.w,1.p,1.q,1.r,1.tauX,1.tauM,1.tauN",
                   0),
      0u);
  EXPECT_NE(header.find("6.tauN"), std::string::npos);
  std::size_t rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, 1001u);  // 100 s at 10 Hz, both ends
  const auto j = nlohmann::json::parse(ReadFile(dir + "/summary.json"));
  EXPECT_TRUE(j["complete"].get<bool>());
  EXPECT_EQ(j["vehicles"].size(), 6u);
  EXPECT_EQ(j["vehicles"][0]["travel"], "tail_first");
  EXPECT_TRUE(j.contains("links"));
  // scenario.yaml is the resolved scenario and loads back
  const Scenario back = ParseScenario(ReadFile(dir + "/scenario.yaml"), "scenario.yaml", dir);
  EXPECT_EQ(back.vehicles.size(), 6u);
  EXPECT_EQ(back.seed, sc.seed);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace auvsim
