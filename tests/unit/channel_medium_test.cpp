// Golden tests of the shared medium (common/channel/medium.hpp) against closed forms: pure and
// slotted ALOHA throughput, TDMA with and without a propagation guard, the space-time collision
// of protocol mode, SINR at a threshold, one broadcast and half-duplex. Statistical tests state
// their seed and a bound of 4 standard deviations of the estimate.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "common/base/rng.hpp"
#include "common/channel/medium.hpp"
#include "common/channel/physics.hpp"

namespace auvsim::channel {
namespace {

/// A profile on the shared medium; `bit_rate` with 32-byte frames (256 bit / 256 bps = 1 s).
LinkProfile MediumProfile(const std::string& medium, const std::string& mac, double bit_rate,
                          const std::string& extra = "") {
  return ParseLinkProfile(
      "name: test\nlatency_ms: 0\nsound_speed_mps: 1500\nmodem:\n  bit_rate_bps: " +
          std::to_string(bit_rate) + "\n  packet_bytes: 32\nmedium:\n" + medium + "mac:\n" + mac +
          extra,
      "test.yaml");
}

LinkProfile Protocol(const std::string& mac, double bit_rate = 256.0, double range = 5000.0,
                     const std::string& policy = "abort") {
  return MediumProfile("  mode: protocol\n  communication_range_m: " + std::to_string(range) +
                           "\n  transmit_during_reception: " + policy + "\n",
                       mac, bit_rate);
}

PositionSample Sample(int src, std::uint32_t seq, double t) {
  PositionSample s;
  s.src = src;
  s.seq = seq;
  s.t_tx = t;
  return s;
}

std::vector<int> Ids(int n) {
  std::vector<int> ids;
  for (int i = 1; i <= n; ++i) ids.push_back(i);
  return ids;
}

// ---------------------------------------------------------------------------------------------
// One broadcast, half-duplex

// A at the origin, B and C 1500 m either side of it, D 1500 m off the line; airtime 1 s.
const std::vector<Vec3> kCross = {Vec3(0, 0, 0), Vec3(1500, 0, 0), Vec3(-1500, 0, 0),
                                  Vec3(0, 1500, 0)};

TEST(MediumBroadcast, OneEmissionReachesEveryOtherNodeOnce) {
  Medium m(Protocol("  type: aloha\n"), Ids(4), {{1, 2}, {1, 3}}, 7);
  m.Offer(1, Sample(1, 1, 0.0), 0.0);
  const auto due = m.Advance(10.0, kCross);
  EXPECT_EQ(due.size(), 2U);  // the listened pairs 1-2 and 1-3
  for (int dst = 2; dst <= 4; ++dst) {
    EXPECT_EQ(m.pair(1, dst).Count(Outcome::kDelivered), 1U) << dst;
    EXPECT_EQ(m.pair(1, dst).Total(), 1U) << dst;
  }
  EXPECT_EQ(m.node(4).overheard, 1U);  // 4 does not listen to 1
  EXPECT_EQ(m.node(1).emissions, 1U);
  EXPECT_DOUBLE_EQ(m.node(1).airtime_s, 1.0);  // counted once, not per receiver
  for (const MediumDelivery& d : due) EXPECT_DOUBLE_EQ(d.t_rx, 2.0);  // 1500 m / c + 1 s
}

TEST(MediumBroadcast, ReceiverThatStartsTransmittingLosesTheArrivalOthersDoNot) {
  Medium m(Protocol("  type: aloha\n"), Ids(4), {}, 7);
  m.EnableRecords();
  m.Offer(1, Sample(1, 1, 0.0), 0.0);
  m.Advance(1.5, kCross);  // A's frame is at B over [1, 2]
  m.Offer(2, Sample(2, 1, 1.5), 1.5);
  m.Advance(20.0, kCross);
  EXPECT_EQ(m.pair(1, 2).Count(Outcome::kHalfDuplex), 1U);
  EXPECT_EQ(m.node(2).aborted_receptions, 1U);
  // B's frame reaches C at 3.5 s and D at 2.9 s, after A's has ended there (2 s).
  EXPECT_EQ(m.pair(1, 3).Count(Outcome::kDelivered), 1U);
  EXPECT_EQ(m.pair(1, 4).Count(Outcome::kDelivered), 1U);
  EXPECT_EQ(m.pair(2, 3).Count(Outcome::kDelivered), 1U);
  EXPECT_EQ(m.pair(2, 4).Count(Outcome::kDelivered), 1U);
  EXPECT_EQ(m.pair(2, 1).Count(Outcome::kDelivered), 1U);
}

TEST(MediumBroadcast, WaitPolicyHoldsTheTransmissionUntilTheReceptionEnds) {
  Medium m(Protocol("  type: aloha\n", 256.0, 5000.0, "wait"), Ids(4), {}, 7);
  m.EnableRecords();
  m.Offer(1, Sample(1, 1, 0.0), 0.0);
  m.Advance(1.5, kCross);
  m.Offer(2, Sample(2, 1, 1.5), 1.5);
  m.Advance(20.0, kCross);
  EXPECT_EQ(m.pair(1, 2).Count(Outcome::kDelivered), 1U);
  EXPECT_EQ(m.node(2).waited, 1U);
  for (const ArrivalRecord& r : m.TakeRecords()) {
    if (r.src == 2) {
      EXPECT_DOUBLE_EQ(r.t_emit, 2.0);  // right after A's frame ended at B
    }
  }
}

TEST(MediumBroadcast, NonFinitePositionOrTimeDoesNotStallTheMedium) {
  Medium m(Protocol("  type: aloha\n"), Ids(3), {{1, 2}, {1, 3}}, 7);
  std::vector<Vec3> pos = {Vec3(0, 0, 0), Vec3(100, 0, 0), Vec3(0, 0, 0)};
  pos[2].x() = std::nan("");
  EXPECT_FALSE(m.Offer(1, Sample(1, 1, std::nan("")), std::nan("")));
  EXPECT_FALSE(m.Offer(9, Sample(9, 1, 0.0), 0.0));  // not a node
  m.Offer(1, Sample(1, 1, 0.0), 0.0);
  EXPECT_EQ(m.Advance(10.0, pos).size(), 1U);  // 1 -> 2 delivered
  EXPECT_EQ(m.pair(1, 3).Count(Outcome::kOutOfRange), 1U);
  EXPECT_TRUE(std::isinf(m.NextEventTime()));  // nothing left pending
}

// ---------------------------------------------------------------------------------------------
// Protocol mode: space-time collision

TEST(MediumProtocol, SpaceTimeCollision) {
  // Receiver R (1) at the origin, A (2) at 3000 m, C (3) at 150 m; airtime 1 s.
  const std::vector<Vec3> pos = {Vec3(0, 0, 0), Vec3(3000, 0, 0), Vec3(-150, 0, 0)};
  {
    // A at 0 arrives over [2, 3]; C at 1.5 over [1.6, 2.6]: they overlap at R, both lost.
    Medium m(Protocol("  type: aloha\n"), Ids(3), {}, 1);
    m.Offer(2, Sample(2, 1, 0.0), 0.0);
    m.Advance(1.5, pos);
    m.Offer(3, Sample(3, 1, 1.5), 1.5);
    m.Advance(20.0, pos);
    EXPECT_EQ(m.pair(2, 1).Count(Outcome::kCollision), 1U);
    EXPECT_EQ(m.pair(3, 1).Count(Outcome::kCollision), 1U);
  }
  {
    // Both at 0: C's frame is over [0.1, 1.1], A's over [2, 3]: both received.
    Medium m(Protocol("  type: aloha\n"), Ids(3), {}, 1);
    m.Offer(2, Sample(2, 1, 0.0), 0.0);
    m.Offer(3, Sample(3, 1, 0.0), 0.0);
    m.Advance(20.0, pos);
    EXPECT_EQ(m.pair(2, 1).Count(Outcome::kDelivered), 1U);
    EXPECT_EQ(m.pair(3, 1).Count(Outcome::kDelivered), 1U);
  }
}

TEST(MediumProtocol, BeyondTheRangesNoEffect) {
  // 1 hears 2 (1000 m) but 3 (8000 m) is beyond both ranges: no collision at 1.
  LinkProfile p = Protocol("  type: aloha\n", 256.0, 2000.0);
  p.medium.interference_range_m = 4000.0;
  const std::vector<Vec3> pos = {Vec3(0, 0, 0), Vec3(1000, 0, 0), Vec3(8000, 0, 0)};
  Medium m(p, Ids(3), {}, 1);
  m.Offer(2, Sample(2, 1, 0.0), 0.0);
  m.Offer(3, Sample(3, 1, 0.0), 0.0);
  m.Advance(20.0, pos);
  EXPECT_EQ(m.pair(2, 1).Count(Outcome::kDelivered), 1U);
  EXPECT_EQ(m.pair(3, 1).Count(Outcome::kOutOfRange), 1U);
}

// ---------------------------------------------------------------------------------------------
// Physics mode: SINR at a threshold

/// Range at which TL is `extra_db` above TL(d1) (bisection; TL grows with range).
double RangeWithExtraLoss(double d1, double extra_db, double f_khz) {
  const double target = TransmissionLossDb(d1, f_khz) + extra_db;
  double lo = d1;
  double hi = 1e6;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (TransmissionLossDb(mid, f_khz) < target ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

struct SinrCase {
  ArrivalRecord signal;
  ArrivalRecord interferer;
};

/// R (1) at the origin; S (2) at 1000 m with an SNR of 30 dB at R; I (3) on the other side with
/// its level `below_db` under S's. S sends at 0 and I at 0.1 s: the frames overlap at R.
SinrCase RunSinr(double below_db) {
  LinkProfile p =
      MediumProfile("  mode: physics\n  detection_threshold_db: 10\n  sinr_threshold_db: 10\n",
                    "  type: aloha\n", 80.0,
                    "physics:\n  source_level_db: 185\n  frequency_khz: 25\n  bandwidth_khz: 4\n"
                    "  modulation: bfsk\n");
  const PhysicsSpec& phy = p.physics;
  const double noise = AmbientNoiseDb(phy.frequency_khz, phy.shipping, phy.wind_mps) +
                       10.0 * std::log10(phy.bandwidth_khz * 1000.0);
  const double d1 = 1000.0;
  p.physics.source_level_db = 30.0 + TransmissionLossDb(d1, phy.frequency_khz) + noise;
  const double d2 = RangeWithExtraLoss(d1, below_db, phy.frequency_khz);
  const std::vector<Vec3> pos = {Vec3(0, 0, 0), Vec3(d1, 0, 0), Vec3(0, -d2, 0)};
  Medium m(p, Ids(3), {{2, 1}}, 3);
  m.EnableRecords();
  m.Offer(2, Sample(2, 1, 0.0), 0.0);
  m.Advance(0.1, pos);
  m.Offer(3, Sample(3, 1, 0.1), 0.1);
  m.Advance(100.0, pos);
  SinrCase out;
  for (const ArrivalRecord& r : m.TakeRecords()) {
    if (r.dst != 1) continue;
    (r.src == 2 ? out.signal : out.interferer) = r;
  }
  return out;
}

TEST(MediumPhysics, InterfererTenDbBelowFailsAt996) {
  const SinrCase c = RunSinr(10.0);
  // 30 - 10 log10(1 + 10^2) = 9.957 dB < 10 dB.
  EXPECT_NEAR(c.signal.sinr_db, 30.0 - 10.0 * std::log10(1.0 + 100.0), 1e-6);
  EXPECT_NEAR(c.signal.sinr_db, 9.96, 0.005);
  EXPECT_EQ(c.signal.outcome, Outcome::kCollision);
  EXPECT_EQ(c.interferer.outcome, Outcome::kCollision);  // arrived while R was locked
}

TEST(MediumPhysics, InterfererElevenDbBelowPassesAt1095) {
  const SinrCase c = RunSinr(11.0);
  EXPECT_NEAR(c.signal.sinr_db, 30.0 - 10.0 * std::log10(1.0 + std::pow(10.0, 1.9)), 1e-6);
  EXPECT_NEAR(c.signal.sinr_db, 10.95, 0.005);
  EXPECT_EQ(c.signal.outcome, Outcome::kDelivered);
}

TEST(MediumPhysics, EqualPowerDestroysBoth) {
  const SinrCase c = RunSinr(0.0);
  EXPECT_NEAR(c.signal.sinr_db, 30.0 - 10.0 * std::log10(1.0 + 1000.0), 1e-6);
  EXPECT_EQ(c.signal.outcome, Outcome::kCollision);
  EXPECT_EQ(c.interferer.outcome, Outcome::kCollision);
}

TEST(MediumPhysics, AloneAtThirtyDbIsDelivered) {
  LinkProfile p = MediumProfile("  mode: physics\n", "  type: aloha\n", 80.0,
                                "physics:\n  source_level_db: 185\n  frequency_khz: 25\n"
                                "  bandwidth_khz: 4\n  modulation: bfsk\n");
  const std::vector<Vec3> pos = {Vec3(0, 0, 0), Vec3(1000, 0, 0), Vec3(0, 200000, 0)};
  Medium m(p, Ids(3), {{2, 1}, {2, 3}}, 3);
  m.Offer(2, Sample(2, 1, 0.0), 0.0);
  const auto due = m.Advance(1000.0, pos);
  ASSERT_EQ(due.size(), 1U);
  EXPECT_EQ(due[0].dst, 1);
  EXPECT_EQ(m.pair(2, 3).Count(Outcome::kOutOfRange), 1U);  // 200 km: below detection in silence
}

TEST(MediumPhysics, LiveNoiseLevelChangeActsOnTheNextFrames) {
  LinkProfile p = MediumProfile("  mode: physics\n", "  type: aloha\n", 80.0,
                                "physics:\n  source_level_db: 185\n  frequency_khz: 25\n"
                                "  bandwidth_khz: 4\n  modulation: bfsk\n");
  const std::vector<Vec3> pos = {Vec3(0, 0, 0), Vec3(3000, 0, 0)};
  Medium m(p, Ids(2), {{2, 1}}, 3);
  m.Offer(2, Sample(2, 1, 0.0), 0.0);
  m.Advance(10.0, pos);
  EXPECT_EQ(m.pair(2, 1).Count(Outcome::kDelivered), 1U);
  // 60 dB more noise (a live `noise_offset_db`): the same frame no longer stands out of it.
  p.medium.noise_offset_db = 60.0;
  ASSERT_TRUE(m.SetProfile(p).empty());
  m.Offer(2, Sample(2, 2, 10.0), 10.0);
  m.Advance(20.0, pos);
  EXPECT_EQ(m.pair(2, 1).Count(Outcome::kDelivered), 1U);
  EXPECT_EQ(m.pair(2, 1).Count(Outcome::kOutOfRange), 1U);  // below detection even in silence
}

// ---------------------------------------------------------------------------------------------
// Pure ALOHA: S = G [e^(-lambda T) / (1 + lambda T)]^(N-1), G = N lambda T / (1 + lambda T)

double PureAlohaS(int n, double lt) {
  const double g = n * lt / (1.0 + lt);
  return g * std::pow(std::exp(-lt) / (1.0 + lt), n - 1);
}

/// N senders at the origin, Poisson offers of rate lambda each (airtime T = 1 s), a passive
/// receiver 100 m away; the fraction of time it receives a frame.
double SimulatePureAloha(int n, double lt, double duration, std::uint64_t seed) {
  Medium m(Protocol("  type: aloha\n"), Ids(n + 1), {}, seed);
  std::vector<Vec3> pos(static_cast<std::size_t>(n + 1), Vec3::Zero());
  pos.back() = Vec3(100, 0, 0);
  Rng rng(seed);
  std::vector<double> next(static_cast<std::size_t>(n));
  for (double& t : next) t = -std::log1p(-Uniform01(rng)) / lt;
  std::uint32_t seq = 0;
  while (true) {
    const auto it = std::min_element(next.begin(), next.end());
    if (*it > duration) break;
    const int node = static_cast<int>(it - next.begin()) + 1;
    m.Advance(*it, pos);
    m.Offer(node, Sample(node, ++seq, *it), *it);
    *it += -std::log1p(-Uniform01(rng)) / lt;
  }
  m.Advance(duration + 100.0, pos);
  std::uint64_t ok = 0;
  for (int i = 1; i <= n; ++i) ok += m.pair(i, n + 1).Count(Outcome::kDelivered);
  return static_cast<double>(ok) / duration;
}

TEST(MediumAloha, ClosedFormValues) {
  EXPECT_NEAR(PureAlohaS(4, 0.125), 0.2145, 5e-5);
  EXPECT_NEAR(PureAlohaS(4, 0.25), 0.1935, 5e-5);
  EXPECT_NEAR(PureAlohaS(50, 0.01), 0.1863, 5e-5);
  // For large N at fixed G the throughput tends to G e^(-2G) (peak 1/(2e) = 0.184 at G = 0.5).
  for (const double g : {0.25, 0.5, 1.0}) {
    const int n = 100000;
    const double lt = g / (n - g);  // N lt / (1 + lt) = g
    EXPECT_NEAR(PureAlohaS(n, lt), g * std::exp(-2.0 * g), 1e-5) << g;
  }
}

struct AlohaCase {
  int n;
  double lt;
  double duration;
};

class MediumPureAloha : public ::testing::TestWithParam<AlohaCase> {};

TEST_P(MediumPureAloha, ThroughputMatchesTheClosedForm) {
  const AlohaCase c = GetParam();
  const double s_exact = PureAlohaS(c.n, c.lt);
  const double s = SimulatePureAloha(c.n, c.lt, c.duration, 2024);
  // Bound: 4 sigma of a success fraction over duration/T independent frame times.
  const double bound = 4.0 * std::sqrt(s_exact * (1.0 - s_exact) / c.duration);
  EXPECT_NEAR(s, s_exact, bound) << "N = " << c.n << ", lambda T = " << c.lt;
  std::printf("pure ALOHA N=%d lambdaT=%.3f: simulated S=%.4f, closed form %.4f (+-%.4f)\n", c.n,
              c.lt, s, s_exact, bound);
}

INSTANTIATE_TEST_SUITE_P(Golden, MediumPureAloha,
                         ::testing::Values(AlohaCase{4, 0.125, 20000.0},
                                           AlohaCase{4, 0.25, 20000.0},
                                           AlohaCase{50, 0.01, 20000.0}));

// ---------------------------------------------------------------------------------------------
// Slotted ALOHA: S = N p (1 - p)^(N-1) per slot

TEST(MediumSlottedAloha, SaturatedThroughputMatchesTheClosedForm) {
  const int n = 4;
  const double p = 0.25;
  const int slots = 40000;
  // Slots of 1.1 s for 1 s frames: a frame and the next slot's never touch at the receiver.
  Medium m(Protocol("  type: slotted_aloha\n  probability: 0.25\n  slot_s: 1.1\n"), Ids(n + 1), {},
           99);
  std::vector<Vec3> pos(n + 1, Vec3::Zero());
  pos.back() = Vec3(100, 0, 0);
  std::uint32_t seq = 0;
  for (int k = 0; k < slots; ++k) {
    const double t = 1.1 * k;
    for (int i = 1; i <= n; ++i) m.Offer(i, Sample(i, ++seq, t), t);  // saturated
    m.Advance(t, pos);
  }
  m.Advance(1.1 * slots + 10.0, pos);
  std::uint64_t ok = 0;
  for (int i = 1; i <= n; ++i) ok += m.pair(i, n + 1).Count(Outcome::kDelivered);
  const double s = static_cast<double>(ok) / slots;
  const double s_exact = n * p * std::pow(1.0 - p, n - 1);
  EXPECT_NEAR(s_exact, 0.4219, 5e-5);
  const double bound = 4.0 * std::sqrt(s_exact * (1.0 - s_exact) / slots);
  EXPECT_NEAR(s, s_exact, bound);
  std::printf("slotted ALOHA N=4 p=0.25: simulated S=%.4f, closed form %.4f (+-%.4f)\n", s, s_exact,
              bound);
}

}  // namespace
}  // namespace auvsim::channel
