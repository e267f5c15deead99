// TDMA on the shared medium (common/channel/medium.hpp, mac.hpp): 6 nodes, 3.2 s frames
// (32 bytes at 80 bps), ranges up to 3 km (2.0 s of propagation at 1500 m/s). A slot of
// airtime + guard (5.2 s) loses nothing in any geometry; a 4.0 s slot loses exactly the frames
// that the geometric condition below predicts. Also: a packet that does not fit the rest of
// its slot is not started, and the same inputs give the same fates.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "common/base/rng.hpp"
#include "common/channel/medium.hpp"

namespace auvsim::channel {
namespace {

constexpr double kC = 1500.0;
constexpr double kAirtime = 3.2;
constexpr int kNodes = 6;

LinkProfile Tdma(const std::string& mac) {
  return ParseLinkProfile(
      "name: tdma\nlatency_ms: 0\nsound_speed_mps: 1500\nmodem:\n  bit_rate_bps: 80\n"
      "  packet_bytes: 32\nmedium:\n  mode: protocol\n  communication_range_m: 5000\n"
      "mac:\n  type: tdma\n" +
          mac,
      "tdma.yaml");
}

/// kNodes positions uniform in a ball of radius 1500 m: every pair within 3 km.
std::vector<Vec3> Geometry(std::uint64_t seed) {
  Rng rng(seed);
  std::vector<Vec3> p;
  while (p.size() < kNodes) {
    const Vec3 v(Uniform(rng, -1500, 1500), Uniform(rng, -1500, 1500), Uniform(rng, -1500, 1500));
    if (v.norm() <= 1500.0) p.push_back(v);
  }
  return p;
}

std::vector<int> Ids() { return {1, 2, 3, 4, 5, 6}; }

/// Every node offers a fresh sample every 0.5 s (saturated) for `duration`.
std::vector<ArrivalRecord> RunSaturated(Medium& m, const std::vector<Vec3>& pos, double duration) {
  m.EnableRecords();
  std::uint32_t seq = 0;
  for (int k = 0; 0.5 * k <= duration; ++k) {
    const double t = 0.5 * k;
    for (int id = 1; id <= kNodes; ++id) {
      PositionSample s;
      s.src = id;
      s.seq = ++seq;
      s.t_tx = t;
      m.Offer(id, s, t);
    }
    m.Advance(t, pos);
  }
  m.Advance(duration + 20.0, pos);
  return m.TakeRecords();
}

TEST(MediumTdma, GuardedSlotsLoseNothingInAnyGeometry) {
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    Medium m(Tdma("  guard_range_m: 3000\n"), Ids(), {}, seed);
    ASSERT_NEAR(m.mac().cycle_s(), 31.2, 1e-12);  // 6 x (3.2 s + 3000 m / 1500 m/s)
    const auto records = RunSaturated(m, Geometry(seed), 3 * 31.2);
    ASSERT_FALSE(records.empty());
    for (const ArrivalRecord& r : records) {
      ASSERT_EQ(r.outcome, Outcome::kDelivered) << "seed " << seed << " " << r.src << "->" << r.dst;
      // Node k (1-based) starts its frame at the start of its slot, (k - 1) x 5.2 s in the cycle.
      const double off = std::fmod(r.t_emit - (r.src - 1) * 5.2 + 1.0, 31.2) - 1.0;
      ASSERT_NEAR(off, 0.0, 1e-9) << r.t_emit;
    }
    for (int id = 1; id <= kNodes; ++id) EXPECT_EQ(m.node(id).no_fit, 0U);
  }
}

/// Whether the frame of `src` sent in cycle `cycle`, in 4.0 s slots (cycle 24 s), is lost at
/// `dst`. Frames overlap only with the neighbouring slots' (the slot after next starts 8 s
/// later, 4.8 s after the frame ended, more than the 2 s a range difference can shift it):
///  * the next slot's owner n = src + 1: if n == dst, dst starts sending 4.0 s after src began,
///    while src's frame is still arriving iff d(src, dst) / c > 4.0 - 3.2, i.e. d > 1200 m;
///    otherwise n's frame reaches dst before src's has ended iff d(src, dst) - d(n, dst) > 1200 m;
///  * the previous slot's owner q = src - 1 (none before the first slot of the run): q's frame
///    is still arriving at dst when src's begins iff d(q, dst) - d(src, dst) > 1200 m (q == dst
///    stopped sending 0.8 s before src began: never).
bool LostBy4sSlots(const std::vector<Vec3>& p, int src, int dst, int cycle) {
  const auto d = [&](int a, int b) {
    return (p[static_cast<std::size_t>(a - 1)] - p[static_cast<std::size_t>(b - 1)]).norm();
  };
  const double margin = kC * (4.0 - kAirtime);  // 1200 m
  const int next = src % kNodes + 1;
  const int prev = (src + kNodes - 2) % kNodes + 1;
  const bool next_hits = next == dst ? d(src, dst) > margin : d(src, dst) - d(next, dst) > margin;
  const bool has_prev = !(cycle == 0 && src == 1);
  const bool prev_hits = has_prev && prev != dst && d(prev, dst) - d(src, dst) > margin;
  return next_hits || prev_hits;
}

TEST(MediumTdma, ShortSlotsLoseExactlyTheFramesTheGeometryPredicts) {
  std::uint64_t lost = 0;
  std::uint64_t total = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    const std::vector<Vec3> pos = Geometry(seed);
    Medium m(Tdma("  slot_s: 4.0\n"), Ids(), {}, seed);
    ASSERT_NEAR(m.mac().cycle_s(), 24.0, 1e-12);
    const double duration = 3 * 24.0 - 1.0;  // three whole cycles of frames
    for (const ArrivalRecord& r : RunSaturated(m, pos, duration)) {
      if (r.t_emit >= 72.0) continue;  // the waiting samples go out next cycle: not checked
      const int cycle = static_cast<int>(std::floor(r.t_emit / 24.0));
      const bool expect_lost = LostBy4sSlots(pos, r.src, r.dst, cycle);
      ASSERT_EQ(r.outcome != Outcome::kDelivered, expect_lost)
          << "seed " << seed << " frame " << r.src << "->" << r.dst << " at " << r.t_emit << ": "
          << OutcomeName(r.outcome);
      if (expect_lost) {
        EXPECT_TRUE(r.outcome == Outcome::kCollision || r.outcome == Outcome::kHalfDuplex);
      }
      lost += expect_lost ? 1 : 0;
      ++total;
    }
  }
  // The condition is not vacuous: some geometries do lose frames, most frames survive.
  EXPECT_GT(lost, 20U);
  EXPECT_LT(lost, total / 2);
  std::printf("TDMA 4.0 s slots, 40 geometries: %llu of %llu frames lost, all as predicted\n",
              static_cast<unsigned long long>(lost), static_cast<unsigned long long>(total));
}

TEST(MediumTdma, PacketThatDoesNotFitTheRestOfItsSlotIsNotStarted) {
  // One slot of 4 s per node; node 2 gets its first sample 1 s into its slot [4, 8): 3.2 s
  // would end at 9 s, after the slot. It waits for its next slot (28 s).
  Medium m(Tdma("  slot_s: 4.0\n"), Ids(), {}, 1);
  m.EnableRecords();
  const std::vector<Vec3> pos(kNodes, Vec3::Zero());
  m.Advance(5.0, pos);
  PositionSample s;
  s.src = 2;
  s.seq = 1;
  s.t_tx = 5.0;
  m.Offer(2, s, 5.0);
  m.Advance(40.0, pos);
  EXPECT_EQ(m.node(2).no_fit, 1U);
  EXPECT_EQ(m.node(2).emissions, 1U);
  const auto records = m.TakeRecords();
  ASSERT_FALSE(records.empty());
  EXPECT_DOUBLE_EQ(records.front().t_emit, 28.0);
  EXPECT_DOUBLE_EQ(records.front().sample.t_tx, 5.0);  // stamped at its measurement time
}

TEST(MediumTdma, NewestSampleReplacesTheWaitingOne) {
  Medium m(Tdma("  slot_s: 4.0\n"), Ids(), {}, 1);
  m.EnableRecords();
  const std::vector<Vec3> pos(kNodes, Vec3::Zero());
  // Offers every 0.5 s until 30 s; node 1 sends at 0, 24 and (the last sample) 48 s.
  RunSaturated(m, pos, 30.0);
  const auto& c = m.node(1);
  EXPECT_EQ(c.emissions, 3U);
  EXPECT_EQ(c.offered, 61U);
  EXPECT_EQ(c.replaced, c.offered - c.emissions);  // every other sample was replaced, never sent
}

TEST(MediumTdma, SameInputsSameFatesBitForBit) {
  const std::vector<Vec3> pos = Geometry(5);
  Medium a(Tdma("  slot_s: 4.0\n"), Ids(), {}, 11);
  Medium b(Tdma("  slot_s: 4.0\n"), Ids(), {}, 11);
  const auto ra = RunSaturated(a, pos, 100.0);
  const auto rb = RunSaturated(b, pos, 100.0);
  ASSERT_EQ(ra.size(), rb.size());
  for (std::size_t i = 0; i < ra.size(); ++i) {
    EXPECT_EQ(ra[i].outcome, rb[i].outcome);
    EXPECT_EQ(ra[i].t_end, rb[i].t_end);  // exact, not near
    EXPECT_EQ(ra[i].emission, rb[i].emission);
  }
}

}  // namespace
}  // namespace auvsim::channel
