#include "common/leader_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace auvsim {
namespace {

constexpr double kMinChordM = 1e-9;     // below this a chord has no heading (leader at rest)
constexpr double kStraightRads = 1e-9;  // turn rates below this are a straight leg

double WrapPi(double a) { return std::remainder(a, 2.0 * std::numbers::pi); }

}  // namespace

AlphaBetaGains KalataGains(double lambda) {
  // Kalata (1984), the steady-state Kalman gains of the constant-velocity model with white
  // acceleration: alpha, beta as functions of the tracking index.
  const double l = std::max(lambda, 0.0);
  const double root = std::sqrt(l * l + 8.0 * l);
  AlphaBetaGains g;
  g.alpha = -(l * l + 8.0 * l - (l + 4.0) * root) / 8.0;
  g.beta = (l * l + 4.0 * l - l * root) / 4.0;
  return g;
}

void AlphaBetaTracker::Update(const Vec3& z, double t) {
  if (frames_ == 0) {
    x_ = z;
  } else if (frames_ == 1) {
    const double dt = t - t_;
    if (dt > 0.0) v_ = (z - x_) / dt;
    x_ = z;
  } else {
    const double dt = t - t_;
    if (!(dt > 0.0)) return;
    gains_ = KalataGains(kManoeuvreMps2 * dt * dt / kPositionNoiseM);
    const Vec3 predicted = x_ + dt * v_;
    const Vec3 r = z - predicted;
    x_ = predicted + gains_.alpha * r;
    v_ += (gains_.beta / dt) * r;
  }
  t_ = t;
  ++frames_;
}

Vec3 AlphaBetaTracker::Estimate(double t) const { return x_ + v_ * (t - t_); }

void TurnRatePredictor::Update(const Vec3& z, double t) {
  if (frames_ > 0 && !(t > t_[2])) return;
  p_[0] = p_[1];
  p_[1] = p_[2];
  p_[2] = z;
  t_[0] = t_[1];
  t_[1] = t_[2];
  t_[2] = t;
  if (frames_ < 3) ++frames_;
}

double TurnRatePredictor::turn_rate() const {
  if (frames_ < 3) return 0.0;
  const Vec3 c1 = p_[1] - p_[0];
  const Vec3 c2 = p_[2] - p_[1];
  if (c1.head<2>().norm() < kMinChordM || c2.head<2>().norm() < kMinChordM) return 0.0;
  // Each chord's heading is the tangent's at the middle of its interval (exactly, on an arc
  // flown at constant speed and rate).
  const double dpsi = WrapPi(std::atan2(c2.y(), c2.x()) - std::atan2(c1.y(), c1.x()));
  return dpsi / (0.5 * (t_[2] - t_[0]));
}

Vec3 TurnRatePredictor::Estimate(double t) const {
  if (frames_ < 2) return p_[2];
  const double dt = t_[2] - t_[1];
  const double tau = t - t_[2];
  const Vec3 chord = p_[2] - p_[1];
  Vec3 out = p_[2];
  out.z() += chord.z() / dt * tau;
  const double length = chord.head<2>().norm();
  if (length < kMinChordM) return out;
  const double w = turn_rate();
  const double psi_mid = std::atan2(chord.y(), chord.x());
  if (std::abs(w) < kStraightRads) {
    out.head<2>() += chord.head<2>() / dt * tau;
    return out;
  }
  // The chord of an arc is shorter than the arc: speed = chord / dt * (h / sin h), h = w dt / 2.
  const double h = 0.5 * w * dt;
  const double speed = length / dt * h / std::sin(h);
  const double psi = psi_mid + h;  // heading at the newest frame
  out.x() += speed / w * (std::sin(psi + w * tau) - std::sin(psi));
  out.y() += speed / w * (std::cos(psi) - std::cos(psi + w * tau));
  return out;
}

}  // namespace auvsim
