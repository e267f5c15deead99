// The launcher's capacity check before a distributed run (launcher/run_capacity.hpp): the load it
// counts (samples and wake-ups per wall second, exact), and when it warns, with what text.
#include "launcher/run_capacity.hpp"

#include <gtest/gtest.h>

#include <string>

#include "common/config/config.hpp"
#include "common/experiments/scale_scenario.hpp"

namespace auvsim::cli {
namespace {

Scenario Paper() { return LoadScenario(AUVSIM_SOURCE_DIR "/deploy/scenarios/paper_prism.yaml"); }

Scenario Scale(int n, double exchange_hz, double truth_hz) {
  ScaleSpec spec;
  spec.vehicles = n;
  spec.exchange_hz = exchange_hz;
  spec.truth_hz = truth_hz;
  return MakeScaleScenario(spec, LoadVehicle(AUVSIM_SOURCE_DIR "/deploy/vehicles/remus100.yaml"));
}

// The paper's chain 1 -> 2 -> ... -> 6 at 100 Hz, truth at 10 Hz: the leader sends 100
// positions/s, followers 2..5 send and receive 100 each, the leaf receives 100, and every agent
// sends 10 truth samples/s; each ticks at 100 Hz. Time scale 10 multiplies all of it.
TEST(RunCapacity, CountsTheRunsSamplesAndWakeUpsPerWallSecond) {
  const CapacityEstimate e = EstimateCapacity(Paper(), 1.0, 2);
  EXPECT_DOUBLE_EQ(e.samples_per_s, 100.0 + 4 * 200.0 + 100.0 + 6 * 10.0);
  EXPECT_DOUBLE_EQ(e.wakeups_per_s, 600.0);
  const CapacityEstimate x10 = EstimateCapacity(Paper(), 10.0, 2);
  EXPECT_DOUBLE_EQ(x10.samples_per_s, 10.0 * e.samples_per_s);
  EXPECT_DOUBLE_EQ(x10.wakeups_per_s, 6000.0);
  EXPECT_DOUBLE_EQ(e.demand_cores, e.agents_cores + e.relay_cores);
  EXPECT_DOUBLE_EQ(e.budget_cores, 2.0 * EstimateCapacity(Paper(), 1.0, 1).budget_cores);
}

TEST(RunCapacity, ThePaperScenarioInRealTimeFitsTwoCores) {
  EXPECT_EQ(CapacityWarning(Paper(), 1.0, 2), "");
}

TEST(RunCapacity, TwoHundredFiftyAgentsAt100HzOnTwoCoresAreWarnedAbout) {
  const Scenario sc = Scale(250, 100.0, 10.0);
  const std::string w = CapacityWarning(sc, 1.0, 2);
  EXPECT_EQ(w.rfind("warning: 250 agents at 100 Hz exchange, 10 Hz truth, 100 Hz ticks and time "
                    "scale 1 need about ",
                    0),
            0u)
      << w;
  EXPECT_NE(w.find("this machine's 2 core(s)"), std::string::npos) << w;
  EXPECT_NE(w.find("expect deadline misses"), std::string::npos) << w;
  // The same run fits a machine with enough cores.
  const CapacityEstimate e = EstimateCapacity(sc, 1.0, 2);
  const auto enough = static_cast<unsigned>(e.demand_cores / (e.budget_cores / 2.0)) + 1;
  EXPECT_EQ(CapacityWarning(sc, 1.0, enough), "");
}

TEST(RunCapacity, TimeScaleCountsLikeMoreAgents) {
  const Scenario sc = Paper();
  const CapacityEstimate e1 = EstimateCapacity(sc, 1.0, 2);
  // The smallest time scale at which the paper scenario no longer fits two cores warns, the
  // largest below it does not.
  double ts = 1.0;
  while (EstimateCapacity(sc, ts, 2).demand_cores <= e1.budget_cores) ts += 1.0;
  EXPECT_NE(CapacityWarning(sc, ts, 2), "");
  EXPECT_EQ(CapacityWarning(sc, ts - 1.0, 2), "");
}

// On a shared medium every modem transmits: the leaf of the paper's chain also sends its 100
// positions/s, the emulator takes six streams in instead of five, and it decides each frame's
// fate at the five other nodes; nothing else changes.
TEST(RunCapacity, OnASharedMediumEveryVehicleSends) {
  const CapacityEstimate pipes = EstimateCapacity(Paper(), 1.0, 2);
  const CapacityEstimate medium = EstimateCapacity(Paper(), 1.0, 2, true);
  EXPECT_DOUBLE_EQ(medium.samples_per_s, pipes.samples_per_s + 100.0);
  EXPECT_DOUBLE_EQ(medium.wakeups_per_s, pipes.wakeups_per_s);
  EXPECT_GT(medium.agents_cores, pipes.agents_cores);
  EXPECT_GT(medium.relay_cores, pipes.relay_cores);
  // The 3-ary tree of 24, whose 16 leaves send nothing over pipes: on the medium they send
  // 1600 positions/s more, and the emulator hears each at 23 nodes.
  const Scenario sc = Scale(24, 100.0, 10.0);
  const CapacityEstimate tree_pipes = EstimateCapacity(sc, 1.0, 2);
  const CapacityEstimate tree_medium = EstimateCapacity(sc, 1.0, 2, true);
  EXPECT_DOUBLE_EQ(tree_medium.samples_per_s, tree_pipes.samples_per_s + 1600.0);
  EXPECT_GT(tree_medium.demand_cores, tree_pipes.demand_cores + 0.2);
}

}  // namespace
}  // namespace auvsim::cli
