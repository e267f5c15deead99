// The monitor's live tracker: deadline-miss rate and slowest vehicle, truth gaps summarised
// per vehicle (exact counts).
#include "recording/formation_status.hpp"

#include <gtest/gtest.h>

namespace auvsim {
namespace {

Scenario ThreeVehicles() {
  Scenario s;
  s.monitor_hz = 10.0;
  for (int id = 1; id <= 3; ++id) {
    VehicleSpec v;
    v.id = id;
    if (id > 1) v.leader = 1;
    s.vehicles.push_back(v);
  }
  return s;
}

VehicleTruth Truth(int id, double t, std::uint64_t ticks, std::uint64_t overruns) {
  VehicleTruth v;
  v.id = id;
  v.t = t;
  v.ticks = ticks;
  v.overruns = overruns;
  return v;
}

TEST(FormationStatus, MissRateIsMissedOverAllDeadlines) {
  EXPECT_DOUBLE_EQ(MissRate(0, 0), 0.0);
  EXPECT_DOUBLE_EQ(MissRate(99, 1), 0.01);
  EXPECT_DOUBLE_EQ(MissRate(0, 5), 1.0);
}

TEST(FormationStatus, StatusNamesTheSlowestVehicle) {
  const Scenario s = ThreeVehicles();
  FormationTracker tracker(s, s.monitor_hz);
  tracker.Add(Truth(1, 1.0, 100, 0));
  tracker.Add(Truth(2, 1.0, 90, 10));
  tracker.Add(Truth(3, 1.0, 98, 2));
  const FormationStatus st = tracker.Status();
  EXPECT_EQ(st.ticks, 288u);
  EXPECT_EQ(st.overruns, 12u);
  ASSERT_TRUE(st.miss_rate.has_value());
  EXPECT_DOUBLE_EQ(*st.miss_rate, 12.0 / 300.0);
  EXPECT_EQ(st.slowest_id, 2);
  EXPECT_DOUBLE_EQ(st.slowest_miss_rate, 0.1);
}

TEST(FormationStatus, NoSlowestWhenNothingMissed) {
  const Scenario s = ThreeVehicles();
  FormationTracker tracker(s, s.monitor_hz);
  tracker.Add(Truth(1, 1.0, 100, 0));
  EXPECT_EQ(tracker.Status().slowest_id, 0);
  EXPECT_DOUBLE_EQ(*tracker.Status().miss_rate, 0.0);
}

TEST(FormationStatus, TruthGapsAreSummarisedPerVehicle) {
  const Scenario s = ThreeVehicles();
  FormationTracker tracker(s, s.monitor_hz);
  // Vehicle 2 at 10 Hz: 0.0, 0.1, (0.2, 0.3 missing), 0.4, (0.5 missing), 0.6.
  for (const double t : {0.0, 0.1, 0.4, 0.6}) tracker.Add(Truth(2, t, 0, 0));
  // Vehicle 3: no gap.
  for (const double t : {0.0, 0.1, 0.2}) tracker.Add(Truth(3, t, 0, 0));
  const auto& gaps = tracker.truth_gaps();
  ASSERT_EQ(gaps.size(), 1u);
  const TruthGapSummary& g = gaps.at(2);
  EXPECT_EQ(g.missing, 3u);
  EXPECT_EQ(g.gaps, 2u);
  EXPECT_DOUBLE_EQ(g.first_t, 0.4);
  EXPECT_NEAR(g.longest_s, 0.3, 1e-12);
  EXPECT_EQ(tracker.Status().truth_gaps, 3u);
}

}  // namespace
}  // namespace auvsim
