// The plain (DDS-free) counterparts of the messages in idl/auvsim_msgs.idl, all in one place.
// Nothing here includes Fast DDS: the pure core (the channels, the engine), the recording and
// the reports use these structs, and the bridge (idl/) converts them to and from the wire.
#pragma once

#include <cstdint>
#include <map>
#include <string>

#include "common/base/run_record.hpp"
#include "common/base/types.hpp"

namespace auvsim {

/// A position sample of one vehicle, as it crosses a link: only the position, its sender,
/// a per-sender sequence number and the sim time at which the position was valid.
struct PositionSample {
  int src = 0;              // sender's vehicle id
  std::uint32_t seq = 0;    // per-sender sequence number, starts at 1
  double t_tx = 0.0;        // sim time at which p_N was valid (s)
  Vec3 p_N = Vec3::Zero();  // NED position (m)
};

/// A position sample as delivered by the link to one destination.
struct PositionDelivery {
  int dst = 0;            // receiving vehicle id
  PositionSample sample;  // src, seq, t_tx, p_N as sent
  double t_rx = 0.0;      // sim time of delivery decided by the channel (s)
};

/// The true state of one vehicle and its loop counters (topic `truth`).
struct VehicleTruth {
  int id = 0;
  double t = 0.0;                     // sim time of the state (s)
  Vec6 eta = Vec6::Zero();            // x y z (NED, m), phi theta psi (rad)
  Vec6 nu = Vec6::Zero();             // u v w (m/s), p q r (rad/s), body frame
  Vec3 tau = Vec3::Zero();            // tauX (N), tauM (N m), tauN (N m)
  Vec3 p_desired = Vec3::Zero();      // the vehicle's own desired position, NED (m)
  Vec3 p_estimate = Vec3::Zero();     // its own position estimate, NED (m): what it sends
  Vec3 tau_delivered = Vec3::Zero();  // what the actuators delivered: X (N), M, N (N m)
  std::uint64_t ticks = 0;
  std::uint64_t overruns = 0;
  double worst_tick_s = 0.0;
  std::uint64_t accepted = 0;
  std::uint64_t stale = 0;
  std::uint64_t rejected = 0;
  double info_age_s = -1.0;  // age of the newest leader sample (s); -1: none yet / leader
  int leader_id = 0;         // 0: the global leader
};

/// A request to change the channel of some links (topic `link_command`).
struct LinkCommand {
  std::uint64_t cmd_seq = 0;
  std::string selector;      // which directed links: "all", "1-2", "vehicle:3"
  std::string profile_yaml;  // inline profile (YAML) or a profile name; empty: clear
  double start_t = 0.0;      // sim time at which it takes effect (s); < 0 or past: now
  double duration_s = 0.0;   // 0: until cleared
  std::string issuer;
};

/// Cumulative counters and delay statistics of one directed link (topic `link_stats`).
/// Invariant: sent = delivered + dropped + in_flight; dropped = sum of dropped_by_reason.
struct LinkStatsSample {
  int src = 0;
  int dst = 0;
  std::uint64_t sent = 0;
  std::uint64_t delivered = 0;
  std::uint64_t dropped = 0;
  std::uint64_t in_flight = 0;
  std::uint64_t unintended_gaps = 0;  // samples missing in the input sequence (local loss)
  std::map<std::string, std::uint64_t> dropped_by_reason;
  double delay_mean = 0.0;  // t_rx - t_tx over delivered samples (s)
  double delay_p50 = 0.0;
  double delay_p99 = 0.0;
  double delay_max = 0.0;
  std::string profile;  // name of the link profile active on the link
  double t = 0.0;       // sim time of this report (s)
};

/// The shared medium's counters at sim time t (topic `medium_stats`, only on a medium).
struct MediumStatsSample {
  MediumRecord medium;
  double t = 0.0;
};

/// The fate of one sample on one directed link: the per-sample event log (topic
/// `link_events`, recording table link_events), written when the emulator runs with
/// --event-log. A delivered sample (or a duplicate copy) is logged when it is handed over; a
/// dropped one when the channel decides. Samples still in flight at the end are not logged:
/// sent = delivered + dropped + in_flight of the last link_stats says how many.
struct LinkEvent {
  enum class Fate : std::uint8_t { kDelivered = 0, kDuplicate = 1, kDropped = 2 };
  int src = 0;
  int dst = 0;
  std::uint32_t seq = 0;
  double t_tx = 0.0;  // the sample's own time stamp (s)
  double t_in = 0.0;  // sim time at which the emulator submitted it to the channel (s)
  Fate fate = Fate::kDelivered;
  std::string reason;  // dropped: the DropReasonName ("loss_random", "busy", ...); else empty
  double t_rx = 0.0;   // delivered / duplicate: the delivery time the channel decided (s)
  double t_out = 0.0;  // delivered / duplicate: sim time it was handed to DDS (s)
};

/// "delivered", "duplicate", "dropped".
inline const char* FateName(LinkEvent::Fate f) {
  switch (f) {
    case LinkEvent::Fate::kDelivered:
      return "delivered";
    case LinkEvent::Fate::kDuplicate:
      return "duplicate";
    case LinkEvent::Fate::kDropped:
      return "dropped";
  }
  return "?";
}

/// Launcher -> all: an orderly stop request (topic `run_control`).
struct RunControl {
  std::uint64_t cmd_seq = 0;
  bool stop = false;
  std::string reason;
};

}  // namespace auvsim
