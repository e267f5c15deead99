// Elementary functions the control laws evaluate at every RK4 stage, where glibc's generic
// versions dominate the cost (std::tanh ~11 ns against ~4 ns for std::exp on this machine,
// bench/engine_bench.cpp BM_Tanh*): six tanh per follower evaluation were a fifth of it.
#pragma once

#include <cmath>

#include "common/base/types.hpp"

namespace auvsim {

/// tanh(x) = sign(x) (1 - 2 / (exp(2|x|) + 1)). Absolute error below 4.5e-16 (2 ulp of 1)
/// for every finite x (tests/unit/fast_math_test.cpp), which is what its users need: the
/// sliding-mode term xi tanh(s / kappa), eq. (17), and alpha_1, alpha_2 of (21)-(22) are
/// added to O(1) terms. Relative accuracy near 0 is worse than std::tanh's (for |x| < 1e-3
/// the result carries the same absolute, not relative, error). Exactly odd; +-1 beyond
/// |x| ~ 19; NaN stays NaN.
///
/// exp only where it can change the result: from |x| > 20 on, exp(2|x|) > exp(40) > 2^55, so
/// 2 / (e + 1) < 2^-54 (half an ulp below 1) and 1 - 2 / (e + 1) rounds to 1 exactly; the
/// saturated sliding-mode term of a transient skips the exp and returns the same +-1.
inline double FastTanh(double x) {
  const double a = std::fabs(x);
  if (a > 20.0) return std::copysign(1.0, x);
  const double e = std::exp(2.0 * a);
  return std::copysign(1.0 - 2.0 / (e + 1.0), x);
}

/// FastTanh of each component.
inline Vec3 FastTanh(const Vec3& v) { return {FastTanh(v(0)), FastTanh(v(1)), FastTanh(v(2))}; }

}  // namespace auvsim
