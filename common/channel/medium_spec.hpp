// The shared acoustic medium and its MAC as plain data: the `medium:` and `mac:` blocks of a
// link profile (link_profile.hpp loads them strictly; docs/medium/README.md describes the model).
// Members are SI (s, m, bit); the file's keys carry their unit (`preamble_ms`, `length_s`, ...).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace auvsim::channel {

/// How arrivals decide their fate.
enum class MediumMode {
  kPhysics,   // received level SL - TL, ambient noise, SINR per stretch, BER -> PER
  kProtocol,  // communication / interference ranges; any overlap destroys both frames
};

/// What a node's modem does when its MAC starts a transmission during a reception.
enum class TransmitPolicy {
  kAbort,  // transmit at once; the reception in progress is lost (half_duplex)
  kWait,   // hold the transmission until the reception ends
};

enum class MacType { kTdma, kAloha, kSlottedAloha, kCsma };

/// One TDMA slot: `owner` (a vehicle id) may start one packet in [start, start + length).
struct TdmaSlot {
  int owner = 0;
  std::optional<double> start_s;  // offset in the cycle; empty: right after the previous slot
  double length_s = 0.0;
  int line = 0;  // where the slot is written (messages only; not part of equality)

  bool operator==(const TdmaSlot& o) const {
    return owner == o.owner && start_s == o.start_s && length_s == o.length_s;
  }
};

struct MacSpec {
  MacType type = MacType::kTdma;
  // TDMA: the slot list; empty: one slot per vehicle in scenario order, each `slot_s` long
  // (0: airtime + guard). The cycle is `cycle_s`, or (0) the end of the last slot; it is locked
  // to the run's epoch t = 0.
  std::vector<TdmaSlot> slots;
  double cycle_s = 0.0;
  // TDMA default slot and slotted-ALOHA slot length; 0: airtime + guard_range_m / sound speed.
  double slot_s = 0.0;
  double guard_range_m = 0.0;
  double probability = 1.0;  // slotted ALOHA: transmit in a slot with this probability
  double mean_gap_s = 0.0;   // ALOHA / CSMA: exponential pause after each transmission
  // CSMA: the channel is busy while the summed arrivals at the node exceed this SNR (physics)
  // or any arrival within the interference range is on (protocol); a busy channel defers the
  // packet by a uniform backoff in (0, backoff_max_s].
  double sense_threshold_db = 10.0;
  double backoff_max_s = 1.0;
  std::string file;  // the profile file the MAC came from (messages only)

  bool operator==(const MacSpec& o) const {
    return type == o.type && slots == o.slots && cycle_s == o.cycle_s && slot_s == o.slot_s &&
           guard_range_m == o.guard_range_m && probability == o.probability &&
           mean_gap_s == o.mean_gap_s && sense_threshold_db == o.sense_threshold_db &&
           backoff_max_s == o.backoff_max_s;
  }
};

/// The largest noise offset a profile may give (dB, either way): 100 dB takes a frame at the
/// source level of every modem preset below the noise at a metre, so more means nothing.
inline constexpr double kMaxNoiseOffsetDb = 100.0;

struct MediumSpec {
  bool present = false;  // the profile has a `medium:` block: the shared medium runs
  MediumMode mode = MediumMode::kPhysics;
  // Airtime = preamble + (payload + header) bits / bit rate + transmit delay; the payload and
  // the bit rate are the profile's modem block.
  double preamble_s = 0.0;
  int header_bits = 0;
  double transmit_delay_s = 0.0;
  TransmitPolicy transmit_during_reception = TransmitPolicy::kAbort;
  // Physics mode (the profile's physics block gives SL, f, B, noise and modulation).
  double detection_threshold_db = 10.0;  // a receiver locks on an arrival with SINR >= this
  double sinr_threshold_db = 10.0;       // a locked frame is lost if its SINR falls below this
  double noise_offset_db = 0.0;          // added to the ambient noise level (live injection),
                                         // within +-kMaxNoiseOffsetDb
  // Protocol mode.
  double communication_range_m = 0.0;  // frames decode within this range
  double interference_range_m = 0.0;   // and interfere within this one (>= communication)

  bool operator==(const MediumSpec&) const = default;
};

std::string_view MediumModeName(MediumMode mode);
std::string_view TransmitPolicyName(TransmitPolicy policy);
std::string_view MacTypeName(MacType type);

}  // namespace auvsim::channel
