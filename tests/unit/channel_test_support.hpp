// What the channel-model tests share (channel_model_test.cpp, channel_delay_test.cpp): a
// sample, a quiet profile, moments, and a link run over n samples.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <vector>

#include "common/channel/link_model.hpp"
#include "common/channel/link_profile.hpp"

namespace auvsim::channel::test_support {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

inline PositionSample Sample(std::uint32_t seq, double t) {
  PositionSample s;
  s.src = 1;
  s.seq = seq;
  s.t_tx = t;
  return s;
}

/// A profile with no delay and no loss; tests switch on one mechanism at a time.
inline LinkProfile Quiet() {
  LinkProfile p;
  p.name = "test";
  p.propagation = false;
  return p;
}

inline double Mean(const std::vector<double>& x) {
  return std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(x.size());
}

inline double StdDev(const std::vector<double>& x) {
  const double m = Mean(x);
  double ss = 0.0;
  for (const double v : x) ss += (v - m) * (v - m);
  return std::sqrt(ss / static_cast<double>(x.size() - 1));
}

/// 4-sigma bound of a binomial proportion estimated from n trials.
double Binomial4Sigma(double p, double n) { return 4.0 * std::sqrt(p * (1.0 - p) / n); }

/// Runs n samples one second apart at a fixed range and returns the fates.
inline std::vector<SampleFate> RunLink(LinkModel& model, int n, double range_m = 100.0,
                                       double dt = 1.0) {
  std::vector<SampleFate> fates;
  fates.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const double t = dt * i;
    fates.push_back(model.Submit(Sample(static_cast<std::uint32_t>(i + 1), t), t, range_m));
  }
  return fates;
}

inline std::vector<double> Delays(const std::vector<SampleFate>& fates, double dt = 1.0) {
  std::vector<double> d;
  for (std::size_t i = 0; i < fates.size(); ++i) {
    if (fates[i].delivered()) d.push_back(fates[i].t_rx - dt * static_cast<double>(i));
  }
  return d;
}

}  // namespace auvsim::channel::test_support
