// Elementary functions the control laws evaluate at every RK4 stage, where glibc's generic
// versions dominate the cost (std::tanh ~11 ns against ~4 ns for std::exp on this machine,
// bench/engine_bench.cpp BM_Tanh*): six tanh per follower evaluation were a fifth of it.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>

#include "common/base/types.hpp"

namespace auvsim {

/// exp(x) for 0 <= x <= 40, the range FastTanh needs (exp(2|x|) below its saturation bound),
/// within 1 ulp of glibc's exp there (tests/unit/fast_math_test.cpp; about 5 % of arguments
/// differ from it by 1 ulp). x = k ln 2 + r with |r| <= ln 2 / 2 (ln 2 in two parts, the high
/// one short enough that k ln2_hi is exact), exp(r) by its Taylor series to r^13, 2^k from the
/// exponent bits. Only additions, multiplications and bit moves, no library call and no
/// branch: a loop of them over vector lanes is a vector of the same doubles in any
/// instruction set (common/model/fleet_kernel.cpp evaluates it so, eight vehicles at once),
/// provided no multiply-add is fused. NaN gives NaN; outside [0, 40] the result is unspecified.
inline double ExpForTanh(double x) {
  constexpr double kLog2e = 1.4426950408889634;
  constexpr double kRound = 0x1.8p52;  // x log2e + kRound: k in the low bits, rounded to nearest
  constexpr double kLn2Hi = 0x1.62e42feep-1;
  constexpr double kLn2Lo = 0x1.a39ef35793c76p-33;
  const double z = x * kLog2e + kRound;
  const double k = z - kRound;
  const double r = (x - k * kLn2Hi) - k * kLn2Lo;
  // exp(r) = 1 + r + r^2 P(r), P(r) = sum_{j=0..11} r^j / (j + 2)!, by Estrin's scheme (pairs,
  // then r^2, r^4, r^8): a third of Horner's chain of dependent operations, and as accurate.
  const double r2 = r * r, r4 = r2 * r2, r8 = r4 * r4;
  const double q0 = 1.0 / 2.0 + r * (1.0 / 6.0);
  const double q1 = 1.0 / 24.0 + r * (1.0 / 120.0);
  const double q2 = 1.0 / 720.0 + r * (1.0 / 5040.0);
  const double q3 = 1.0 / 40320.0 + r * (1.0 / 362880.0);
  const double q4 = 1.0 / 3628800.0 + r * (1.0 / 39916800.0);
  const double q5 = 1.0 / 479001600.0 + r * (1.0 / 6227020800.0);
  const double p = ((q0 + r2 * q1) + r4 * (q2 + r2 * q3)) + r8 * (q4 + r2 * q5);
  const double exp_r = 1.0 + (r + r2 * p);
  // 2^k: k (0..58 here) sits in the low bits of z's representation; 1023 + k is its exponent.
  const std::uint64_t scale = (std::bit_cast<std::uint64_t>(z) + 1023) << 52;
  return exp_r * std::bit_cast<double>(scale);
}

/// tanh(x) = sign(x) (1 - 2 / (exp(2|x|) + 1)). Absolute error below 4.5e-16 (2 ulp of 1)
/// for every finite x (tests/unit/fast_math_test.cpp), which is what its users need: the
/// sliding-mode term xi tanh(s / kappa), eq. (17), and alpha_1, alpha_2 of (21)-(22) are
/// added to O(1) terms. Relative accuracy near 0 is worse than std::tanh's (for |x| < 1e-3
/// the result carries the same absolute, not relative, error). Exactly odd; +-1 beyond
/// |x| ~ 19; NaN stays NaN.
///
/// exp only where it can change the result: from |x| > 20 on, exp(2|x|) > exp(40) > 2^55, so
/// 2 / (e + 1) < 2^-54 (half an ulp below 1) and 1 - 2 / (e + 1) rounds to 1 exactly; the
/// saturated sliding-mode term of a transient skips the exp and returns the same +-1. The exp
/// is ExpForTanh, which a vector of lanes computes to the same bits (fleet_kernel.hpp).
inline double FastTanh(double x) {
  const double a = std::fabs(x);
  if (a > 20.0) return std::copysign(1.0, x);
  const double e = ExpForTanh(2.0 * a);
  return std::copysign(1.0 - 2.0 / (e + 1.0), x);
}

/// FastTanh of each component.
inline Vec3 FastTanh(const Vec3& v) { return {FastTanh(v(0)), FastTanh(v(1)), FastTanh(v(2))}; }

}  // namespace auvsim
