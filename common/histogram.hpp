// The one histogram of the project: bounded memory, no allocation, exact count, mean, min and
// max; quantiles from log-spaced bins (kBinsPerDecade per decade between 10^MinExp and
// 10^MaxExp, plus an underflow and an overflow bin), interpolated inside the bin (in log scale),
// so a quantile away from the ends is within RelativeResolution() of the true value.
// Instances: link delays (DelayHistogram, 0.1 ms .. 10^4 s), an agent's tick times and wake-up
// lateness (TickHistogram, 0.1 us .. 10 s).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace auvsim {

template <int MinExp, int MaxExp, int BinsPerDecade>
class LogHistogram {
  static_assert(MinExp < MaxExp && BinsPerDecade > 0);

 public:
  static constexpr int kBinsPerDecade = BinsPerDecade;
  static inline const double kMinS = std::pow(10.0, MinExp);
  static inline const double kMaxS = std::pow(10.0, MaxExp);

  /// Adds one value (negative values count as 0).
  void Add(double x) {
    const double d = std::max(x, 0.0);
    std::size_t i = 0;
    if (d >= kMaxS) {
      i = kLogBins + 1;
    } else if (d >= kMinS) {
      const double b = std::floor(std::log10(d / kMinS) * kBinsPerDecade);
      i = std::min(static_cast<std::size_t>(b) + 1, kLogBins);
    }
    ++bins_[i];
    min_ = count_ == 0 ? d : std::min(min_, d);
    max_ = count_ == 0 ? d : std::max(max_, d);
    ++count_;
    sum_ += d;
  }

  [[nodiscard]] std::uint64_t count() const { return count_; }
  [[nodiscard]] double mean() const {
    return count_ > 0 ? sum_ / static_cast<double>(count_) : 0.0;
  }
  [[nodiscard]] double min() const { return count_ > 0 ? min_ : 0.0; }
  [[nodiscard]] double max() const { return count_ > 0 ? max_ : 0.0; }

  /// The q-quantile (q in [0, 1]; 0: the minimum, 1: the maximum, exactly); 0 when empty.
  /// Nearest rank k = ceil(q n) (at least 1), placed inside its bin as if the bin's values were
  /// spread evenly (in log scale for the log bins).
  [[nodiscard]] double Quantile(double q) const {
    if (count_ == 0) return 0.0;
    if (q <= 0.0) return min_;
    if (q >= 1.0) return max_;
    const double k = std::max(1.0, std::ceil(q * static_cast<double>(count_)));
    double before = 0.0;
    for (std::size_t i = 0; i < bins_.size(); ++i) {
      const auto c = static_cast<double>(bins_[i]);
      if (c == 0.0 || before + c < k) {
        before += c;
        continue;
      }
      const double frac = (k - before - 0.5) / c;  // centre of the k-th value's share
      double x = max_;
      if (i == 0) {
        x = frac * kMinS;
      } else if (i <= kLogBins) {
        x = BinLow(i) * std::pow(10.0, frac / kBinsPerDecade);
      }
      return std::clamp(x, min_, max_);
    }
    return max_;
  }

  /// Half the relative width of a bin: the resolution of Quantile away from the ends.
  [[nodiscard]] static double RelativeResolution() {
    return 0.5 * (std::pow(10.0, 1.0 / kBinsPerDecade) - 1.0);
  }

 private:
  static constexpr std::size_t kLogBins =
      static_cast<std::size_t>((MaxExp - MinExp) * BinsPerDecade);
  /// Bin i (1..kLogBins) covers [BinLow(i), BinLow(i + 1)).
  [[nodiscard]] static double BinLow(std::size_t i) {
    return kMinS * std::pow(10.0, static_cast<double>(i - 1) / kBinsPerDecade);
  }

  std::array<std::uint64_t, kLogBins + 2> bins_{};
  std::uint64_t count_ = 0;
  double sum_ = 0.0;
  double min_ = 0.0;
  double max_ = 0.0;
};

/// Link delays (s): 0.1 ms .. 10^4 s, 200 bins per decade (bins 1.16 % wide; 12.8 kB).
using DelayHistogram = LogHistogram<-4, 4, 200>;
/// An agent's tick durations and wake-up lateness (s): 0.1 us .. 10 s (12.8 kB).
using TickHistogram = LogHistogram<-7, 1, 200>;

}  // namespace auvsim
