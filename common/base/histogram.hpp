// The one histogram of the project: bounded memory, no allocation, exact count, mean, min and
// max; quantiles from log-spaced bins (kBinsPerDecade per decade between 10^MinExp and
// 10^MaxExp, plus an underflow and an overflow bin), interpolated inside the bin (in log scale),
// so a quantile away from the ends is within RelativeResolution() of the true value.
// Add takes no logarithm: the double's exponent and top mantissa bits index a table of the first
// bin each slice of an octave falls in (a slice is narrower than a bin), and one or two
// comparisons with the bins' bounds finish it. The tables are shared by every instance.
// Instances: link delays (DelayHistogram, 0.1 ms .. 10^4 s), an agent's tick times and wake-up
// lateness (TickHistogram, 0.1 us .. 10 s).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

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
      i = LogBin(d) + 1;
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
  static constexpr int kSliceBits = 7;  // 128 slices an octave: < 0.8 % wide, < a bin
  static constexpr int kExpMin = (MinExp * 3322) / 1000 - 2;  // below log2(10^MinExp)
  static constexpr int kExpMax = (MaxExp * 3322) / 1000 + 2;  // above log2(10^MaxExp)
  static constexpr std::size_t kSlices = static_cast<std::size_t>(kExpMax - kExpMin + 1)
                                         << kSliceBits;

  struct Tables {
    std::array<double, kLogBins + 1> bound{};    // log bin b covers [bound[b], bound[b + 1])
    std::array<std::uint16_t, kSlices> first{};  // the log bin of each slice's lowest value
  };
  static_assert(kLogBins < 65535);

  /// The biased exponent and top mantissa bits of a positive double: the slice it falls in,
  /// counted from 2^kExpMin.
  static std::size_t Slice(double d) {
    std::uint64_t bits = 0;
    std::memcpy(&bits, &d, sizeof bits);
    return static_cast<std::size_t>((bits >> (52 - kSliceBits)) -
                                    (static_cast<std::uint64_t>(kExpMin + 1023) << kSliceBits));
  }

  static Tables MakeTables() {
    Tables t;
    const double lo = std::pow(10.0, MinExp);
    for (std::size_t b = 0; b < kLogBins; ++b) {
      t.bound[b] = lo * std::pow(10.0, static_cast<double>(b) / kBinsPerDecade);
    }
    t.bound[kLogBins] = std::pow(10.0, MaxExp);
    std::size_t b = 0;
    for (std::size_t s = 0; s < kSlices; ++s) {
      const std::uint64_t bits = (static_cast<std::uint64_t>(kExpMin + 1023) << 52) +
                                 (static_cast<std::uint64_t>(s) << (52 - kSliceBits));
      double low = 0.0;
      std::memcpy(&low, &bits, sizeof low);
      while (b + 1 < kLogBins && low >= t.bound[b + 1]) ++b;
      t.first[s] = static_cast<std::uint16_t>(b);
    }
    return t;
  }
  static inline const Tables kTables = MakeTables();

  /// The log bin (0 .. kLogBins - 1) of d in [kMinS, kMaxS).
  static std::size_t LogBin(double d) {
    std::size_t b = kTables.first[Slice(d)];
    while (d >= kTables.bound[b + 1]) ++b;
    return b;
  }

  /// Bin i (1..kLogBins) covers [BinLow(i), BinLow(i + 1)).
  [[nodiscard]] static double BinLow(std::size_t i) { return kTables.bound[i - 1]; }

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
