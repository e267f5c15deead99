// The MAC schedules of the shared medium (medium.hpp), as pure functions of time: the TDMA slot
// table locked to the run's epoch t = 0 (Goby3's fixed decentralised MAC: a cycle is a list of
// slots {owner, length}, cycle length = sum of slots), the slotted-ALOHA slot grid, and the
// seeded draws of the random MACs (slotted-ALOHA coin, CSMA backoff, ALOHA/CSMA gaps). The
// medium owns the per-node state (pending sample, modem) and asks this class when to try.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "common/channel/link_profile.hpp"

namespace auvsim::channel {

/// A window [start, end) in sim time.
struct TimeWindow {
  double start = 0.0;
  double end = 0.0;
};

class MacSchedule {
 public:
  /// `node_ids`: the vehicles in scenario order (node index = position in this list).
  /// Default TDMA slots (no slot list): one per node in that order. Slot lengths left at 0
  /// become airtime + guard_range_m / sound speed. Throws ProfileError when a slot owner is not
  /// one of `node_ids` (CheckMediumVehicles).
  MacSchedule(const LinkProfile& profile, const std::vector<int>& node_ids, std::uint64_t seed);

  [[nodiscard]] MacType type() const { return spec_.type; }
  [[nodiscard]] const MacSpec& spec() const { return spec_; }
  /// TDMA cycle, or the slotted-ALOHA slot length (s); 0 for the unslotted MACs.
  [[nodiscard]] double cycle_s() const { return cycle_s_; }
  [[nodiscard]] double slot_s() const { return slot_s_; }
  /// TDMA: the slots as resolved windows in [0, cycle), with owner node indices.
  struct Slot {
    std::size_t node = 0;
    double start = 0.0;
    double length = 0.0;
  };
  [[nodiscard]] const std::vector<Slot>& slots() const { return slots_; }

  /// TDMA: the earliest own slot of `node` that starts at or after t; slotted ALOHA: the first
  /// slot boundary at or after t. Empty: the node owns no slot, or the MAC is unslotted.
  [[nodiscard]] std::optional<TimeWindow> NextSlot(std::size_t node, double t) const;
  /// TDMA: the own slot of `node` that contains t (start <= t < end).
  [[nodiscard]] std::optional<TimeWindow> SlotAt(std::size_t node, double t) const;

  /// Slotted ALOHA: whether `node` transmits in the slot starting at `slot_start` (probability
  /// p, drawn from the node's stream keyed by the slot index: independent of call order).
  [[nodiscard]] bool SlotCoin(std::size_t node, double slot_start) const;
  /// CSMA: the k-th backoff of `node`, uniform in (0, backoff_max].
  [[nodiscard]] double Backoff(std::size_t node, std::uint64_t k) const;
  /// ALOHA / CSMA: the pause after the node's k-th transmission, exponential with mean
  /// mean_gap_s (0: none).
  [[nodiscard]] double Gap(std::size_t node, std::uint64_t k) const;

 private:
  MacSpec spec_;
  std::vector<Slot> slots_;
  std::vector<std::vector<std::size_t>> node_slots_;  // per node: indices into slots_
  double cycle_s_ = 0.0;
  double slot_s_ = 0.0;
  std::uint64_t seed_ = 0;
};

/// A uniform draw in [0, 1) from a counter-based stream: the same (seed, a, b) always gives the
/// same value, whatever else was drawn before (SplitMix64 mixing, rng.hpp).
double KeyedUniform(std::uint64_t seed, std::uint64_t a, std::uint64_t b);

}  // namespace auvsim::channel
