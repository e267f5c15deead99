// The channel model of one directed link (src -> dst): pure, seeded, no clocks. The owner (the
// link emulator or the in-process engine) submits each sample with the current sim time and the
// true range; the model returns the sample's fate and counts it. The owner holds delivered
// samples (e.g. in a DeliveryScheduler) and calls Due(t) when it actually hands them over, so
// that at every instant  sent == delivered + dropped + in_flight  (duplicates counted apart).
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <optional>
#include <string_view>
#include <vector>

#include "common/base/histogram.hpp"
#include "common/base/messages.hpp"
#include "common/base/rng.hpp"
#include "common/base/types.hpp"
#include "common/channel/link_profile.hpp"

namespace auvsim::channel {

/// Why a sample was not delivered. Names (DropReasonName) are those of link_stats and
/// summary.json's dropped_by_reason.
enum class DropReason : std::uint8_t {
  kLossRandom,     // "loss_random": Bernoulli loss
  kLossBurst,      // "loss_burst": Gilbert-Elliott loss
  kLossRange,      // "loss_range": range table
  kBlackout,       // "blackout": transmission started inside a blackout window
  kPhysicsPer,     // "physics_per": packet error from SNR / BER
  kCorrupted,      // "corrupted": received with a bad CRC
  kQueueOverflow,  // "queue_overflow": modem busy and its queue full
  kBusy,           // "busy": half-duplex modem on the air and no queue
};
inline constexpr std::size_t kDropReasonCount = 8;
inline constexpr std::array<DropReason, kDropReasonCount> kAllDropReasons = {
    DropReason::kLossRandom,    DropReason::kLossBurst,  DropReason::kLossRange,
    DropReason::kBlackout,      DropReason::kPhysicsPer, DropReason::kCorrupted,
    DropReason::kQueueOverflow, DropReason::kBusy};

std::string_view DropReasonName(DropReason reason);

/// What happened to one submitted sample.
struct SampleFate {
  std::optional<DropReason> drop;        // empty: delivered
  double t_rx = 0.0;                     // scheduled delivery time (sim s), if delivered
  std::optional<double> t_rx_duplicate;  // a second copy is delivered then (>= t_rx)
  double t_air_start = 0.0;        // when the modem began sending it (unless dropped for capacity)
  double packet_error_rate = 0.0;  // physics PER at the submitted range (0: physics off)

  [[nodiscard]] bool delivered() const { return !drop.has_value(); }
};

using auvsim::DelayHistogram;  // common/base/histogram.hpp

struct LinkCounters {
  std::uint64_t sent = 0;       // samples submitted
  std::uint64_t delivered = 0;  // scheduled deliveries that are due (owner called Due)
  std::uint64_t dropped = 0;    // sum of dropped_by_reason
  std::uint64_t in_flight = 0;  // scheduled, not yet due
  std::array<std::uint64_t, kDropReasonCount> dropped_by_reason{};
  std::uint64_t duplicated = 0;            // extra copies scheduled (not part of `sent`)
  std::uint64_t duplicates_delivered = 0;  // extra copies that are due
  std::uint64_t duplicates_in_flight = 0;

  [[nodiscard]] std::uint64_t Dropped(DropReason reason) const {
    return dropped_by_reason[static_cast<std::size_t>(reason)];
  }
  /// sent == delivered + dropped + in_flight, dropped == sum by reason, and the same for
  /// duplicates.
  [[nodiscard]] bool Consistent() const;
};

class LinkModel {
 public:
  /// `seed` is the link's own seed, normally LinkSeed(scenario_seed, src, dst).
  LinkModel(const LinkProfile& profile, std::uint64_t seed);

  /// Decides the fate of `sample`, submitted at sim time `t_now` while the true range between
  /// the two vehicles is `range_m`. Order of the checks: modem capacity (busy / queue
  /// overflow), then, for a packet on the air, blackout (at the start of transmission), range
  /// table, Bernoulli / Gilbert-Elliott, physics PER, corruption. Every packet on the air
  /// draws the same number of random numbers whatever its fate, so changing one loss setting
  /// does not shift the others' streams.
  /// Delivery: t_rx = t_air_start + airtime + latency + range / sound_speed + jitter, raised to
  /// the previous delivery on the link unless the profile allows reordering.
  SampleFate Submit(const PositionSample& sample, double t_now, double range_m);

  /// Marks every scheduled delivery with t_rx <= t as delivered (counters, delay statistics);
  /// returns how many there were, duplicates included.
  std::size_t Due(double t);

  /// Earliest scheduled delivery not yet due.
  [[nodiscard]] std::optional<double> NextDue() const;

  /// Switches the profile at run time (a link_command). Counters, deliveries in flight, the
  /// modem's schedule and the random streams carry on.
  void SetProfile(const LinkProfile& profile);

  [[nodiscard]] const LinkProfile& profile() const { return profile_; }
  [[nodiscard]] const LinkCounters& counters() const { return counters_; }
  [[nodiscard]] const DelayHistogram& delay() const { return delay_; }
  /// When the half-duplex modem finishes its last scheduled transmission.
  [[nodiscard]] double modem_free_at() const { return modem_free_at_; }
  /// Packets waiting for the modem at time t (not yet on the air).
  [[nodiscard]] std::size_t QueuedAt(double t) const;
  /// Gilbert-Elliott state (true: bad), for tests and event logs.
  [[nodiscard]] bool burst_state_bad() const { return ge_bad_; }

 private:
  struct Pending {
    double t_rx;
    double delay;
    bool duplicate;
  };
  SampleFate Drop(SampleFate fate, DropReason reason);
  double DrawJitter();
  void Schedule(double t_rx, double delay, bool duplicate);
  [[nodiscard]] bool InBlackout(double t) const;
  void InitBurstState();

  LinkProfile profile_;
  Rng rng_loss_;
  Rng rng_jitter_;
  bool ge_bad_ = false;
  bool jitter_started_ = false;
  double jitter_z_ = 0.0;  // Gaussian-copula latent of the jitter AR(1) process
  double modem_free_at_;
  std::deque<double> queue_;  // start times of packets waiting for the modem (increasing)
  double last_rx_;
  std::vector<Pending> pending_;  // min-heap on t_rx
  LinkCounters counters_;
  DelayHistogram delay_;
};

}  // namespace auvsim::channel
