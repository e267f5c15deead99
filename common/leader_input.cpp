#include "common/leader_input.hpp"

#include <cmath>
#include <limits>

namespace auvsim {

LeaderInput::LeaderInput(int leader_id, LeaderInputPolicy policy, double max_abs_coord_m,
                         double max_future_s)
    : leader_id_(leader_id),
      policy_(policy),
      max_abs_coord_m_(max_abs_coord_m),
      max_future_s_(max_future_s) {}

SampleVerdict LeaderInput::Offer(const PositionSample& s, double t_now) {
  const bool finite = std::isfinite(s.t_tx) && s.p_N.allFinite();
  const bool plausible = finite && s.p_N.cwiseAbs().maxCoeff() <= max_abs_coord_m_ &&
                         s.t_tx <= t_now + max_future_s_ && s.t_tx >= -max_future_s_;
  if (s.src != leader_id_ || !plausible) {
    ++counters_.rejected;
    return SampleVerdict::kRejected;
  }
  if (count_ > 0 && (s.t_tx <= newest_.t_tx || s.seq <= newest_.seq)) {
    ++counters_.stale;
    return SampleVerdict::kStale;
  }
  previous_ = newest_;
  newest_ = s;
  ++count_;
  ++counters_.accepted;
  return SampleVerdict::kAccepted;
}

Vec3 LeaderInput::Estimate(double t) const {
  if (policy_ == LeaderInputPolicy::kPredict && count_ >= 2) {
    const double dt = newest_.t_tx - previous_.t_tx;
    if (dt > 0.0) {
      const Vec3 v = (newest_.p_N - previous_.p_N) / dt;
      return newest_.p_N + v * (t - newest_.t_tx);
    }
  }
  return newest_.p_N;
}

double LeaderInput::InformationAge(double t) const {
  return count_ > 0 ? t - newest_.t_tx : std::numeric_limits<double>::infinity();
}

}  // namespace auvsim
