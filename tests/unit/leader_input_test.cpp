#include "common/model/leader_input.hpp"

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
  EXPECT_EQ(in.Offer(S(1, 0, 0.2, {1, 2, 3}), 0.2), SampleVerdict::kStale);     // old seq
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(in.Offer(S(1, 4, 0.3, {nan, 0, 0}), 0.3), SampleVerdict::kRejected);
  EXPECT_EQ(in.Offer(S(1, 4, 0.3, {0, inf, 0}), 0.3), SampleVerdict::kRejected);
  EXPECT_EQ(in.Offer(S(1, 4, inf, {0, 0, 0}), 0.3), SampleVerdict::kRejected);
  EXPECT_EQ(in.Offer(S(1, 4, 0.3, {0, 0, 1e9}), 0.3), SampleVerdict::kRejected);  // unreachable
  EXPECT_EQ(in.Offer(S(1, 4, 50.0, {0, 0, 0}), 0.3), SampleVerdict::kRejected);   // the future
  EXPECT_EQ(in.Offer(S(1, 4, -0.5, {1, 2, 3}), 0.3), SampleVerdict::kRejected);   // before 0
  EXPECT_EQ(in.counters().accepted, 1u);
  EXPECT_EQ(in.counters().stale, 2u);
  EXPECT_EQ(in.counters().rejected, 7u);
  const auto& by = in.counters().rejected_by;
  EXPECT_EQ(by[static_cast<int>(RejectReason::kWrongSource)], 1u);
  EXPECT_EQ(by[static_cast<int>(RejectReason::kNonFinite)], 3u);
  EXPECT_EQ(by[static_cast<int>(RejectReason::kUnreachable)], 1u);
  EXPECT_EQ(by[static_cast<int>(RejectReason::kFuture)], 1u);
  EXPECT_EQ(by[static_cast<int>(RejectReason::kBeforeStart)], 1u);
  EXPECT_EQ(in.Estimate(5.0), Vec3(1, 2, 3));  // still the last good one
}

// The attacks of a hostile sender on the leader input: a poisoned sequence number, a position
// 300 m off (0.5 s ahead: within an old 1 s future tolerance), a first sample far from where
// the leader starts. Genuine samples keep being accepted after each.
TEST(LeaderInputTest, PoisonedSequenceAndImplausiblePositions) {
  PositionLimits limits;
  limits.start = Vec3(0, 0, 5);
  limits.max_future_s = ClockToleranceS(0.01, 1.0);
  LeaderInput in(1, LeaderInputPolicy::kHold, limits);
  EXPECT_EQ(in.Offer(S(1, 1, 0.0, {200, 0, 5}), 0.0), SampleVerdict::kRejected);  // not its start
  std::uint32_t seq = 1;
  double t = 0.0;
  Vec3 p(0, 0, 5);
  const auto genuine = [&] {
    t += 0.05;
    p += Vec3(0.05, 0.025, 0);
    return in.Offer(S(1, seq++, t, p), t);
  };
  for (int i = 0; i < 10; ++i) EXPECT_EQ(genuine(), SampleVerdict::kAccepted);
  // 0xFFFFFFFF is just behind 0 in serial arithmetic: old, not the newest forever.
  EXPECT_EQ(in.Offer(S(1, 0xFFFFFFFFu, t + 0.01, p), t + 0.01), SampleVerdict::kStale);
  EXPECT_EQ(genuine(), SampleVerdict::kAccepted);
  // A jump ahead no counter makes: refused, and the next genuine sample re-synchronises.
  EXPECT_EQ(in.Offer(S(1, seq + 0x40000000u, t + 0.01, p), t + 0.01), SampleVerdict::kRejected);
  EXPECT_EQ(genuine(), SampleVerdict::kAccepted);
  EXPECT_EQ(genuine(), SampleVerdict::kAccepted);
  // 300 m off, 0.5 s ahead; then 300 m off now.
  EXPECT_EQ(in.Offer(S(1, seq, t + 0.5, p + Vec3(300, 0, 0)), t), SampleVerdict::kRejected);
  EXPECT_EQ(in.Offer(S(1, seq, t + 0.01, p + Vec3(300, 0, 0)), t + 0.01), SampleVerdict::kRejected);
  EXPECT_EQ(genuine(), SampleVerdict::kAccepted);
  const auto& by = in.counters().rejected_by;
  EXPECT_EQ(by[static_cast<int>(RejectReason::kSeqJump)], 1u);
  EXPECT_EQ(by[static_cast<int>(RejectReason::kFuture)], 1u);
  EXPECT_EQ(by[static_cast<int>(RejectReason::kUnreachable)], 2u);
  EXPECT_EQ(in.counters().accepted, 14u);
  EXPECT_TRUE(in.newest().p_N.isApprox(p));
}

TEST(SequenceGuardTest, WrapsAroundAndRefusesJumps) {
  SequenceGuard g;
  EXPECT_EQ(g.Offer(5, true).missing, 4u);  // the sender starts at 1
  EXPECT_EQ(g.Offer(6, true).order, SequenceGuard::Order::kNext);
  EXPECT_EQ(g.Offer(9, true).missing, 2u);
  EXPECT_EQ(g.Offer(7, true).order, SequenceGuard::Order::kOld);
  // A poisoned 0xFFFFFFFF: old (just behind 0), no gap of 4.3e9 counted.
  const auto poisoned = g.Offer(0xFFFFFFFFu, true);
  EXPECT_EQ(poisoned.order, SequenceGuard::Order::kOld);
  EXPECT_EQ(poisoned.missing, 0u);
  // A jump ahead: refused, no gap; the next sample is taken as is.
  const auto jump = g.Offer(9 + 0x10000000u, true);
  EXPECT_EQ(jump.order, SequenceGuard::Order::kJump);
  EXPECT_EQ(jump.missing, 0u);
  const auto resync = g.Offer(10, true);
  EXPECT_EQ(resync.order, SequenceGuard::Order::kFirst);
  EXPECT_EQ(resync.missing, 0u);
  // Wraparound is an ordinary step.
  SequenceGuard w;
  w.Offer(0xFFFFFFFEu);
  EXPECT_EQ(w.Offer(0xFFFFFFFFu).missing, 0u);
  const auto wrapped = w.Offer(1u);
  EXPECT_EQ(wrapped.order, SequenceGuard::Order::kNext);
  EXPECT_EQ(wrapped.missing, 1u);  // 0 was skipped
  // A far first sequence number is no evidence of loss.
  SequenceGuard f;
  EXPECT_EQ(f.Offer(0x80000000u, true).missing, 0u);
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
