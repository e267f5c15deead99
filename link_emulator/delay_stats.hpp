// Streaming delay statistics of one link: mean and max exactly, quantiles from a histogram
// with log-spaced bins (kBinsPerDecade per decade between kMin and kMax seconds, so a quantile
// is within about 1.2 % of the true value). Fixed memory, no allocation after construction.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

namespace auvsim {

class DelayStats {
 public:
  static constexpr double kMin = 1e-6;  // s; smaller (and negative) delays go to bin 0
  static constexpr double kMax = 1e4;   // s; larger ones go to the last bin
  static constexpr int kBinsPerDecade = 200;
  static constexpr int kBins = 10 * kBinsPerDecade;  // log10(kMax / kMin) decades

  void Add(double delay_s) {
    ++count_;
    sum_ += delay_s;
    max_ = std::max(max_, delay_s);
    bins_[static_cast<std::size_t>(BinOf(delay_s))] += 1;
  }

  [[nodiscard]] std::uint64_t count() const { return count_; }
  [[nodiscard]] double mean() const { return count_ == 0 ? 0.0 : sum_ / Count(); }
  [[nodiscard]] double max() const { return count_ == 0 ? 0.0 : max_; }

  /// The q-quantile (0 < q < 1): the geometric centre of the bin holding it, clamped to the
  /// observed maximum. 0 if empty.
  [[nodiscard]] double Quantile(double q) const {
    if (count_ == 0) return 0.0;
    const double target = std::clamp(q, 0.0, 1.0) * Count();
    double cumulative = 0.0;
    for (int i = 0; i < kBins; ++i) {
      cumulative += static_cast<double>(bins_[static_cast<std::size_t>(i)]);
      if (cumulative >= target && cumulative > 0.0) {
        if (i == 0) return std::min(max_, kMin);
        const double centre = kMin * std::pow(10.0, (i + 0.5) / kBinsPerDecade);
        return std::min(centre, max_);
      }
    }
    return max_;
  }

 private:
  [[nodiscard]] double Count() const { return static_cast<double>(count_); }
  static int BinOf(double d) {
    if (!(d > kMin)) return 0;
    const int i = static_cast<int>(std::floor(std::log10(d / kMin) * kBinsPerDecade));
    return std::clamp(i, 0, kBins - 1);
  }

  std::uint64_t count_ = 0;
  double sum_ = 0.0;
  double max_ = -std::numeric_limits<double>::infinity();
  std::array<std::uint64_t, kBins> bins_{};
};

}  // namespace auvsim
