// Real-time loop statistics of an agent: wake-up lateness (jitter) and tick durations, kept in
// fixed histograms (1 us bins up to 100 ms) so the loop never allocates.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>

namespace auvsim {

class LatencyHistogram {
 public:
  static constexpr int kBins = 100000;  // 1 us each, the last bin holds everything above
  void Add(double seconds) {
    const double us = std::max(0.0, seconds * 1e6);
    const auto bin = static_cast<std::size_t>(std::min(us, static_cast<double>(kBins - 1)));
    ++counts_[bin];
    ++n_;
    max_ = std::max(max_, seconds);
  }
  /// Quantile q in [0, 1] (s), to 1 us.
  [[nodiscard]] double Quantile(double q) const {
    if (n_ == 0) return 0.0;
    const auto target = static_cast<std::uint64_t>(q * static_cast<double>(n_ - 1)) + 1;
    std::uint64_t seen = 0;
    for (std::size_t i = 0; i < counts_.size(); ++i) {
      seen += counts_[i];
      if (seen >= target) return static_cast<double>(i) * 1e-6;
    }
    return max_;
  }
  [[nodiscard]] double max() const { return max_; }
  [[nodiscard]] std::uint64_t count() const { return n_; }

 private:
  std::array<std::uint32_t, kBins> counts_{};
  std::uint64_t n_ = 0;
  double max_ = 0.0;
};

}  // namespace auvsim
