// FastTanh (common/base/fast_math.hpp) against std::tanh: the absolute accuracy the control laws
// rely on, oddness, the limits, and NaN; and its exp, ExpForTanh, against glibc's.
#include "common/base/fast_math.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace auvsim {
namespace {

/// |a - b| in units in the last place of b.
double Ulps(double a, double b) {
  return std::abs(a - b) / (std::nextafter(b, std::numeric_limits<double>::infinity()) - b);
}

TEST(ExpForTanh, WithinOneUlpOfGlibcsExpOverItsRange) {
  std::mt19937_64 g(7);
  std::uniform_real_distribution<double> wide(0.0, 40.0), narrow(0.0, 1e-3);
  double worst = 0.0, at = 0.0;
  long differing = 0;
  const long n = 2'000'000;
  for (long i = 0; i < n; ++i) {
    const double x = i % 2 == 0 ? wide(g) : narrow(g);
    const double u = Ulps(ExpForTanh(x), std::exp(x));
    if (u > 0.0) ++differing;
    if (u > worst) {
      worst = u;
      at = x;
    }
  }
  for (double x = 0.0; x <= 40.0; x += 1.0 / 1024.0) {  // the multiples of ln 2 / 2 included
    const double u = Ulps(ExpForTanh(x), std::exp(x));
    if (u > worst) {
      worst = u;
      at = x;
    }
  }
  EXPECT_LE(worst, 1.0) << "at x = " << at;
  EXPECT_LT(differing, n / 10);  // measured: about 5 %
  EXPECT_EQ(ExpForTanh(0.0), 1.0);
  EXPECT_TRUE(std::isnan(ExpForTanh(std::numeric_limits<double>::quiet_NaN())));
}

TEST(FastTanh, AbsoluteErrorBelowTwoUlpOfOneEverywhere) {
  double worst = 0.0, at = 0.0;
  for (double x = -25.0; x <= 25.0; x += 1.0 / 4096.0) {
    for (double y : {x, x * 1e-6, x * 1e-12}) {  // also near 0, where the form cancels
      const double err = std::abs(FastTanh(y) - std::tanh(y));
      if (err > worst) {
        worst = err;
        at = y;
      }
    }
  }
  EXPECT_LE(worst, 4.5e-16) << "at x = " << at;
}

// Beyond |x| = 20 FastTanh returns +-1 without calling exp: the same bits as the formula.
TEST(FastTanh, SaturatedShortcutGivesTheFormulasBits) {
  for (double x = 19.0; x <= 60.0; x += 1.0 / 1024.0) {
    for (double y : {x, -x}) {
      const double formula = std::copysign(1.0 - 2.0 / (ExpForTanh(2.0 * std::fabs(y)) + 1.0), y);
      EXPECT_EQ(FastTanh(y), formula) << y;
    }
  }
}

TEST(FastTanh, OddLimitsAndNan) {
  for (double x : {1e-300, 1e-8, 0.3, 1.0, 7.5, 18.0, 40.0, 1e300}) {
    EXPECT_EQ(FastTanh(-x), -FastTanh(x)) << x;
  }
  EXPECT_EQ(FastTanh(0.0), 0.0);
  EXPECT_TRUE(std::signbit(FastTanh(-0.0)));
  EXPECT_EQ(FastTanh(50.0), 1.0);
  EXPECT_EQ(FastTanh(-50.0), -1.0);
  EXPECT_EQ(FastTanh(std::numeric_limits<double>::infinity()), 1.0);
  EXPECT_EQ(FastTanh(-std::numeric_limits<double>::infinity()), -1.0);
  EXPECT_TRUE(std::isnan(FastTanh(std::numeric_limits<double>::quiet_NaN())));
  const Vec3 v = FastTanh(Vec3(-1.0, 0.0, 2.0));
  EXPECT_NEAR(v(0), std::tanh(-1.0), 4.5e-16);
  EXPECT_EQ(v(1), 0.0);
  EXPECT_NEAR(v(2), std::tanh(2.0), 4.5e-16);
}

TEST(FastTanh, MonotoneOnAFineGrid) {
  double prev = FastTanh(-20.0);
  for (double x = -20.0; x <= 20.0; x += 1e-3) {
    const double y = FastTanh(x);
    EXPECT_GE(y, prev) << x;
    prev = y;
  }
}

}  // namespace
}  // namespace auvsim
