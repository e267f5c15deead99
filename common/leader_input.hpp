// A follower's view of its leader: validates every received position sample and turns the
// accepted ones into the leader position the virtual trajectory needs at any instant, by the
// scenario's policy (hold the newest, or predict it at constant velocity).
#pragma once

#include <cstdint>

#include "common/scenario.hpp"
#include "common/types.hpp"

namespace auvsim {

enum class SampleVerdict {
  kAccepted,
  kStale,     // not newer than the newest accepted (reordered, duplicated or replayed)
  kRejected,  // not finite, implausible, from a vehicle that is not this follower's leader
};

struct LeaderInputCounters {
  std::uint64_t accepted = 0;
  std::uint64_t stale = 0;
  std::uint64_t rejected = 0;
};

class LeaderInput {
 public:
  /// `max_abs_coord_m`: positions beyond it are implausible; `max_future_s`: a sample stamped
  /// further than this in the future of the receiver's clock is rejected.
  LeaderInput(int leader_id, LeaderInputPolicy policy, double max_abs_coord_m = 1.0e6,
              double max_future_s = 1.0);

  /// Validates and, if accepted, stores a sample received at sim time t_now.
  SampleVerdict Offer(const PositionSample& s, double t_now);

  [[nodiscard]] bool has_sample() const { return count_ > 0; }
  /// Leader position at sim time t by the policy; requires has_sample().
  [[nodiscard]] Vec3 Estimate(double t) const;
  /// Age of the newest accepted sample at t (t - t_tx), +inf before the first one.
  [[nodiscard]] double InformationAge(double t) const;
  [[nodiscard]] const LeaderInputCounters& counters() const { return counters_; }
  [[nodiscard]] const PositionSample& newest() const { return newest_; }
  [[nodiscard]] int leader_id() const { return leader_id_; }
  [[nodiscard]] LeaderInputPolicy policy() const { return policy_; }

 private:
  int leader_id_;
  LeaderInputPolicy policy_;
  double max_abs_coord_m_;
  double max_future_s_;
  int count_ = 0;
  PositionSample newest_;
  PositionSample previous_;
  LeaderInputCounters counters_;
};

}  // namespace auvsim
