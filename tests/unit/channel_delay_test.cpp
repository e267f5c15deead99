// The per-link channel model's delays: fixed parts, the jitter models' moments and quantiles
// (4-sigma bounds plus the delay histogram's resolution, fixed seeds), correlated jitter, and
// FIFO order unless reordering is on.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "common/base/rng.hpp"
#include "common/channel/link_model.hpp"
#include "common/channel/link_profile.hpp"
#include "tests/unit/channel_test_support.hpp"

namespace auvsim::channel {
namespace {

using namespace test_support;  // NOLINT(google-build-using-namespace)

// ---------------------------------------------------------------------------------------------
// Delay

TEST(ChannelDelay, FixedPartsAddUp) {
  LinkProfile p = Quiet();
  p.latency_s = 0.2;
  p.propagation = true;
  p.sound_speed_mps = 1500.0;
  p.modem = {true, 256.0, 256, false, 0};  // 1 s on the air
  LinkModel m(p, 1);
  const SampleFate f = m.Submit(Sample(1, 10.0), 10.0, 1500.0);
  ASSERT_TRUE(f.delivered());
  EXPECT_DOUBLE_EQ(f.t_air_start, 10.0);
  EXPECT_DOUBLE_EQ(f.t_rx, 10.0 + 1.0 + 0.2 + 1.0);
  // ~0.67 ms of travel per metre at 1500 m/s (docs/design.md: "~0.7 ms per metre").
  LinkModel q(Quiet(), 1);
  LinkProfile prop = Quiet();
  prop.propagation = true;
  q.SetProfile(prop);
  EXPECT_NEAR(q.Submit(Sample(1, 0.0), 0.0, 1.0).t_rx, 1.0 / 1500.0, 1e-15);
}

TEST(ChannelDelay, UniformJitterMomentsAndQuantiles) {
  LinkProfile p = Quiet();
  p.latency_s = 0.2;
  p.propagation = true;
  p.modem = {true, 256.0, 256, false, 0};  // airtime 1 s, no capacity limit
  p.jitter.model = JitterModel::kUniform;
  p.jitter.min_s = 0.1;
  p.jitter.max_s = 0.5;
  LinkModel m(p, LinkSeed(9, 1, 2));
  constexpr int kN = 50000;
  const double n = kN;
  // Two seconds apart, wider than the jitter spread: FIFO never holds a sample back.
  const auto d = Delays(RunLink(m, kN, 1500.0, 2.0), 2.0);
  ASSERT_EQ(d.size(), static_cast<std::size_t>(kN));
  const double fixed = 0.2 + 1.0 + 1.0, w = 0.4;
  const double sd = w / std::sqrt(12.0);
  EXPECT_NEAR(Mean(d), fixed + 0.3, 4.0 * sd / std::sqrt(n));
  // sd(s^2) = sqrt((mu4 - sigma^4) / n), mu4 = w^4 / 80 for a uniform; sd(s) ~ sd(s^2) / 2s.
  const double sd_var = std::sqrt((std::pow(w, 4) / 80.0 - std::pow(sd, 4)) / n);
  EXPECT_NEAR(StdDev(d), sd, 4.0 * sd_var / (2.0 * sd));
  EXPECT_GE(*std::min_element(d.begin(), d.end()), fixed + 0.1);
  EXPECT_LT(*std::max_element(d.begin(), d.end()), fixed + 0.5);

  // Quantiles from the link's bounded-memory histogram: estimator sd sqrt(q(1-q)/n) / pdf with
  // pdf = 1/w, plus the histogram's resolution.
  m.Due(kInf);
  const DelayHistogram& h = m.delay();
  EXPECT_EQ(h.count(), static_cast<std::uint64_t>(kN));
  EXPECT_NEAR(h.mean(), Mean(d), 1e-9);
  for (const double q : {0.5, 0.99}) {
    const double x = fixed + 0.1 + q * w;
    const double tol =
        4.0 * std::sqrt(q * (1 - q) / n) * w + DelayHistogram::RelativeResolution() * x;
    EXPECT_NEAR(h.Quantile(q), x, tol) << "q = " << q;
  }
  EXPECT_LE(h.max(), fixed + 0.5);
}

TEST(ChannelDelay, NormalJitterMomentsAndQuantiles) {
  LinkProfile p = Quiet();
  p.latency_s = 0.1;
  p.jitter.model = JitterModel::kNormal;
  p.jitter.mean_s = 0.3;
  p.jitter.sd_s = 0.05;  // 6 sd above 0: the censoring at 0 does not matter
  LinkModel m(p, LinkSeed(9, 2, 1));
  constexpr int kN = 50000;
  const double n = kN;
  const auto d = Delays(RunLink(m, kN));
  ASSERT_EQ(d.size(), static_cast<std::size_t>(kN));
  EXPECT_NEAR(Mean(d), 0.4, 4.0 * 0.05 / std::sqrt(n));
  EXPECT_NEAR(StdDev(d), 0.05, 4.0 * 0.05 / std::sqrt(2.0 * n));  // sd(s) ~ sigma / sqrt(2n)
  m.Due(kInf);
  const DelayHistogram& h = m.delay();
  // (q, z_q, standard normal pdf at z_q)
  struct Q {
    double q, z, pdf;
  };
  for (const Q& c : {Q{0.5, 0.0, 0.398942}, Q{0.99, 2.326348, 0.026652}}) {
    const double x = 0.4 + 0.05 * c.z;
    const double tol = 4.0 * std::sqrt(c.q * (1 - c.q) / n) * 0.05 / c.pdf +
                       DelayHistogram::RelativeResolution() * x;
    EXPECT_NEAR(h.Quantile(c.q), x, tol) << "q = " << c.q;
  }
}

TEST(ChannelDelay, ParetoJitterMedianAndSupport) {
  LinkProfile p = Quiet();
  p.jitter.model = JitterModel::kPareto;
  p.jitter.scale_s = 0.05;
  p.jitter.shape = 2.5;
  p.reorder = true;  // keep the heavy tail from holding later samples back
  LinkModel m(p, 77);
  constexpr int kN = 50000;
  auto d = Delays(RunLink(m, kN));
  EXPECT_GE(*std::min_element(d.begin(), d.end()), 0.05);
  std::nth_element(d.begin(), d.begin() + kN / 2, d.end());
  const double median = 0.05 * std::pow(2.0, 1.0 / 2.5);
  const double pdf = 2.5 * std::pow(0.05, 2.5) / std::pow(median, 3.5);
  EXPECT_NEAR(d[kN / 2], median, 4.0 * std::sqrt(0.25 / kN) / pdf);
}

TEST(ChannelDelay, CorrelatedJitterKeepsItsMarginalAndHasLagOneCorrelation) {
  LinkProfile p = Quiet();
  p.jitter.model = JitterModel::kNormal;
  p.jitter.mean_s = 1.0;
  p.jitter.sd_s = 0.1;
  p.jitter.correlation = 0.8;
  p.reorder = true;
  LinkModel m(p, 5);
  constexpr int kN = 50000;
  const double n = kN;
  const auto d = Delays(RunLink(m, kN));
  const double mean = Mean(d);
  // The mean of an AR(1) sequence has variance sigma^2/n (1 + rho)/(1 - rho).
  EXPECT_NEAR(mean, 1.0, 4.0 * 0.1 * std::sqrt(9.0 / n));
  // sd(s^2) of an AR(1) normal sequence is 2 sigma^4 / n (1 + rho^2) / (1 - rho^2); sd(s) is
  // that over 2 sigma.
  EXPECT_NEAR(StdDev(d), 0.1, 4.0 * 0.1 * std::sqrt((1.0 + 0.64) / (1.0 - 0.64) / (2.0 * n)));
  double num = 0.0, den = 0.0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    den += (d[i] - mean) * (d[i] - mean);
    if (i > 0) num += (d[i] - mean) * (d[i - 1] - mean);
  }
  // Sample lag-1 autocorrelation of an AR(1): sd ~ sqrt((1 - rho^2) / n).
  EXPECT_NEAR(num / den, 0.8, 4.0 * std::sqrt((1.0 - 0.64) / n));

  // A correlated uniform jitter stays inside its bounds with its mean.
  LinkProfile u = p;
  u.jitter = {};
  u.jitter.model = JitterModel::kUniform;
  u.jitter.min_s = 0.2;
  u.jitter.max_s = 0.6;
  u.jitter.correlation = 0.5;
  LinkModel mu(u, 6);
  const auto du = Delays(RunLink(mu, kN));
  EXPECT_GE(*std::min_element(du.begin(), du.end()), 0.2);
  EXPECT_LT(*std::max_element(du.begin(), du.end()), 0.6);
  // Latent lag-1 correlation 0.5 -> variance inflation below (1 + 0.5)/(1 - 0.5) = 3.
  EXPECT_NEAR(Mean(du), 0.4, 4.0 * (0.4 / std::sqrt(12.0)) * std::sqrt(3.0 / n));
}

TEST(ChannelDelay, FifoUnlessReorderIsEnabled) {
  LinkProfile p = Quiet();
  p.jitter.model = JitterModel::kUniform;
  p.jitter.min_s = 0.0;
  p.jitter.max_s = 2.0;  // much wider than the 0.1 s between samples
  constexpr int kN = 5000;
  LinkModel fifo(p, 3);
  const auto f = RunLink(fifo, kN, 100.0, 0.1);
  for (std::size_t i = 1; i < f.size(); ++i) ASSERT_GE(f[i].t_rx, f[i - 1].t_rx) << i;

  p.reorder = true;
  LinkModel any(p, 3);
  const auto g = RunLink(any, kN, 100.0, 0.1);
  int inversions = 0;
  for (std::size_t i = 1; i < g.size(); ++i) inversions += g[i].t_rx < g[i - 1].t_rx ? 1 : 0;
  // For two i.i.d. jitters 2 s wide and 0.1 s apart, P(inversion) = (1 - 0.05)^2 / 2 ~ 0.45.
  EXPECT_GT(inversions, kN / 4);
  // Same seed, same draws: FIFO only raises delivery times.
  for (std::size_t i = 0; i < f.size(); ++i) ASSERT_GE(f[i].t_rx, g[i].t_rx);
}

}  // namespace
}  // namespace auvsim::channel
