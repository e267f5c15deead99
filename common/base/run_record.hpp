// What a run leaves behind, in memory: the recorded truth of every vehicle at the recording
// rate and the per-link counters. The in-process engine and the formation monitor both fill
// one; metrics.hpp summarises it and run_output.hpp writes the run directory from it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "common/base/types.hpp"

namespace auvsim {

/// What one directed link did over a run (both engines count the same).
struct LinkCounters {
  std::uint64_t sent = 0;
  std::uint64_t delivered = 0;
  std::uint64_t dropped = 0;
  std::uint64_t in_flight = 0;
  std::uint64_t duplicated = 0;
  std::map<std::string, std::uint64_t> dropped_by_reason;
  // Delay t_rx - t_tx of delivered samples (s).
  double delay_mean_s = 0.0, delay_p50_s = 0.0, delay_p99_s = 0.0, delay_max_s = 0.0;
};

struct TruthRow {
  Vec3 p_N = Vec3::Zero();    // position, NED (m)
  Vec3 euler = Vec3::Zero();  // phi theta psi (rad)
  Vec6 nu = Vec6::Zero();     // u v w p q r
  Vec3 u = Vec3::Zero();      // tauX (N), tauM, tauN (N m): what the controller asked
  // What the actuators delivered ([X, M, N] of the plant's tau) and the vehicle's own position
  // estimate; NaN where the source does not report them (distributed runs' truth message).
  Vec3 u_delivered = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
  Vec3 p_estimate = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
  Vec3 p_desired = Vec3::Zero();  // global leader: eta1_gld(t); follower: its virtual point
  double info_age_s = 0.0;        // age of the newest leader sample (followers; 0 if ideal)
  bool valid = false;             // false where nothing was recorded for this vehicle
};

/// Allocates blocks of 1 MiB and more as mappings of their own, aligned to and advised for
/// transparent huge pages: the kernel then backs a block written from start to end with 2 MiB
/// pages instead of faulting in its 4 KiB pages one by one (a paper run's 1.2 MB of truth was
/// ~300 faults, each microseconds, several on a virtual machine). Smaller blocks come from
/// operator new. Where the kernel offers no huge pages the mapping works as any other.
void* AllocateLargeBlock(std::size_t bytes);
void FreeLargeBlock(void* p, std::size_t bytes) noexcept;

template <typename T>
struct LargeBlockAllocator {
  using value_type = T;
  LargeBlockAllocator() = default;
  template <typename U>
  explicit LargeBlockAllocator(const LargeBlockAllocator<U>& /*other*/) {}
  T* allocate(std::size_t n) { return static_cast<T*>(AllocateLargeBlock(n * sizeof(T))); }
  void deallocate(T* p, std::size_t n) noexcept { FreeLargeBlock(p, n * sizeof(T)); }
  friend bool operator==(const LargeBlockAllocator&, const LargeBlockAllocator&) { return true; }
};

/// The recorded truth: rows[k][i] is vehicle ids[i] at sample k, every sample's row in one
/// block (a vector per sample was a heap block each, a thousand of them for a paper run).
/// Indexed and iterated like a vector of rows; a row is a span over the block.
class TruthRows {
 public:
  using Row = std::span<const TruthRow>;

  class Iterator {
   public:
    Iterator(const TruthRows& rows, std::size_t k) : rows_(&rows), k_(k) {}
    Row operator*() const { return (*rows_)[k_]; }
    Iterator& operator++() {
      ++k_;
      return *this;
    }
    bool operator==(const Iterator& other) const { return k_ == other.k_; }

   private:
    const TruthRows* rows_;
    std::size_t k_;
  };

  /// Room for `samples` rows, as wide as the first row pushed.
  void reserve(std::size_t samples);
  /// Appends a copy of `row`; every row is as wide as the first.
  void push_back(std::span<const TruthRow> row);

  [[nodiscard]] std::size_t size() const { return samples_; }
  [[nodiscard]] bool empty() const { return samples_ == 0; }
  Row operator[](std::size_t k) const { return {cells_.data() + k * width_, width_}; }
  std::span<TruthRow> operator[](std::size_t k) { return {cells_.data() + k * width_, width_}; }
  [[nodiscard]] Row front() const { return (*this)[0]; }
  [[nodiscard]] Row back() const { return (*this)[samples_ - 1]; }
  [[nodiscard]] Iterator begin() const { return {*this, 0}; }
  [[nodiscard]] Iterator end() const { return {*this, samples_}; }

 private:
  std::vector<TruthRow, LargeBlockAllocator<TruthRow>> cells_;
  std::size_t width_ = 0;
  std::size_t samples_ = 0;
  std::size_t reserved_ = 0;  // samples asked for before the width was known
};

struct LinkRecord {
  int src = 0;
  int dst = 0;
  LinkCounters counters;
  std::uint64_t unintended_gaps = 0;  // distributed runs: input sequence gaps at the emulator
  double delay_mean_s = 0.0, delay_p50_s = 0.0, delay_p99_s = 0.0, delay_max_s = 0.0;
};

/// The shared acoustic medium of a run (profiles with a `medium:` block;
/// common/channel/medium.hpp), its counters by name: outcomes are those of channel::OutcomeName.
struct MediumNodeRecord {
  int id = 0;
  std::map<std::string, std::uint64_t> sender;    // offered, replaced, mac_busy, no_fit, ...
  double airtime_s = 0.0;                         // time on the air, each emission counted once
  std::map<std::string, std::uint64_t> received;  // outcome -> arrivals at this node
  std::uint64_t overheard = 0;  // decoded from a vehicle it does not listen to: discarded
  bool transmits = true;        // false: silent (mac.transmitters: listened; no slot, no frame)
};

struct MediumPairRecord {
  int src = 0;
  int dst = 0;
  bool listened = false;  // dst's leader is src (the frames it uses)
  std::map<std::string, std::uint64_t> outcomes;
};

struct MediumRecord {
  bool present = false;
  std::string profile;  // the profile the medium ran at the end of the run
  std::string mac;      // tdma, aloha, slotted_aloha, csma
  std::string mode;     // physics, protocol
  double airtime_s = 0.0;
  double cycle_s = 0.0;      // TDMA cycle / slot length; 0 for unslotted MACs
  std::string transmitters;  // mac.transmitters: all, listened
  int silent = 0;            // vehicles that never transmit
  std::string schedule;      // TDMA: the slots in cycle order (formation_medium.hpp)
  int payload_bits = 0;      // a frame's payload (the encoding's, or packet_bytes)
  bool encoded = false;      // an encoding block: receivers get quantised positions
  std::vector<MediumNodeRecord> nodes;
  std::vector<MediumPairRecord> pairs;  // every directed pair that saw an emission
};

/// A timed event of a run, in structured fields (nothing to parse back from text):
///   link_profile  the active profile of `link` ("1-2") changed from `from` to `to` at t;
///   link_command  a command asked the links `link` (a selector: "all", "1-2", "vehicle:3")
///                 to run `to` ("" clears) from t until t_end (empty: until cleared);
///   other kinds   (monitor_start, truth_gap, ...) say what happened in `text` alone.
/// `issuer` is what caused it: "link_schedule[0]", "link_command #3 from 'cli'", "link_stats".
/// `text` is always a human-readable description, for logs and tables.
struct RunEvent {
  RunEvent() = default;
  /// An event described by its text alone (no link, profiles or issuer).
  RunEvent(double t_s, std::string kind_name, std::string description)
      : t(t_s), kind(std::move(kind_name)), text(std::move(description)) {}

  double t = 0.0;
  std::string kind;
  std::string link;
  std::string from;
  std::string to;
  std::optional<double> t_end;
  std::string issuer;
  std::string text;
};

/// The index of `id` in `ids` (the first), -1 if it is not there.
inline int IndexOfId(const std::vector<int>& ids, int id) {
  for (std::size_t i = 0; i < ids.size(); ++i) {
    if (ids[i] == id) return static_cast<int>(i);
  }
  return -1;
}

struct RunRecord {
  std::vector<int> ids;   // vehicle ids, scenario order
  std::vector<double> t;  // sample times (s)
  TruthRows rows;         // rows[k][i]: vehicle ids[i] at t[k]
  std::vector<LinkRecord> links;
  MediumRecord medium;  // present: the links' counters are views of the shared medium
  std::vector<RunEvent> events;
  bool complete = true;  // false: the run ended early (killed, diverged, stopped)
  bool diverged = false;
  std::string failure;                    // why the run failed, empty if it did not
  std::string mode;                       // "in_process" or "distributed"
  std::map<std::string, double> numbers;  // extra figures (wall time, real-time factor, ...)

  [[nodiscard]] int IndexOf(int id) const { return IndexOfId(ids, id); }
};

}  // namespace auvsim
