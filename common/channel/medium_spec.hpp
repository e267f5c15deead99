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

/// Which vehicles put frames on the channel (`mac.transmitters`).
enum class Transmitters {
  kAll,       // every vehicle (a slot each under TDMA), listened to or not
  kListened,  // only vehicles some follower listens to; the others stay silent
};

/// How TDMA slots are laid out when the profile lists none (`mac.schedule`).
enum class TdmaSchedule {
  kVehicleOrder,  // one slot per transmitter in scenario order, slot_s or airtime + guard_range_m
  kFormation,     // from the scenario (formation_medium.hpp): transmitters along the formation
                  // tree, each slot airtime + the guard of the formation's largest range
};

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
  Transmitters transmitters = Transmitters::kAll;
  TdmaSchedule schedule = TdmaSchedule::kVehicleOrder;
  double guard_margin_m = 10.0;  // formation schedule: added to the largest expected range
  double max_guard_s = 0.34;     // formation schedule: a longer guard is refused (500 m / c)
  std::vector<int> silent;       // resolved from the scenario (never in a file): no frames
  std::string file;              // the profile file the MAC came from (messages only)
  int line = 0;                  // where the mac block is (messages only; not part of equality)

  bool operator==(const MacSpec& o) const {
    return type == o.type && slots == o.slots && cycle_s == o.cycle_s && slot_s == o.slot_s &&
           guard_range_m == o.guard_range_m && probability == o.probability &&
           mean_gap_s == o.mean_gap_s && sense_threshold_db == o.sense_threshold_db &&
           backoff_max_s == o.backoff_max_s && transmitters == o.transmitters &&
           schedule == o.schedule && guard_margin_m == o.guard_margin_m &&
           max_guard_s == o.max_guard_s && silent == o.silent;
  }
};

/// The position message (`encoding:` block), DCCL-style: every field has bounds and a
/// resolution, and takes ceil(log2((max - min) / resolution + 1)) bits (encoding.hpp). Present:
/// the payload of a frame is the encoded message rounded up to whole bytes (not packet_bytes),
/// and receivers get the quantised values.
struct EncodingSpec {
  bool present = false;
  int id_max = 31;                                     // vehicle id field: 0..id_max
  double time_resolution_s = 0.01;                     // file: time_resolution_ms
  double time_max_s = 3600.0;                          // stamps in [0, time_max_s]
  double north_min_m = -1000.0, north_max_m = 1000.0;  // the box positions are encoded in
  double east_min_m = -1000.0, east_max_m = 1000.0;
  double down_min_m = -10.0, down_max_m = 200.0;
  double position_resolution_m = 0.1;
  int line = 0;  // where the block is (messages only; not part of equality)

  bool operator==(const EncodingSpec& o) const {
    return present == o.present && id_max == o.id_max && time_resolution_s == o.time_resolution_s &&
           time_max_s == o.time_max_s && north_min_m == o.north_min_m &&
           north_max_m == o.north_max_m && east_min_m == o.east_min_m &&
           east_max_m == o.east_max_m && down_min_m == o.down_min_m && down_max_m == o.down_max_m &&
           position_resolution_m == o.position_resolution_m;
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
std::string_view TransmittersName(Transmitters t);
std::string_view TdmaScheduleName(TdmaSchedule s);

}  // namespace auvsim::channel
