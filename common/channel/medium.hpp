// The shared broadcast medium: every vehicle has one half-duplex modem on one acoustic channel.
// Pure, seeded, no clock: the owner passes sim time and the true positions in. The in-process
// engine and the link emulator drive the same object the same way:
//
//   Medium m(profile, node_ids, listens, scenario_seed);
//   each tick / on each input sample:  m.Offer(src_id, sample, t);   // newest replaces pending
//   then:                              auto due = m.Advance(t, positions);  // deliveries <= t
//   sleep until                        m.NextEventTime()  (or the next Offer)
//
// Model (docs/medium/README.md; ns-3 UAN, DESERT Underwater, UnetStack):
// * A node's MAC (mac.hpp) decides when it starts a packet; the packet carries the newest
//   sample offered (a position report replaces the previous one, never queues behind it).
//   Airtime T = preamble + (payload + header) bits / bit rate + transmit delay; one packet on
//   the air per node.
// * An emission from i at t0 reaches every other node j over [t0 + d_ij / c, t0 + d_ij / c + T],
//   d_ij the true range at t0 (positions of the Advance call that processes t0).
// * Physics mode: received power SL - TL(d) (physics.hpp: spreading + Thorp), noise = ambient
//   NL(f) + 10 log10 B + noise_offset_db; every other arrival at j overlapping the frame
//   interferes in full. Per stretch of constant interference, SINR = P / (N + sum I) and the
//   stretch's share of the frame's bits meets BER(Eb/N0 = SINR B / R) (DESERT's chunk mode);
//   the frame is lost if min SINR < sinr_threshold_db, else with PER = 1 - prod(1 - PER_k).
//   A node locks on the first arrival with SINR >= detection_threshold_db while it is idle and
//   never switches to a later, stronger one (no capture, as ns-3 UanPhyGen).
// * Protocol mode (UnetStack's ProtocolChannelModel): frames decode within the communication
//   range, interfere within the interference range; any overlap destroys both.
// * Half-duplex: an arrival that starts while the node transmits is lost (`half_duplex`) but
//   still interferes; a node that starts transmitting during a reception loses it
//   (transmit_during_reception: abort) or holds its packet until the reception ends (wait).
//
// Fates are decided by keyed draws (a hash of the scenario seed, the directed pair and the
// sender's emission number), so the same inputs give the same fates bit for bit, in any engine.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <queue>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include "common/base/types.hpp"
#include "common/channel/delivery_scheduler.hpp"
#include "common/channel/link_model.hpp"
#include "common/channel/link_profile.hpp"
#include "common/channel/mac.hpp"

namespace auvsim::channel {

/// The fate of one emission at one receiver. Names (OutcomeName) are those of summary.json.
enum class Outcome : std::uint8_t {
  kDelivered,    // "delivered"
  kNoise,        // "noise": bit errors at the noise-only SINR (PER), or below threshold alone
  kCollision,    // "collision": lost to interference (would have passed in silence)
  kHalfDuplex,   // "half_duplex": the receiver was transmitting, or started to
  kOutOfRange,   // "out_of_range": too weak in silence (physics), beyond the range (protocol)
  kNotDetected,  // "not_detected": receiver idle, but the SINR at its start was below detection
  kLinkLoss,     // "link_loss": decoded, then lost to the link's own loss on top (blackout, ...)
};
inline constexpr std::size_t kOutcomeCount = 7;
std::string_view OutcomeName(Outcome outcome);

using OutcomeCounts = std::array<std::uint64_t, kOutcomeCount>;

/// Per directed pair src -> dst (every ordered pair of nodes).
struct PairCounters {
  OutcomeCounts outcomes{};  // every emission of src, as fated at dst
  std::uint64_t due = 0;     // deliveries handed over by Advance (wanted pairs only)
  [[nodiscard]] std::uint64_t Count(Outcome o) const {
    return outcomes[static_cast<std::size_t>(o)];
  }
  [[nodiscard]] std::uint64_t Total() const;
};

/// Per node, as sender (MAC, modem) and as receiver.
struct NodeCounters {
  std::uint64_t offered = 0;   // samples offered by the owner
  std::uint64_t replaced = 0;  // a newer sample replaced one still waiting for the MAC
  std::uint64_t mac_busy = 0;  // ALOHA: offered while the modem was on the air / pausing: dropped
  std::uint64_t no_fit = 0;    // TDMA: a packet not started, it did not fit the rest of the slot
  std::uint64_t deferred = 0;  // CSMA: backoffs (channel sensed busy)
  std::uint64_t waited = 0;    // transmissions held until a reception ended (policy wait)
  std::uint64_t aborted_receptions = 0;  // receptions lost by starting to transmit
  std::uint64_t emissions = 0;           // packets put on the air
  double airtime_s = 0.0;                // their time on the air (each emission counted once)
  OutcomeCounts received{};              // outcomes of every arrival at this node
  std::uint64_t overheard = 0;           // delivered, but not from a node it listens to: discarded
  [[nodiscard]] std::uint64_t Received(Outcome o) const {
    return received[static_cast<std::size_t>(o)];
  }
};

/// One (emission, receiver) fate, for event logs (EnableRecords).
struct ArrivalRecord {
  std::uint64_t emission = 0;  // the sender's emission number (1, 2, ...)
  int src = 0;
  int dst = 0;
  PositionSample sample;  // as sent (t_tx: measurement time)
  double t_emit = 0.0;    // start of the transmission
  double t_start = 0.0;   // arrival at dst: [t_start, t_end]
  double t_end = 0.0;
  double range_m = 0.0;  // at t_emit
  double sinr_db = 0.0;  // physics: min over the frame (locked frames), else at its start
  Outcome outcome = Outcome::kDelivered;
  bool wanted = false;  // dst listens to src (otherwise delivered means overheard)
};

/// A delivery handed over: `dst` receives `sample` at t_rx (the end of the frame + latency).
struct MediumDelivery {
  int dst = 0;
  PositionSample sample;
  double t_rx = 0.0;
};

class Medium {
 public:
  /// `profile` must have a medium block (LinkProfile::medium.present). `node_ids`: every
  /// vehicle on the channel, in scenario order (positions passed to Advance are in this order).
  /// `listens`: the directed pairs (src, dst) whose deliveries are handed over (leader ->
  /// follower); a frame decoded on any other pair is counted as overheard and discarded.
  /// Throws ProfileError if the profile has no medium or does not fit the vehicles.
  Medium(const LinkProfile& profile, std::vector<int> node_ids,
         const std::vector<std::pair<int, int>>& listens, std::uint64_t scenario_seed);

  /// Node `node_id` has a new sample at sim time t (t >= the last Advance): it replaces any
  /// sample still waiting for that node's MAC. Unknown ids and silent nodes (mac.silent) are
  /// ignored (returns false). With an encoding, the frame carries the quantised sample.
  bool Offer(int node_id, const PositionSample& sample, double t);

  /// Processes every MAC and medium event up to t, emissions taking their ranges from
  /// `positions` (true NED positions of node_ids, same order), and returns the deliveries due
  /// at or before t on the listened pairs, in delivery-time order.
  std::vector<MediumDelivery> Advance(double t, const std::vector<Vec3>& positions);

  /// Where to Advance to before offering samples stamped t_stamp: every event before
  /// t_stamp - 1e-9 is processed first, so a MAC event at T takes the newest sample with
  /// t_tx <= T + 1e-9 in any engine (a slot boundary and a sample stamp that should coincide
  /// but are computed in different ways meet within rounding).
  [[nodiscard]] static double SettledBefore(double t_stamp);

  /// Earliest time at which Advance has something to do (an event or a due delivery); +inf if
  /// nothing is pending.
  [[nodiscard]] double NextEventTime() const;

  /// Switches the medium and MAC (a live profile change). Returns the problems and leaves the
  /// medium as it was if the profile cannot run here; frames already on the air keep theirs.
  std::vector<ProfileIssue> SetProfile(const LinkProfile& profile);
  /// The loss on top of the medium on one directed pair: the blackouts, range table and
  /// Bernoulli / Gilbert-Elliott (its stationary rate) of `overlay` apply to frames decoded on
  /// src -> dst. A profile without them clears the overlay.
  void SetLinkOverlay(int src, int dst, const LinkProfile& overlay);

  /// Turns on ArrivalRecords (off by default); TakeRecords returns those fated since the last.
  void EnableRecords() { records_on_ = true; }
  std::vector<ArrivalRecord> TakeRecords();

  [[nodiscard]] const LinkProfile& profile() const { return profile_; }
  [[nodiscard]] const MacSchedule& mac() const { return *mac_; }
  [[nodiscard]] double airtime_s() const { return airtime_; }
  [[nodiscard]] const std::vector<int>& node_ids() const { return ids_; }
  [[nodiscard]] const PairCounters& pair(int src, int dst) const;
  [[nodiscard]] const NodeCounters& node(int id) const;
  /// Delay t_rx - t_tx of the deliveries handed over on a listened pair.
  [[nodiscard]] const DelayHistogram& delay(int src, int dst) const;
  [[nodiscard]] bool listens(int src, int dst) const;
  /// Whether the node may transmit (not in mac.silent).
  [[nodiscard]] bool transmits(int id) const;

 private:
  struct Arrival {  // one emission at one receiver
    double start = 0.0, end = 0.0, range = 0.0;
    double power = 0.0;       // physics: linear received power; protocol: 1 within interference
    bool receivable = false;  // protocol: within the communication range
    std::optional<Outcome> outcome;  // decided (not locked), or once the lock ends
    double sinr_db = 0.0;
  };
  struct Emission {
    std::size_t src = 0;
    std::uint64_t number = 0;  // src's emission count
    PositionSample sample;
    double t0 = 0.0, airtime = 0.0, latency = 0.0;
    int bits = 0;
    std::vector<Arrival> arrivals;  // by receiver node index (the sender's own entry unused)
    std::size_t open = 0;           // arrivals not yet ended
  };
  struct Lock {  // the frame a receiver is decoding
    std::uint64_t emission = 0;
    double chunk_start = 0.0;
    double log_ok = 0.0, log_ok_noise = 0.0;  // log P(no bit error), with and without interference
    double min_sinr_db = 1e300;
    bool interfered = false;
  };
  struct NodeState {
    std::optional<PositionSample> pending;  // newest sample waiting for the MAC
    double tx_until = -1e300;
    std::optional<Lock> lock;
    std::vector<std::pair<std::uint64_t, double>> active;  // arrivals on the node: (key, power)
    double next_allowed = -1e300;  // ALOHA / CSMA: end of the pause after the last emission
    double used_slot = -1e300;     // TDMA: start of the slot already used (sent or gave up)
    bool attempt_scheduled = false;
    bool waiting = false;  // policy wait: a transmission waits for the reception to end
    std::uint64_t backoffs = 0;
    std::uint64_t emissions = 0;
    NodeCounters counters;
  };
  struct Event {
    double t = 0.0;
    int kind = 0;  // order at equal times: arrival end, tx end, arrival start, MAC
    std::uint64_t seq = 0;
    std::size_t node = 0;
    std::uint64_t emission = 0;  // arrival events: emission key; MAC events: generation
    friend bool operator>(const Event& a, const Event& b) {
      if (a.t != b.t) return a.t > b.t;
      if (a.kind != b.kind) return a.kind > b.kind;
      return a.seq > b.seq;
    }
  };
  struct Overlay {
    LinkProfile profile;
  };

  [[nodiscard]] std::size_t IndexOf(int id) const;
  void Push(double t, int kind, std::size_t node, std::uint64_t emission);
  void Process(const Event& e);
  void MacEvent(std::size_t node, double t, bool slot_tick);
  void Attempt(std::size_t node, double t);
  void Transmit(std::size_t node, double t);
  void TxEnd(std::size_t node, double t);
  void ArrivalStart(std::size_t node, std::uint64_t emission, double t);
  void ArrivalEnd(std::size_t node, std::uint64_t emission, double t);
  void CloseChunk(std::size_t node, double t);
  [[nodiscard]] Outcome DecideLocked(std::size_t node, const Arrival& a, const Emission& em);
  [[nodiscard]] bool LinkLoss(std::size_t src, std::size_t dst, const Emission& em) const;
  void Finish(std::size_t node, const Emission& em, Arrival& a, double t);
  [[nodiscard]] double Interference(std::size_t node) const;
  [[nodiscard]] bool ChannelBusy(std::size_t node) const;
  void StartMac(double t);
  void Apply(const LinkProfile& profile);

  LinkProfile profile_;
  std::vector<int> ids_;
  std::uint64_t seed_;
  std::unique_ptr<MacSchedule> mac_;
  double airtime_ = 0.0;
  double noise_ = 1.0;         // linear noise power (physics)
  std::vector<char> listens_;  // [src * n + dst]
  std::vector<char> silent_;   // [node]: mac.silent (no frames, Offer refused)
  std::vector<NodeState> nodes_;
  std::vector<PairCounters> pairs_;  // [src * n + dst]
  std::map<std::pair<std::size_t, std::size_t>, DelayHistogram> delay_;
  std::map<std::pair<std::size_t, std::size_t>, Overlay> overlays_;
  std::unordered_map<std::uint64_t, Emission> emissions_;  // on the air somewhere
  std::priority_queue<Event, std::vector<Event>, std::greater<>> events_;
  std::uint64_t event_seq_ = 0;
  std::uint64_t generation_ = 0;  // MAC events of an older profile are void
  std::uint64_t next_emission_key_ = 1;
  std::vector<Vec3> positions_;
  double t_ = 0.0;
  DeliveryScheduler deliveries_;
  bool records_on_ = false;
  std::vector<ArrivalRecord> records_;
};

}  // namespace auvsim::channel
