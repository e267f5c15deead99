#include "common/soak.hpp"

#include <gtest/gtest.h>

#include "common/channel_link.hpp"
#include "common/config.hpp"
#include "common/engine.hpp"

namespace auvsim {
namespace {

TEST(SoakTest, ExpandScheduleCoversTheRunAndMergesBaseline) {
  SoakSchedule s;
  s.start_s = 60;
  s.cycle = {{"harsh", 30}, {"ideal", 60}, {"blackout_30s", 30}};
  const auto ph = ExpandSchedule(s, 400, "ideal");
  ASSERT_FALSE(ph.empty());
  EXPECT_EQ(ph.front().start_s, 0.0);
  EXPECT_EQ(ph.back().end_s, 400.0);
  for (std::size_t i = 1; i < ph.size(); ++i) EXPECT_EQ(ph[i].start_s, ph[i - 1].end_s);
  EXPECT_EQ(ph[0].profile, "baseline");
  EXPECT_EQ(ph[1].profile, "harsh");
  EXPECT_TRUE(ph[1].degraded);
  EXPECT_EQ(ph[2].profile, "baseline");  // "ideal" is the scenario's own profile
  EXPECT_FALSE(ph[2].degraded);
}

// A real in-process run with a blackout in the middle: the blackout phase is worse than the
// baseline, and the formation recovers after it.
TEST(SoakTest, BlackoutPhaseIsWorseAndRecovers) {
  Scenario sc = LoadScenario(AUVSIM_SOURCE_DIR "/deploy/scenarios/prism_forward.yaml");
  sc.communication.mode = CommunicationSpec::Mode::kSampled;
  sc.communication.rate_hz = 10;
  sc.duration_s = 160;
  channel::LinkProfile black = channel::IdealProfile();
  black.name = "blackout";
  black.loss.model = channel::RandomLossModel::kBernoulli;
  black.loss.probability = 1.0;
  LinkScheduleEntry e;
  e.at_s = 60;
  e.duration_s = 30;
  e.links = "all";
  e.profile_ref = "blackout";
  e.profile_yaml = channel::LinkProfileToYaml(black);
  sc.link_schedule.push_back(e);
  const RunRecord rec = Engine(sc).Run();
  ASSERT_FALSE(rec.diverged);
  const std::vector<SoakPhase> phases = {
      {0, 60, "baseline", false}, {60, 90, "blackout", true}, {90, 160, "baseline", false}};
  const auto r = EvaluatePhases(sc, rec, phases);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_GT(r[1].worst_pair_max_m, 2.0 * r[0].worst_pair_max_m);
  EXPECT_TRUE(r[1].recovered);
  ASSERT_TRUE(r[1].recovery_s.has_value());
  EXPECT_LT(*r[1].recovery_s, 60.0);
}

}  // namespace
}  // namespace auvsim
