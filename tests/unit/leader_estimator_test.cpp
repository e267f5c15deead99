// Leader estimators (common/model/leader_estimator.hpp) against closed forms: a constant-velocity
// leader, a constant acceleration (the alpha-beta lag a T^2 (1 - alpha) / beta, derived below),
// and a leader on a circle (hold: the chord; constant velocity: a tau (tau + T) / 2; turn rate:
// exact); and the same estimators behind LeaderInput, as both engines use them.
#include "common/model/leader_estimator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "common/model/leader_input.hpp"

namespace auvsim {
namespace {

// Steady state of the alpha-beta filter on x(t) = a t^2 / 2, frames every T: with the errors
// e = x_hat - x and d = v_hat - v constant, the velocity update gives r = a T^2 / beta and the
// position update e = -(1 - alpha) r, so the smoothed estimate lags by a T^2 (1 - alpha) / beta.
TEST(AlphaBetaTracker, ConstantAccelerationLagMatchesClosedForm) {
  for (const double T : {0.5, 1.0, 2.0}) {
    const double a = 0.04;
    AlphaBetaTracker f;
    for (int k = 0; k < 4000; ++k) {
      const double t = k * T;
      f.Update(Vec3(0.5 * a * t * t, 0.0, 0.0), t);
    }
    const double t = 3999 * T;
    const AlphaBetaGains g = f.gains();
    const double lag = a * T * T * (1.0 - g.alpha) / g.beta;
    EXPECT_NEAR(f.position().x() - 0.5 * a * t * t, -lag, 1e-6 * (1.0 + lag)) << "T " << T;
    EXPECT_GT(lag, 1e-4) << "T " << T << ": a lag too small to tell the filter apart";
  }
}

TEST(AlphaBetaTracker, ConstantVelocityHasNoSteadyError) {
  const Vec3 v(1.0, 0.5, -0.1);
  const Vec3 p0(3.0, -2.0, 5.0);
  AlphaBetaTracker f;
  for (int k = 0; k < 50; ++k) f.Update(p0 + v * (0.7 * k), 0.7 * k);
  const double t_last = 0.7 * 49;
  for (const double age : {0.0, 1.0, 6.0}) {
    const Vec3 truth = p0 + v * (t_last + age);
    EXPECT_LT((f.Estimate(t_last + age) - truth).norm(), 1e-9) << "age " << age;
  }
}

TEST(AlphaBetaTracker, GainsFromTheUpdateIntervalAreStable) {
  double last_alpha = 0.0;
  for (const double T : {0.01, 0.1, 1.0, 3.2, 10.0}) {
    const AlphaBetaGains g =
        KalataGains(AlphaBetaTracker::kManoeuvreMps2 * T * T / AlphaBetaTracker::kPositionNoiseM);
    EXPECT_GT(g.alpha, last_alpha) << "slower frames weigh the newest more";
    EXPECT_GT(g.alpha, 0.0);
    EXPECT_LT(g.alpha, 2.0);
    EXPECT_GT(g.beta, 0.0);
    EXPECT_LT(g.beta, 4.0 - 2.0 * g.alpha);  // Sklansky's stability triangle
    last_alpha = g.alpha;
  }
  // lambda = 1: alpha 3/4, beta 1/2 (Kalata's closed form at a round value).
  EXPECT_NEAR(KalataGains(1.0).alpha, 0.75, 1e-12);
  EXPECT_NEAR(KalataGains(1.0).beta, 0.5, 1e-12);
}

struct Circle {
  double radius = 20.0, speed = 1.0;
  [[nodiscard]] double w() const { return speed / radius; }
  [[nodiscard]] Vec3 At(double t) const {
    return Vec3(radius * std::sin(w() * t), radius * (1.0 - std::cos(w() * t)), 5.0);
  }
};

TEST(TurnRatePredictor, ExactOnACircle) {
  const Circle c;
  TurnRatePredictor p;
  const double T = 2.0;
  for (int k = 0; k < 10; ++k) p.Update(c.At(k * T), k * T);
  EXPECT_NEAR(p.turn_rate(), c.w(), 1e-12);
  for (const double age : {0.0, 1.0, 3.2, 10.0}) {
    const double t = 9 * T + age;
    EXPECT_LT((p.Estimate(t) - c.At(t)).norm(), 1e-9) << "age " << age;
  }
}

// Frames quantised to 0.1 m (a compact message), 1 s apart on a 30 m circle at 1 m/s: each 1 m
// chord's heading is off by up to ~0.1 rad. The turn rate from the two newest chords alone
// (their heading change over the 1 s between their midpoints) is computed here; the fit over
// five chords must at least halve its worst error.
TEST(TurnRatePredictor, FitOverFiveChordsToleratesQuantisedFrames) {
  Circle c;
  c.radius = 30.0;
  const auto q = [](const Vec3& x) {
    return Vec3(0.1 * std::round(x.x() / 0.1), 0.1 * std::round(x.y() / 0.1), x.z());
  };
  const auto heading = [](const Vec3& a, const Vec3& b) {
    return std::atan2(b.y() - a.y(), b.x() - a.x());
  };
  TurnRatePredictor p;
  double worst_fit = 0.0, worst_two = 0.0;
  for (int k = 0; k < 200; ++k) {
    p.Update(q(c.At(k)), k);
    if (k < TurnRatePredictor::kFrames) continue;
    worst_fit = std::max(worst_fit, std::abs(p.turn_rate() - c.w()));
    const double d = std::remainder(
        heading(q(c.At(k - 1)), q(c.At(k))) - heading(q(c.At(k - 2)), q(c.At(k - 1))),
        2.0 * std::numbers::pi);
    worst_two = std::max(worst_two, std::abs(d / 1.0 - c.w()));
  }
  EXPECT_LT(worst_fit, 0.5 * worst_two) << "fit " << worst_fit << ", two chords " << worst_two;
  RecordProperty("worst_fit_radps", std::to_string(worst_fit));
  RecordProperty("worst_two_chords_radps", std::to_string(worst_two));
  EXPECT_GT(worst_fit, 1e-4) << "quantisation must show, or the test proves nothing";
}

TEST(TurnRatePredictor, StraightLegIsConstantVelocity) {
  TurnRatePredictor p;
  const Vec3 v(1.0, 0.5, 0.0);
  for (int k = 0; k < 5; ++k) p.Update(v * k, k);
  EXPECT_NEAR(p.turn_rate(), 0.0, 1e-12);
  EXPECT_LT((p.Estimate(7.5) - v * 7.5).norm(), 1e-9);
}

// Between frames on the circle: hold misses by the chord 2 R sin(w tau / 2); the constant-
// velocity prediction from the two newest frames by ~ a tau (tau + T) / 2 (a = V^2 / R, its
// velocity is the tangent half a frame back); the alpha-beta tracker lies between the two.
TEST(LeaderInput, EachPolicyOnACircle) {
  const Circle c;
  const double T = 1.0, tau = 2.0, a = c.speed * c.speed / c.radius;
  const auto error = [&](LeaderInputPolicy policy) {
    PositionLimits limits;
    LeaderInput in(1, policy, limits);
    std::uint32_t seq = 0;
    for (int k = 0; k < 200; ++k) {
      PositionSample s;
      s.src = 1;
      s.seq = ++seq;
      s.t_tx = k * T;
      s.p_N = c.At(s.t_tx);
      EXPECT_EQ(in.Offer(s, s.t_tx), SampleVerdict::kAccepted);
    }
    const double t = 199 * T + tau;
    return (in.Estimate(t) - c.At(t)).norm();
  };
  const double hold = error(LeaderInputPolicy::kHold);
  const double predict = error(LeaderInputPolicy::kPredict);
  const double alpha_beta = error(LeaderInputPolicy::kAlphaBeta);
  const double turn_rate = error(LeaderInputPolicy::kTurnRate);
  EXPECT_NEAR(hold, 2.0 * c.radius * std::sin(c.w() * tau / 2.0), 1e-9);
  EXPECT_NEAR(predict, a * tau * (tau + T) / 2.0, 0.05 * a * tau * (tau + T) / 2.0);
  EXPECT_LT(turn_rate, 1e-9);
  EXPECT_LT(alpha_beta, hold);
  EXPECT_GT(alpha_beta, turn_rate);
}

TEST(LeaderInput, PolicyNamesRoundTrip) {
  for (const LeaderInputPolicy p : {LeaderInputPolicy::kHold, LeaderInputPolicy::kPredict,
                                    LeaderInputPolicy::kAlphaBeta, LeaderInputPolicy::kTurnRate}) {
    const auto back = ParseLeaderInputPolicy(LeaderInputPolicyName(p));
    ASSERT_TRUE(back.has_value());
    EXPECT_EQ(*back, p);
  }
  EXPECT_FALSE(ParseLeaderInputPolicy("kalman").has_value());
}

}  // namespace
}  // namespace auvsim
