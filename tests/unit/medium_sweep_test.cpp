// The shared-medium sweep's pure part (common/experiments/medium_sweep.hpp): scenarios with more or
// fewer vehicles on the channel, the slot axis and its refusals, and one run's figures.
#include "common/experiments/medium_sweep.hpp"

#include <gtest/gtest.h>

#include <string>

#include "common/config/config.hpp"

namespace auvsim::medium_sweep {
namespace {

const std::string kRoot = AUVSIM_SOURCE_DIR;

Scenario Paper() { return LoadScenario(kRoot + "/deploy/scenarios/paper_prism.yaml"); }

channel::LinkProfile Preset(const std::string& name) {
  return channel::LoadLinkProfile(kRoot + "/deploy/profiles/" + name + ".yaml");
}

TEST(MediumSweep, VehiclesExtendOrCutTheChain) {
  const Scenario base = Paper();
  const Scenario three = WithVehicles(base, 3);
  ASSERT_EQ(three.vehicles.size(), 3U);
  EXPECT_EQ(three.communication.mode, CommunicationSpec::Mode::kSampled);  // paper: continuous
  const Scenario nine = WithVehicles(base, 9);
  ASSERT_EQ(nine.vehicles.size(), 9U);
  for (std::size_t i = 6; i < 9; ++i) {
    EXPECT_EQ(nine.vehicles[i].id, static_cast<int>(i) + 1);
    EXPECT_EQ(*nine.vehicles[i].leader, static_cast<int>(i));  // follows the previous one
    EXPECT_DOUBLE_EQ(nine.vehicles[i].offset_m.z(), 0.0);      // horizontal offsets only
  }
  EXPECT_EQ(nine.vehicles[6].offset_m, Vec3(8, 8, 0));  // the chain's first offset again
}

TEST(MediumSweep, SlotAxis) {
  const channel::LinkProfile tdma = Preset("medium_tdma_evologics");
  EXPECT_DOUBLE_EQ(WithSlot(tdma, 2.0).mac.slot_s, 2.0);
  EXPECT_THROW(WithSlot(tdma, 0.4), channel::ProfileError);  // airtime 0.5 s
  EXPECT_THROW(WithSlot(Preset("medium_aloha_evologics"), 2.0), channel::ProfileError);
  Spec spec;
  spec.profiles = {"tdma", "aloha"};
  spec.slot_s = {1.0, 2.0};
  spec.seeds = 2;
  const auto cases = BuildCases(spec, Paper(), {tdma, Preset("medium_aloha_evologics")});
  // TDMA: 2 slots x 2 policies x 2 seeds; ALOHA has no slot: skipped.
  EXPECT_EQ(cases.size(), 8U);
}

TEST(MediumSweep, OneRunsFigures) {
  Case c;
  c.profile_name = "medium_tdma_evologics";
  c.profile = Preset(c.profile_name);
  c.vehicles = 6;
  const Result r = RunCase(Paper(), c, 60.0);
  EXPECT_EQ(r.mac, "tdma");
  EXPECT_NEAR(r.cycle_s, 5.0, 1e-12);
  // One frame per 5 s cycle: 60 s / 12 deliveries (the last may still be in flight).
  EXPECT_NEAR(r.update_interval_mean_s, 5.0, 0.5);
  EXPECT_EQ(r.collision_rate, 0.0);
  EXPECT_FALSE(r.diverged);
  const std::string table = MarkdownTable({r});
  EXPECT_NE(table.find("| medium_tdma_evologics | tdma | 6 |"), std::string::npos) << table;
}

}  // namespace
}  // namespace auvsim::medium_sweep
