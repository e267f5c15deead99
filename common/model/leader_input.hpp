// What a position sample must satisfy before anything acts on it, wherever it enters (a
// follower's leader input, the link emulator's position_tx), and a follower's view of its
// leader: validated samples turned into the leader position the virtual trajectory needs at
// any instant, by the scenario's policy (hold the newest, predict it at constant velocity, or
// one of the estimators of leader_estimator.hpp: alpha-beta tracker, turn-rate predictor).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include "common/base/messages.hpp"
#include "common/base/types.hpp"
#include "common/model/leader_estimator.hpp"
#include "common/model/scenario.hpp"

namespace auvsim {

/// Every policy with its name as the scenario's leader_input writes it, in the order messages
/// list them: the one table the names come from (the loader's, the sweep's, the search's).
inline constexpr std::array<std::pair<std::string_view, LeaderInputPolicy>, 4>
    kLeaderInputPolicyNames = {{{"hold", LeaderInputPolicy::kHold},
                                {"predict", LeaderInputPolicy::kPredict},
                                {"alpha_beta", LeaderInputPolicy::kAlphaBeta},
                                {"turn_rate", LeaderInputPolicy::kTurnRate}}};
const char* LeaderInputPolicyName(LeaderInputPolicy policy);
std::optional<LeaderInputPolicy> ParseLeaderInputPolicy(std::string_view name);
/// "hold, predict, alpha_beta, turn_rate", for messages.
std::string LeaderInputPolicyList();

enum class SampleVerdict {
  kAccepted,
  kStale,     // not newer than the newest accepted (reordered, duplicated or replayed)
  kRejected,  // invalid: see RejectReason
};

/// Why a sample was rejected (counted per reason).
enum class RejectReason {
  kWrongSource,  // not from the vehicle expected (not this follower's leader, unknown id)
  kNonFinite,    // NaN or infinite time or position
  kFuture,       // stamped later than the receiver's clock plus the clock tolerance
  kBeforeStart,  // stamped before t = 0 (minus the tolerance)
  kUnreachable,  // further from the previous position than the vehicle can travel
  kSeqJump,      // a sequence number too far from the previous one to be real
  kCount
};
inline constexpr int kRejectReasons = static_cast<int>(RejectReason::kCount);
/// "wrong_source", "non_finite", "future", "before_start", "unreachable", "seq_jump".
const char* RejectReasonName(RejectReason r);

using RejectCounts = std::array<std::uint64_t, kRejectReasons>;

/// Per-sender sequence numbers that one hostile or restarted sender cannot poison. Serial
/// number arithmetic (RFC 1982) on the 32-bit counter, so wraparound is an ordinary step; a
/// move forward by more than kMaxJump, or back by more than kReorderWindow, cannot come from
/// the sender's own counter: it is refused and the guard re-synchronises on the next sample
/// (taken as is, no gap counted), so one poisoned sample costs one sample.
class SequenceGuard {
 public:
  /// 65536 samples: 11 min at 100 Hz of consecutive losses.
  static constexpr std::uint32_t kMaxJump = 1u << 16;
  static constexpr std::uint32_t kReorderWindow = 1024;

  enum class Order {
    kFirst,  // first sample (or first after a refused jump): becomes the reference
    kNext,   // newer than the reference; `missing` samples between them
    kOld,    // not newer (duplicate, reordered, replayed)
    kJump,   // refused; the next sample re-synchronises
  };
  struct Result {
    Order order = Order::kFirst;
    std::uint64_t missing = 0;
  };

  /// Classifies seq against the reference and, unless kOld, moves the reference.
  /// `count_from_one`: a first sample with seq > 1 reveals seq - 1 missing ones (the sender
  /// starts at 1); only for the very first sample, never after a re-synchronisation.
  Result Offer(std::uint32_t seq, bool count_from_one = false);
  /// Classification only (nothing changes).
  [[nodiscard]] Order Classify(std::uint32_t seq) const;
  /// Accepts seq as the reference (after Classify said kFirst or kNext).
  void Commit(std::uint32_t seq);
  /// After a refused jump: the next sample is taken as the reference.
  void Resync();

 private:
  std::optional<std::uint32_t> last_;
  bool ever_ = false;
};

/// The physical limits a position sample of one sender must respect.
struct PositionLimits {
  /// Speed bound for reachability (m/s). The fastest vehicle of the paper scenario reaches
  /// 4.5 m/s in its transient (`auvsim sim deploy/scenarios/paper_prism.yaml`, largest |nu1|);
  /// 10 m/s leaves more than twice that.
  double max_speed_mps = 10.0;
  double margin_m = 1.0;      // added to speed x elapsed time (rounding, the first sample)
  double max_future_s = 0.1;  // clock tolerance: sim seconds a stamp may be ahead of now
  std::optional<Vec3> start;  // the sender's position at t = 0, if known (the scenario's)
};

/// Clock tolerance of a run, in sim seconds: one tick (a sample may be stamped at the tick the
/// receiver has not reached yet) plus 20 ms of real-time disagreement between hosts' clocks.
double ClockToleranceS(double step_s, double time_scale);

/// Validates the samples of one sender: finite, not in the future beyond the tolerance, not
/// before the start, reachable from its previous accepted position (or its start), and with a
/// sequence number the SequenceGuard accepts. Stale samples (not newer in time or sequence)
/// are told apart from invalid ones.
class PositionValidator {
 public:
  PositionValidator() = default;
  PositionValidator(int src, PositionLimits limits);

  /// The verdict, with the reason when rejected. Only accepted samples become the reference.
  SampleVerdict Check(const PositionSample& s, double t_now, RejectReason* why = nullptr);
  /// The gap in sequence numbers before the last accepted sample (0 after a re-sync).
  [[nodiscard]] std::uint64_t last_missing() const { return last_missing_; }
  [[nodiscard]] bool has_sample() const { return newest_.has_value(); }
  [[nodiscard]] const PositionSample& newest() const { return *newest_; }

 private:
  int src_ = 0;
  PositionLimits limits_;
  SequenceGuard seq_;
  std::optional<PositionSample> newest_;
  std::uint64_t last_missing_ = 0;
};

struct LeaderInputCounters {
  std::uint64_t accepted = 0;
  std::uint64_t stale = 0;
  std::uint64_t rejected = 0;  // = sum of rejected_by
  RejectCounts rejected_by{};  // per RejectReason
};

class LeaderInput {
 public:
  LeaderInput(int leader_id, LeaderInputPolicy policy, PositionLimits limits = {});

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
  PositionValidator validator_;
  int count_ = 0;
  PositionSample newest_;
  PositionSample previous_;
  AlphaBetaTracker alpha_beta_;  // fed only under kAlphaBeta
  TurnRatePredictor turn_rate_;  // fed only under kTurnRate
  LeaderInputCounters counters_;
};

}  // namespace auvsim
