// The per-link channel model, its random numbers and the delivery scheduler.
//
// Statistical tests use fixed seeds, so they are deterministic; their tolerances are 4-sigma
// bounds of the estimator under the model being tested (a correct model fails such a bound
// with probability ~6e-5 per check for a fresh seed), plus the histogram's resolution where a
// quantile comes from the bounded-memory delay histogram.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <set>
#include <vector>

#include "common/base/rng.hpp"
#include "common/channel/delivery_scheduler.hpp"
#include "common/channel/link_model.hpp"
#include "common/channel/link_profile.hpp"
#include "tests/unit/channel_test_support.hpp"

namespace auvsim::channel {
namespace {

using namespace test_support;  // NOLINT(google-build-using-namespace)

// ---------------------------------------------------------------------------------------------
// Random numbers

TEST(ChannelRng, SplitMix64ReferenceValue) {
  // First output of SplitMix64 from state 0 (the published reference sequence).
  std::uint64_t state = 0;
  EXPECT_EQ(SplitMix64Next(state), 0xE220A8397B1DCDAFULL);
}

TEST(ChannelRng, SameSeedSameStreamDifferentSeedDifferentStream) {
  Rng a(42), b(42), c(43);
  bool differs = false;
  for (int i = 0; i < 100; ++i) {
    const std::uint64_t x = a();
    EXPECT_EQ(x, b());
    differs = differs || x != c();
  }
  EXPECT_TRUE(differs);
}

TEST(ChannelRng, DistributionMoments) {
  Rng g(7);
  constexpr int kN = 200000;
  const double n = kN;
  std::vector<double> u(kN), z(kN), par(kN);
  for (int i = 0; i < kN; ++i) {
    u[static_cast<std::size_t>(i)] = Uniform01(g);
    z[static_cast<std::size_t>(i)] = StandardNormal(g);
    par[static_cast<std::size_t>(i)] = Pareto(g, 2.0, 3.0);
  }
  EXPECT_GE(*std::min_element(u.begin(), u.end()), 0.0);
  EXPECT_LT(*std::max_element(u.begin(), u.end()), 1.0);
  EXPECT_NEAR(Mean(u), 0.5, 4.0 * std::sqrt(1.0 / 12.0 / n));
  EXPECT_NEAR(Mean(z), 0.0, 4.0 / std::sqrt(n));
  // Sample variance of a normal: sd(s^2) = sqrt(2 / n).
  EXPECT_NEAR(StdDev(z) * StdDev(z), 1.0, 4.0 * std::sqrt(2.0 / n));
  // Pareto(scale 2, shape 3): support [2, inf), median 2 * 2^(1/3). Median estimator sd is
  // sqrt(1/4 / n) / pdf(median), pdf(x) = shape scale^shape / x^(shape + 1).
  EXPECT_GE(*std::min_element(par.begin(), par.end()), 2.0);
  std::nth_element(par.begin(), par.begin() + kN / 2, par.end());
  const double median = 2.0 * std::cbrt(2.0);
  const double pdf = 3.0 * 8.0 / std::pow(median, 4.0);
  EXPECT_NEAR(par[kN / 2], median, 4.0 * std::sqrt(0.25 / n) / pdf);
  EXPECT_DOUBLE_EQ(Uniform(g, 3.0, 3.0), 3.0);
  EXPECT_FALSE(Bernoulli(g, 0.0));
  EXPECT_TRUE(Bernoulli(g, 1.0));
}

TEST(ChannelRng, LinkSeedsAreDistinctAndDirected) {
  std::set<std::uint64_t> seen;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    for (int src = 1; src <= 10; ++src) {
      for (int dst = 1; dst <= 10; ++dst) seen.insert(LinkSeed(seed, src, dst));
    }
  }
  EXPECT_EQ(seen.size(), 300U);
  EXPECT_NE(LinkSeed(1, 1, 2), LinkSeed(1, 2, 1));
  EXPECT_EQ(LinkSeed(5, 3, 4), LinkSeed(5, 3, 4));
}

// ---------------------------------------------------------------------------------------------
// Loss

TEST(ChannelLoss, BernoulliRate) {
  LinkProfile p = Quiet();
  p.loss.model = RandomLossModel::kBernoulli;
  p.loss.probability = 0.2;
  LinkModel m(p, LinkSeed(1, 1, 2));
  constexpr int kN = 100000;
  RunLink(m, kN);
  const double rate = static_cast<double>(m.counters().Dropped(DropReason::kLossRandom)) / kN;
  EXPECT_NEAR(rate, 0.2, Binomial4Sigma(0.2, kN));
  EXPECT_EQ(m.counters().dropped, m.counters().Dropped(DropReason::kLossRandom));
}

/// Mean loss of a Gilbert-Elliott channel and the 4-sigma bound of its estimate over n packets.
/// The loss indicator's autocovariance at lag k >= 1 is (h_b - h_g)^2 pi_G pi_B lambda^k with
/// lambda = 1 - p - r, so Var(mean) ~ [h(1 - h) + 2 (h_b - h_g)^2 pi_G pi_B lambda / (1 - lambda)]
/// / n.
struct GeExpectation {
  double loss;
  double bound;
};
GeExpectation GeMeanLoss(const RandomLossSpec& l, double n) {
  const double pi_b = l.p_good_to_bad / (l.p_good_to_bad + l.r_bad_to_good);
  const double pi_g = 1.0 - pi_b;
  const double h = pi_g * l.loss_good + pi_b * l.loss_bad;
  const double lambda = 1.0 - l.p_good_to_bad - l.r_bad_to_good;
  const double dh = l.loss_bad - l.loss_good;
  const double var = h * (1.0 - h) + 2.0 * dh * dh * pi_g * pi_b * lambda / (1.0 - lambda);
  return {h, 4.0 * std::sqrt(var / n)};
}

TEST(ChannelLoss, GilbertElliottLossRateAndBurstLength) {
  LinkProfile p = Quiet();
  p.loss.model = RandomLossModel::kGilbertElliott;
  p.loss.p_good_to_bad = 0.05;
  p.loss.r_bad_to_good = 0.25;
  p.loss.loss_good = 0.0;  // with h_g = 0 and h_b = 1 a run of losses is a stay in "bad"
  p.loss.loss_bad = 1.0;
  LinkModel m(p, LinkSeed(2, 1, 2));
  constexpr int kN = 200000;
  const auto fates = RunLink(m, kN);
  const auto expected = GeMeanLoss(p.loss, kN);
  EXPECT_NEAR(expected.loss, 0.05 / 0.30, 1e-15);  // pi_B = p / (p + r)
  const double rate = static_cast<double>(m.counters().Dropped(DropReason::kLossBurst)) / kN;
  EXPECT_NEAR(rate, expected.loss, expected.bound);

  // Burst lengths are geometric with mean 1/r = 4 and variance (1 - r)/r^2 = 12.
  std::vector<double> bursts;
  int run = 0;
  for (const auto& f : fates) {
    if (!f.delivered()) {
      ++run;
    } else if (run > 0) {
      bursts.push_back(run);
      run = 0;
    }
  }
  ASSERT_GT(bursts.size(), 1000U);
  const double r = p.loss.r_bad_to_good;
  const double bound = 4.0 * std::sqrt((1.0 - r) / (r * r) / static_cast<double>(bursts.size()));
  EXPECT_NEAR(Mean(bursts), 1.0 / r, bound);
}

TEST(ChannelLoss, GilbertElliottGeneralLossProbabilities) {
  LinkProfile p = Quiet();
  p.loss.model = RandomLossModel::kGilbertElliott;
  p.loss.p_good_to_bad = 0.02;
  p.loss.r_bad_to_good = 0.1;
  p.loss.loss_good = 0.02;
  p.loss.loss_bad = 0.7;
  LinkModel m(p, LinkSeed(3, 4, 5));
  constexpr int kN = 300000;
  RunLink(m, kN);
  const auto expected = GeMeanLoss(p.loss, kN);  // 5/6 * 0.02 + 1/6 * 0.7 = 0.1333
  const double rate = static_cast<double>(m.counters().Dropped(DropReason::kLossBurst)) / kN;
  EXPECT_NEAR(rate, expected.loss, expected.bound);
}

TEST(ChannelLoss, RangeTableInterpolatesAndClamps) {
  LinkProfile p = Quiet();
  EXPECT_DOUBLE_EQ(RangeLossProbability(p, 500.0), 0.0);
  p.range_loss = {{100.0, 0.1}, {300.0, 0.5}, {500.0, 0.5}, {700.0, 1.0}};
  EXPECT_DOUBLE_EQ(RangeLossProbability(p, 0.0), 0.1);
  EXPECT_DOUBLE_EQ(RangeLossProbability(p, 100.0), 0.1);
  EXPECT_DOUBLE_EQ(RangeLossProbability(p, 200.0), 0.3);
  EXPECT_DOUBLE_EQ(RangeLossProbability(p, 400.0), 0.5);
  EXPECT_DOUBLE_EQ(RangeLossProbability(p, 650.0), 0.875);
  EXPECT_DOUBLE_EQ(RangeLossProbability(p, 1e6), 1.0);

  LinkModel m(p, 11);
  constexpr int kN = 50000;
  RunLink(m, kN, 200.0);
  const double rate = static_cast<double>(m.counters().Dropped(DropReason::kLossRange)) / kN;
  EXPECT_NEAR(rate, 0.3, Binomial4Sigma(0.3, kN));
  LinkModel far(p, 12);
  RunLink(far, 1000, 800.0);
  EXPECT_EQ(far.counters().Dropped(DropReason::kLossRange), 1000U);
}

TEST(ChannelLoss, BlackoutWindowIsHalfOpen) {
  LinkProfile p = Quiet();
  p.blackouts = {{10.0, 20.0}};
  LinkModel m(p, 1);
  for (int i = 0; i <= 60; ++i) {
    const double t = 0.5 * i;
    const SampleFate f = m.Submit(Sample(static_cast<std::uint32_t>(i + 1), t), t, 50.0);
    const bool inside = t >= 10.0 && t < 20.0;
    EXPECT_EQ(f.drop == DropReason::kBlackout, inside) << "t = " << t;
    EXPECT_EQ(f.delivered(), !inside) << "t = " << t;
  }
  EXPECT_EQ(m.counters().Dropped(DropReason::kBlackout), 20U);
}

TEST(ChannelLoss, PhysicsPerAtTheFiftyPercentRange) {
  LinkProfile p = Quiet();
  p.modem = {true, 80.0, 256, false, 0};
  p.physics_enabled = true;
  const double r50 = RangeAtPer(p, 0.5);
  LinkModel m(p, 21);
  constexpr int kN = 40000;
  const auto fates = RunLink(m, kN, r50, 4.0);
  EXPECT_NEAR(fates.front().packet_error_rate, 0.5, 1e-6);
  const double rate = static_cast<double>(m.counters().Dropped(DropReason::kPhysicsPer)) / kN;
  EXPECT_NEAR(rate, 0.5, Binomial4Sigma(0.5, kN));
  // Close in, nothing is lost.
  LinkModel near(p, 22);
  RunLink(near, 1000, 100.0, 4.0);
  EXPECT_EQ(near.counters().dropped, 0U);
}

TEST(ChannelLoss, CorruptionCountsAsLoss) {
  LinkProfile p = Quiet();
  p.corrupt_probability = 0.1;
  LinkModel m(p, 31);
  constexpr int kN = 50000;
  RunLink(m, kN);
  const double rate = static_cast<double>(m.counters().Dropped(DropReason::kCorrupted)) / kN;
  EXPECT_NEAR(rate, 0.1, Binomial4Sigma(0.1, kN));
  EXPECT_EQ(m.counters().dropped, m.counters().Dropped(DropReason::kCorrupted));
}

TEST(ChannelLoss, DuplicatesArriveLaterAndAreCountedApart) {
  LinkProfile p = Quiet();
  p.duplicate_probability = 0.1;
  p.duplicate_delay_s = 0.25;
  LinkModel m(p, 41);
  constexpr int kN = 50000;
  const auto fates = RunLink(m, kN);
  int dups = 0;
  for (const auto& f : fates) {
    ASSERT_TRUE(f.delivered());
    if (f.t_rx_duplicate) {
      ++dups;
      EXPECT_DOUBLE_EQ(*f.t_rx_duplicate, f.t_rx + 0.25);
    }
  }
  EXPECT_EQ(static_cast<std::uint64_t>(dups), m.counters().duplicated);
  EXPECT_NEAR(static_cast<double>(dups) / kN, 0.1, Binomial4Sigma(0.1, kN));
  m.Due(kInf);
  EXPECT_EQ(m.counters().delivered, static_cast<std::uint64_t>(kN));  // duplicates not included
  EXPECT_EQ(m.counters().duplicates_delivered, m.counters().duplicated);
  EXPECT_TRUE(m.counters().Consistent());
}

// ---------------------------------------------------------------------------------------------
// Capacity

TEST(ChannelCapacity, HalfDuplexWithoutQueueDropsWhileOnTheAir) {
  LinkProfile p = Quiet();
  p.modem = {true, 80.0, 256, true, 0};  // WHOI FSK: 32 bytes = 3.2 s on the air
  LinkModel m(p, 1);
  const auto f = RunLink(m, 8);
  for (const int i : {0, 4}) {
    EXPECT_TRUE(f[static_cast<std::size_t>(i)].delivered()) << i;
    EXPECT_DOUBLE_EQ(f[static_cast<std::size_t>(i)].t_rx, i + 3.2);
  }
  for (const int i : {1, 2, 3, 5, 6, 7}) {
    EXPECT_EQ(f[static_cast<std::size_t>(i)].drop, DropReason::kBusy) << i;
  }
  EXPECT_EQ(m.counters().Dropped(DropReason::kBusy), 6U);
}

TEST(ChannelCapacity, BoundedQueue) {
  LinkProfile p = Quiet();
  p.modem = {true, 80.0, 256, true, 2};
  LinkModel m(p, 1);
  const auto f = RunLink(m, 8);
  // t=0 on air 0-3.2; t=1 queued (3.2-6.4); t=2 queued (6.4-9.6); t=3 queue full; t=4 the
  // 3.2 s packet has left the queue -> queued (9.6-12.8); t=5, 6 full; t=7 queued (12.8-16).
  const std::vector<double> start = {0.0, 3.2, 6.4, -1, 9.6, -1, -1, 12.8};
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (start[i] < 0) {
      EXPECT_EQ(f[i].drop, DropReason::kQueueOverflow) << i;
    } else {
      ASSERT_TRUE(f[i].delivered()) << i;
      EXPECT_NEAR(f[i].t_air_start, start[i], 1e-12) << i;
      EXPECT_NEAR(f[i].t_rx, start[i] + 3.2, 1e-12) << i;
    }
  }
  EXPECT_EQ(m.counters().Dropped(DropReason::kQueueOverflow), 3U);
  EXPECT_NEAR(m.modem_free_at(), 16.0, 1e-12);
  EXPECT_EQ(m.QueuedAt(7.0), 2U);  // 9.6 and 12.8 are still waiting
}

TEST(ChannelCapacity, FullDuplexHasNoLimit) {
  LinkProfile p = Quiet();
  p.modem = {true, 80.0, 256, false, 0};
  LinkModel m(p, 1);
  const auto f = RunLink(m, 10);
  for (std::size_t i = 0; i < f.size(); ++i) {
    EXPECT_TRUE(f[i].delivered());
    EXPECT_DOUBLE_EQ(f[i].t_rx, static_cast<double>(i) + 3.2);
  }
}

// ---------------------------------------------------------------------------------------------
// Accounting and determinism

LinkProfile Everything() {
  LinkProfile p;
  p.name = "everything";
  p.latency_s = 0.2;
  p.jitter.model = JitterModel::kPareto;
  p.jitter.scale_s = 0.05;
  p.jitter.shape = 2.0;
  p.jitter.correlation = 0.5;
  p.modem = {true, 512.0, 256, true, 2};  // 0.5 s on the air
  p.loss.model = RandomLossModel::kGilbertElliott;
  p.loss.p_good_to_bad = 0.05;
  p.loss.r_bad_to_good = 0.3;
  p.loss.loss_good = 0.02;
  p.loss.loss_bad = 0.8;
  p.range_loss = {{0.0, 0.0}, {8000.0, 0.2}};
  p.blackouts = {{100.0, 130.0}, {500.0, 520.0}};
  p.duplicate_probability = 0.05;
  p.duplicate_delay_s = 1.0;
  p.corrupt_probability = 0.02;
  p.physics_enabled = true;
  p.physics.source_level_db = 170.0;
  p.physics.shipping = 1.0;
  p.physics.wind_mps = 10.0;
  p.physics.modulation = Modulation::kBfsk;
  return p;
}

TEST(ChannelAccounting, SentEqualsDeliveredPlusDroppedPlusInFlightAtEveryStep) {
  LinkModel m(Everything(), LinkSeed(1, 2, 3));
  DeliveryScheduler sched;
  Rng step_rng(99);
  double t = 0.0;
  for (std::uint32_t i = 1; i <= 20000; ++i) {
    t += Uniform(step_rng, 0.05, 0.6);  // offered faster than the modem at times: queue drops
    const double range = 100.0 + 7900.0 * (0.5 + 0.5 * std::sin(t / 80.0));
    const PositionSample s = Sample(i, t);
    const SampleFate f = m.Submit(s, t, range);
    sched.Schedule(2, s, f);
    ASSERT_TRUE(m.counters().Consistent()) << "after submit " << i;
    // The owner hands over what is due, possibly a little late.
    const double now = t - Uniform(step_rng, 0.0, 0.3);
    const auto due = sched.PopAllDue(now);
    EXPECT_EQ(m.Due(now), due.size());
    const LinkCounters& c = m.counters();
    ASSERT_TRUE(c.Consistent()) << "after due " << i;
    ASSERT_EQ(sched.size(), c.in_flight + c.duplicates_in_flight);
  }
  m.Due(kInf);
  const LinkCounters& c = m.counters();
  EXPECT_EQ(c.in_flight, 0U);
  EXPECT_EQ(c.sent, 20000U);
  EXPECT_EQ(c.sent, c.delivered + c.dropped);
  EXPECT_EQ(m.delay().count(), c.delivered);
  // Every mechanism of the profile was exercised.
  for (const DropReason r :
       {DropReason::kLossBurst, DropReason::kLossRange, DropReason::kBlackout,
        DropReason::kPhysicsPer, DropReason::kCorrupted, DropReason::kQueueOverflow}) {
    EXPECT_GT(c.Dropped(r), 0U) << DropReasonName(r);
  }
  EXPECT_GT(c.duplicated, 0U);
}

std::vector<SampleFate> RunEverything(std::uint64_t seed) {
  LinkModel m(Everything(), seed);
  std::vector<SampleFate> fates;
  for (std::uint32_t i = 1; i <= 3000; ++i) {
    const double t = 0.4 * i;
    fates.push_back(m.Submit(Sample(i, t), t, 200.0 + 2.0 * i));
  }
  return fates;
}

bool SameFates(const std::vector<SampleFate>& a, const std::vector<SampleFate>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].drop != b[i].drop || a[i].t_rx != b[i].t_rx ||
        a[i].t_rx_duplicate != b[i].t_rx_duplicate || a[i].t_air_start != b[i].t_air_start) {
      return false;
    }
  }
  return true;
}

TEST(ChannelDeterminism, SameSeedSameFatesOtherLinkOtherStream) {
  const auto a = RunEverything(LinkSeed(7, 1, 2));
  const auto b = RunEverything(LinkSeed(7, 1, 2));
  EXPECT_TRUE(SameFates(a, b));
  EXPECT_FALSE(SameFates(a, RunEverything(LinkSeed(7, 2, 1))));
  EXPECT_FALSE(SameFates(a, RunEverything(LinkSeed(7, 1, 3))));
  EXPECT_FALSE(SameFates(a, RunEverything(LinkSeed(8, 1, 2))));
}

TEST(ChannelDeterminism, ChangingOneLossSettingKeepsTheOthersDraws) {
  // Corruption on or off: the jitter of packets delivered in both runs is the same.
  LinkProfile p = Quiet();
  p.jitter.model = JitterModel::kUniform;
  p.jitter.max_s = 1.0;
  p.reorder = true;
  LinkProfile q = p;
  q.corrupt_probability = 0.3;
  LinkModel a(p, 5), b(q, 5);
  const auto fa = RunLink(a, 2000), fb = RunLink(b, 2000);
  int compared = 0;
  for (std::size_t i = 0; i < fa.size(); ++i) {
    if (fb[i].delivered()) {
      ASSERT_DOUBLE_EQ(fa[i].t_rx, fb[i].t_rx);
      ++compared;
    }
  }
  EXPECT_GT(compared, 1000);
}

TEST(ChannelModel, SetProfileKeepsCountersAndInFlight) {
  LinkProfile slow = Quiet();
  slow.latency_s = 10.0;
  LinkModel m(slow, 1);
  RunLink(m, 5);
  EXPECT_EQ(m.counters().in_flight, 5U);
  LinkProfile lossy = Quiet();
  lossy.loss.model = RandomLossModel::kBernoulli;
  lossy.loss.probability = 1.0;
  m.SetProfile(lossy);
  EXPECT_EQ(m.profile().loss.probability, 1.0);
  m.Submit(Sample(6, 6.0), 6.0, 10.0);
  EXPECT_EQ(m.counters().sent, 6U);
  EXPECT_EQ(m.counters().Dropped(DropReason::kLossRandom), 1U);
  EXPECT_EQ(m.counters().in_flight, 5U);
  EXPECT_EQ(m.NextDue(), 10.0);
  EXPECT_EQ(m.Due(12.5), 3U);  // deliveries at 10, 11, 12
  EXPECT_TRUE(m.counters().Consistent());
}

TEST(ChannelModel, DropReasonNames) {
  std::set<std::string_view> names;
  for (const DropReason r : kAllDropReasons) names.insert(DropReasonName(r));
  EXPECT_EQ(names.size(), kDropReasonCount);
  EXPECT_EQ(DropReasonName(DropReason::kLossRandom), "loss_random");
  EXPECT_EQ(DropReasonName(DropReason::kLossBurst), "loss_burst");
  EXPECT_EQ(DropReasonName(DropReason::kLossRange), "loss_range");
  EXPECT_EQ(DropReasonName(DropReason::kBlackout), "blackout");
  EXPECT_EQ(DropReasonName(DropReason::kPhysicsPer), "physics_per");
  EXPECT_EQ(DropReasonName(DropReason::kCorrupted), "corrupted");
  EXPECT_EQ(DropReasonName(DropReason::kQueueOverflow), "queue_overflow");
  EXPECT_EQ(DropReasonName(DropReason::kBusy), "busy");
}

// ---------------------------------------------------------------------------------------------
// Delay histogram and scheduler

TEST(ChannelDelayHistogram, QuantilesWithinResolution) {
  DelayHistogram h;
  EXPECT_EQ(h.Quantile(0.5), 0.0);
  EXPECT_EQ(h.mean(), 0.0);
  for (int i = 1; i <= 1000; ++i) h.Add(0.001 * i);  // 1 ms .. 1 s
  EXPECT_EQ(h.count(), 1000U);
  EXPECT_NEAR(h.mean(), 0.5005, 1e-12);
  EXPECT_DOUBLE_EQ(h.min(), 0.001);
  EXPECT_DOUBLE_EQ(h.max(), 1.0);
  const double res = DelayHistogram::RelativeResolution();
  EXPECT_LT(res, 0.006);
  // Nearest rank: q = 0.5 -> the 500th value (0.5 s), q = 0.99 -> the 990th (0.99 s).
  EXPECT_NEAR(h.Quantile(0.5), 0.5, 2.0 * res * 0.5);
  EXPECT_NEAR(h.Quantile(0.99), 0.99, 2.0 * res * 0.99);
  EXPECT_DOUBLE_EQ(h.Quantile(1.0), 1.0);
  EXPECT_DOUBLE_EQ(h.Quantile(0.0), 0.001);
  // Out of range values are kept (min / max exact) and negative delays count as 0.
  DelayHistogram e;
  e.Add(-1.0);
  e.Add(0.0);
  e.Add(2e4);
  EXPECT_DOUBLE_EQ(e.min(), 0.0);
  EXPECT_DOUBLE_EQ(e.max(), 2e4);
  EXPECT_DOUBLE_EQ(e.Quantile(1.0), 2e4);
  EXPECT_LE(e.Quantile(0.5), DelayHistogram::kMinS);
}

TEST(ChannelScheduler, PopsByTimeThenInsertionOrder) {
  DeliveryScheduler s;
  EXPECT_TRUE(s.empty());
  EXPECT_FALSE(s.NextTime().has_value());
  s.Push(2.0, 3, Sample(1, 0.0));
  s.Push(1.0, 2, Sample(2, 0.0));
  s.Push(2.0, 4, Sample(3, 0.0));
  s.Push(2.0, 2, Sample(4, 0.0), true);
  s.Push(0.5, 5, Sample(5, 0.0));
  EXPECT_EQ(s.size(), 5U);
  EXPECT_EQ(s.NextTime(), 0.5);
  EXPECT_FALSE(s.PopDue(0.4).has_value());
  const auto first = s.PopDue(0.5);
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(first->dst, 5);
  const auto rest = s.PopAllDue(2.0);
  ASSERT_EQ(rest.size(), 4U);
  EXPECT_EQ(rest[0].sample.seq, 2U);
  EXPECT_EQ(rest[1].sample.seq, 1U);  // equal times: in the order they were pushed
  EXPECT_EQ(rest[2].sample.seq, 3U);
  EXPECT_EQ(rest[3].sample.seq, 4U);
  EXPECT_TRUE(rest[3].duplicate);
  EXPECT_TRUE(s.empty());
}

TEST(ChannelScheduler, ScheduleFateIncludesDuplicateAndSkipsDrops) {
  DeliveryScheduler s;
  SampleFate lost;
  lost.drop = DropReason::kBlackout;
  s.Schedule(2, Sample(1, 0.0), lost);
  EXPECT_TRUE(s.empty());
  SampleFate twice;
  twice.t_rx = 1.0;
  twice.t_rx_duplicate = 1.5;
  s.Schedule(2, Sample(2, 0.0), twice);
  EXPECT_EQ(s.size(), 2U);
  const auto all = s.PopAllDue(kInf);
  EXPECT_FALSE(all[0].duplicate);
  EXPECT_TRUE(all[1].duplicate);
  EXPECT_DOUBLE_EQ(all[1].t_rx, 1.5);
}

}  // namespace
}  // namespace auvsim::channel
