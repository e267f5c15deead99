#include "common/model/leader_estimator.hpp"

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
  if (frames_ > 0 && !(t > t_[kFrames - 1])) return;
  for (int k = 0; k + 1 < kFrames; ++k) {
    p_[static_cast<std::size_t>(k)] = p_[static_cast<std::size_t>(k) + 1];
    t_[static_cast<std::size_t>(k)] = t_[static_cast<std::size_t>(k) + 1];
  }
  p_.back() = z;
  t_.back() = t;
  if (frames_ < kFrames) ++frames_;
}

TurnRatePredictor::HeadingFit TurnRatePredictor::Fit() const {
  HeadingFit f;
  const auto first = static_cast<std::size_t>(kFrames - frames_);
  if (frames_ < 3) return f;
  // Chord headings, unwrapped along the sequence, against their midpoint times.
  std::array<double, kFrames> h{}, m{};
  std::size_t n = 0;
  for (std::size_t k = first; k + 1 < static_cast<std::size_t>(kFrames); ++k, ++n) {
    const Vec3 c = p_[k + 1] - p_[k];
    if (c.head<2>().norm() < kMinChordM) return f;
    const double raw = std::atan2(c.y(), c.x());
    h[n] = n == 0 ? raw : h[n - 1] + WrapPi(raw - h[n - 1]);
    m[n] = 0.5 * (t_[k] + t_[k + 1]);
  }
  double hm = 0.0, mm = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    hm += h[k] / static_cast<double>(n);
    mm += m[k] / static_cast<double>(n);
  }
  double sxy = 0.0, sxx = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    sxy += (m[k] - mm) * (h[k] - hm);
    sxx += (m[k] - mm) * (m[k] - mm);
  }
  if (!(sxx > 0.0)) return f;
  f.rate = sxy / sxx;
  f.heading = hm + f.rate * (t_.back() - mm);
  f.ok = true;
  return f;
}

Vec3 TurnRatePredictor::Estimate(double t) const {
  if (frames_ < 2) return p_.back();
  const Vec3& newest = p_[kFrames - 1];
  const Vec3 chord = newest - p_[kFrames - 2];
  const double dt = t_[kFrames - 1] - t_[kFrames - 2];
  const double tau = t - t_[kFrames - 1];
  Vec3 out = newest;
  out.z() += chord.z() / dt * tau;
  const double length = chord.head<2>().norm();
  if (length < kMinChordM) return out;
  const HeadingFit fit = Fit();
  const double w = fit.ok ? fit.rate : 0.0;
  if (std::abs(w) < kStraightRads) {
    out.head<2>() += chord.head<2>() / dt * tau;
    return out;
  }
  // The chord of an arc is shorter than the arc: speed = chord / dt * (h / sin h), h = w dt / 2.
  const double h = 0.5 * w * dt;
  const double speed = length / dt * h / std::sin(h);
  const double psi = fit.heading;  // heading at the newest frame
  out.x() += speed / w * (std::sin(psi + w * tau) - std::sin(psi));
  out.y() += speed / w * (std::cos(psi) - std::cos(psi + w * tau));
  return out;
}

}  // namespace auvsim
