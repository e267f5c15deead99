// Estimators of a leader's position between its frames, for a follower's leader input
// (leader_input.hpp): each is fed the accepted samples in time order (their own stamps t_tx)
// and answers the leader position at any later instant. Pure and deterministic; the in-process
// engine and the agent process both reach them through LeaderInput.
//
// * AlphaBetaTracker: the alpha-beta (g-h) filter per axis (Sklansky 1957), with the gains of
//   Kalata's tracking index (1984) for the interval T between the two newest frames:
//   lambda = sigma_w T^2 / sigma_v, sigma_w the leader's manoeuvre acceleration and sigma_v the
//   position noise (below). Predict x_p = x + T v, residual r = z - x_p, update x = x_p + alpha
//   r, v = v + (beta / T) r. A constant-velocity leader is tracked without error; a constant
//   acceleration a leaves the smoothed estimate a T^2 (1 - alpha) / beta behind.
// * TurnRatePredictor: constant speed and turn rate in the horizontal plane, from the newest
//   kFrames frames: each chord's heading is the tangent's at the middle of its interval (on an
//   arc flown at constant speed and rate), so a least-squares line through the chord headings
//   against their midpoint times gives the turn rate (its slope) and the heading at the newest
//   frame; extrapolated along the arc from the newest frame, depth at constant rate. Fitting
//   several chords instead of two averages out the heading noise of short, quantised chords.
//   Exact on a leader turning at a constant rate and speed; a straight leg is the constant-
//   velocity limit.
#pragma once

#include <array>

#include "common/base/types.hpp"

namespace auvsim {

/// Gains of one alpha-beta step for the tracking index lambda (Kalata 1984).
struct AlphaBetaGains {
  double alpha = 1.0;
  double beta = 0.0;
};
AlphaBetaGains KalataGains(double lambda);

class AlphaBetaTracker {
 public:
  /// Stated assumptions: the leader manoeuvres at up to ~0.05 m/s^2 (a 20 m turn at 1 m/s),
  /// and its reported position is good to ~0.05 m (navigation and quantisation).
  static constexpr double kManoeuvreMps2 = 0.05;
  static constexpr double kPositionNoiseM = 0.05;

  /// A frame z stamped t (later than the previous one). The first frame sets the position,
  /// the second the velocity (two-point start); the filter runs from the third on.
  void Update(const Vec3& z, double t);
  /// The leader position at t (>= the newest stamp): x + v (t - t_newest).
  [[nodiscard]] Vec3 Estimate(double t) const;
  [[nodiscard]] int frames() const { return frames_; }
  [[nodiscard]] const Vec3& position() const { return x_; }
  [[nodiscard]] const Vec3& velocity() const { return v_; }
  [[nodiscard]] const AlphaBetaGains& gains() const { return gains_; }

 private:
  int frames_ = 0;
  double t_ = 0.0;
  Vec3 x_ = Vec3::Zero();
  Vec3 v_ = Vec3::Zero();
  AlphaBetaGains gains_;
};

class TurnRatePredictor {
 public:
  static constexpr int kFrames = 6;  // frames kept: 5 chords for the fit

  /// A frame z stamped t (later than the previous one).
  void Update(const Vec3& z, double t);
  /// The leader position at t: along the arc of constant speed and turn rate from the newest
  /// frame (three frames or more), at constant velocity (two), or the newest frame (one).
  [[nodiscard]] Vec3 Estimate(double t) const;
  /// Turn rate (rad/s, about +z of NED: positive turns north towards east) of the fit.
  [[nodiscard]] double turn_rate() const { return Fit().rate; }
  [[nodiscard]] int frames() const { return frames_; }

 private:
  struct HeadingFit {
    double rate = 0.0;     // slope of the chord headings (rad/s)
    double heading = 0.0;  // the line at the newest frame's time (rad)
    bool ok = false;       // every chord long enough to have a heading, two chords or more
  };
  [[nodiscard]] HeadingFit Fit() const;

  int frames_ = 0;
  std::array<Vec3, kFrames> p_{};  // newest last
  std::array<double, kFrames> t_{};
};

}  // namespace auvsim
