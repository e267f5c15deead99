#include "common/model/leader_input.hpp"

#include <cmath>
#include <limits>

namespace auvsim {

const char* LeaderInputPolicyName(LeaderInputPolicy policy) {
  for (const auto& [name, p] : kLeaderInputPolicyNames) {
    if (p == policy) return name.data();  // literals: null-terminated
  }
  return "?";
}

std::optional<LeaderInputPolicy> ParseLeaderInputPolicy(std::string_view name) {
  for (const auto& [n, p] : kLeaderInputPolicyNames) {
    if (n == name) return p;
  }
  return std::nullopt;
}

std::string LeaderInputPolicyList() {
  std::string out;
  for (const auto& entry : kLeaderInputPolicyNames) {
    if (!out.empty()) out += ", ";
    out += entry.first;
  }
  return out;
}

const char* RejectReasonName(RejectReason r) {
  switch (r) {
    case RejectReason::kWrongSource:
      return "wrong_source";
    case RejectReason::kNonFinite:
      return "non_finite";
    case RejectReason::kFuture:
      return "future";
    case RejectReason::kBeforeStart:
      return "before_start";
    case RejectReason::kUnreachable:
      return "unreachable";
    case RejectReason::kSeqJump:
      return "seq_jump";
    case RejectReason::kCount:
      break;
  }
  return "?";
}

SequenceGuard::Order SequenceGuard::Classify(std::uint32_t seq) const {
  if (!last_) return Order::kFirst;
  // RFC 1982: the signed 32-bit difference orders two counters across the wrap.
  const auto d = static_cast<std::int32_t>(seq - *last_);
  if (d > 0) return static_cast<std::uint32_t>(d) > kMaxJump ? Order::kJump : Order::kNext;
  return static_cast<std::uint32_t>(-static_cast<std::int64_t>(d)) > kReorderWindow ? Order::kJump
                                                                                    : Order::kOld;
}

SequenceGuard::Result SequenceGuard::Offer(std::uint32_t seq, bool count_from_one) {
  Result r;
  r.order = Classify(seq);
  switch (r.order) {
    case Order::kFirst:
      // A first seq far from 1 is no evidence of loss (poisoned, or a restarted receiver).
      if (count_from_one && !ever_ && seq > 1 && seq - 1 <= kMaxJump) r.missing = seq - 1;
      Commit(seq);
      break;
    case Order::kNext:
      r.missing = static_cast<std::uint32_t>(seq - *last_) - 1u;
      Commit(seq);
      break;
    case Order::kOld:
      break;
    case Order::kJump:
      Resync();
      break;
  }
  return r;
}

void SequenceGuard::Commit(std::uint32_t seq) {
  last_ = seq;
  ever_ = true;
}

void SequenceGuard::Resync() { last_.reset(); }

double ClockToleranceS(double step_s, double time_scale) { return step_s + 0.02 * time_scale; }

PositionValidator::PositionValidator(int src, PositionLimits limits) : src_(src), limits_(limits) {}

SampleVerdict PositionValidator::Check(const PositionSample& s, double t_now, RejectReason* why) {
  const auto reject = [&](RejectReason r) {
    if (why != nullptr) *why = r;
    return SampleVerdict::kRejected;
  };
  if (s.src != src_) return reject(RejectReason::kWrongSource);
  if (!std::isfinite(s.t_tx) || !s.p_N.allFinite()) return reject(RejectReason::kNonFinite);
  if (s.t_tx > t_now + limits_.max_future_s) return reject(RejectReason::kFuture);
  if (s.t_tx < -limits_.max_future_s) return reject(RejectReason::kBeforeStart);
  // Reachable from the previous accepted position, or from the start.
  std::optional<std::pair<Vec3, double>> from;
  if (newest_) {
    from.emplace(newest_->p_N, newest_->t_tx);
  } else if (limits_.start) {
    from.emplace(*limits_.start, 0.0);
  }
  if (from) {
    const double reach = limits_.max_speed_mps * std::abs(s.t_tx - from->second) + limits_.margin_m;
    if ((s.p_N - from->first).norm() > reach) return reject(RejectReason::kUnreachable);
  }
  if (newest_ && s.t_tx <= newest_->t_tx) return SampleVerdict::kStale;
  switch (seq_.Classify(s.seq)) {
    case SequenceGuard::Order::kOld:
      return SampleVerdict::kStale;
    case SequenceGuard::Order::kJump:
      seq_.Resync();
      return reject(RejectReason::kSeqJump);
    case SequenceGuard::Order::kFirst:
    case SequenceGuard::Order::kNext:
      break;
  }
  last_missing_ = seq_.Offer(s.seq).missing;
  newest_ = s;
  return SampleVerdict::kAccepted;
}

LeaderInput::LeaderInput(int leader_id, LeaderInputPolicy policy, PositionLimits limits)
    : leader_id_(leader_id), policy_(policy), validator_(leader_id, limits) {}

SampleVerdict LeaderInput::Offer(const PositionSample& s, double t_now) {
  RejectReason why = RejectReason::kCount;
  const SampleVerdict v = validator_.Check(s, t_now, &why);
  switch (v) {
    case SampleVerdict::kRejected:
      ++counters_.rejected;
      ++counters_.rejected_by[static_cast<std::size_t>(why)];
      break;
    case SampleVerdict::kStale:
      ++counters_.stale;
      break;
    case SampleVerdict::kAccepted:
      previous_ = newest_;
      newest_ = s;
      if (policy_ == LeaderInputPolicy::kAlphaBeta) alpha_beta_.Update(s.p_N, s.t_tx);
      if (policy_ == LeaderInputPolicy::kTurnRate) turn_rate_.Update(s.p_N, s.t_tx);
      ++count_;
      ++counters_.accepted;
      break;
  }
  return v;
}

Vec3 LeaderInput::Estimate(double t) const {
  if (policy_ == LeaderInputPolicy::kAlphaBeta) return alpha_beta_.Estimate(t);
  if (policy_ == LeaderInputPolicy::kTurnRate) return turn_rate_.Estimate(t);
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
