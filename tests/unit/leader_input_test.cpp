#include "common/leader_input.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace auvsim {
namespace {

PositionSample S(int src, std::uint32_t seq, double t, Vec3 p) { return {src, seq, t, p}; }

TEST(LeaderInputTest, AcceptsNewerFromLeaderOnly) {
  LeaderInput in(1, LeaderInputPolicy::kHold);
  EXPECT_FALSE(in.has_sample());
  EXPECT_EQ(in.Offer(S(1, 1, 0.0, {1, 2, 3}), 0.0), SampleVerdict::kAccepted);
  EXPECT_EQ(in.Offer(S(2, 2, 0.1, {1, 2, 3}), 0.1), SampleVerdict::kRejected);  // not my leader
  EXPECT_EQ(in.Offer(S(1, 1, 0.0, {1, 2, 3}), 0.1), SampleVerdict::kStale);     // replay
  EXPECT_EQ(in.Offer(S(1, 3, -0.5, {1, 2, 3}), 0.1), SampleVerdict::kStale);    // old stamp
  EXPECT_EQ(in.Offer(S(1, 0, 0.2, {1, 2, 3}), 0.2), SampleVerdict::kStale);     // old seq
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(in.Offer(S(1, 4, 0.3, {nan, 0, 0}), 0.3), SampleVerdict::kRejected);
  EXPECT_EQ(in.Offer(S(1, 4, 0.3, {0, inf, 0}), 0.3), SampleVerdict::kRejected);
  EXPECT_EQ(in.Offer(S(1, 4, inf, {0, 0, 0}), 0.3), SampleVerdict::kRejected);
  EXPECT_EQ(in.Offer(S(1, 4, 0.3, {0, 0, 1e9}), 0.3), SampleVerdict::kRejected);  // implausible
  EXPECT_EQ(in.Offer(S(1, 4, 50.0, {0, 0, 0}), 0.3), SampleVerdict::kRejected);   // from the future
  EXPECT_EQ(in.counters().accepted, 1u);
  EXPECT_EQ(in.counters().stale, 3u);
  EXPECT_EQ(in.counters().rejected, 6u);
  EXPECT_EQ(in.Estimate(5.0), Vec3(1, 2, 3));  // still the last good one
}

TEST(LeaderInputTest, HoldAndPredict) {
  LeaderInput hold(1, LeaderInputPolicy::kHold), predict(1, LeaderInputPolicy::kPredict);
  for (LeaderInput* in : {&hold, &predict}) {
    in->Offer(S(1, 1, 0.0, {0, 0, 5}), 0.0);
    in->Offer(S(1, 2, 1.0, {1, 0.5, 5}), 1.0);
  }
  EXPECT_TRUE(hold.Estimate(3.0).isApprox(Vec3(1, 0.5, 5)));
  EXPECT_TRUE(predict.Estimate(3.0).isApprox(Vec3(3, 1.5, 5)));
  EXPECT_DOUBLE_EQ(hold.InformationAge(3.0), 2.0);
}

}  // namespace
}  // namespace auvsim
