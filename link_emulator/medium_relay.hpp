// The link emulator on a shared acoustic medium (a profile with a `medium:` block): one
// channel::Medium for every vehicle instead of one Link per directed link. Pure (no DDS, no
// clock, not thread-safe: the Relay's lock guards it); callers pass sim time in.
//
// Same inputs, same fates as the in-process engine. The medium's MAC takes, at each of its
// events (a TDMA slot start, an ALOHA attempt), the newest sample whose time stamp t_tx (the
// agent's measurement time) is at or before the event. Samples reach the emulator a little
// after t_tx, so the medium runs behind the clock by that latency: it is advanced only up to
// the horizon before which every node's newest sample is known. Agents send every
// `sample_period_s` on the shared clock, so after node i's sample stamped w_i its next one is
// stamped w_i + period and everything before min_i (w_i + period) is settled. A node that goes
// quiet (a dead agent) holds the medium back at most `max_hold_s` behind the clock; a sample
// that arrives after the medium went past its stamp is offered late (counted).
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "common/channel/medium.hpp"
#include "common/channel_link.hpp"
#include "common/link_schedule.hpp"
#include "common/scenario.hpp"
#include "common/types.hpp"
#include "idl/bridge/samples.hpp"

namespace auvsim {

/// Every outcome and node counter of the medium, for link_stats and logs.
struct MediumTotals {
  std::uint64_t late_inputs = 0;    // samples offered after the medium passed their stamp
  std::uint64_t held_releases = 0;  // times the medium went on without a node's sample
};

class MediumRelay {
 public:
  /// Throws channel::ProfileError if the profile does not fit the scenario's vehicles.
  MediumRelay(const channel::LinkProfile& profile, const Scenario& scenario, double max_hold_s);

  /// A sample from its source (a vehicle of the scenario with a finite stamp; false otherwise).
  bool Ingest(const PositionSample& s);
  /// The true position of a vehicle (truth), used until its samples carry one.
  void UpdatePosition(int id, const Vec3& p_N);

  /// Runs the medium as far as it is settled (never beyond t_now) and returns the deliveries
  /// due by then, in delivery-time order. With the event log on, fates go to `events`.
  std::vector<PositionDelivery> TakeDue(double t_now, std::vector<LinkEvent>* events);
  /// When TakeDue next has something to do (+inf: only a new sample can change that).
  [[nodiscard]] double NextDueTime() const;

  /// A live profile change on one directed link: a profile with a medium block switches the
  /// medium and MAC for everyone (refused: the medium stays as it was, and the reason is
  /// returned); every profile's loss, blackouts and range table apply on top on that link.
  std::string Apply(const LinkProfileChange& change);
  /// Why `profile` cannot run on this medium (empty: it can). Profiles without a medium block
  /// always can (they only add loss on top).
  [[nodiscard]] std::string Check(const channel::LinkProfile& profile) const;

  /// The link_stats of the listened pairs `links` at sim time t: sent = the source's
  /// emissions, delivered = handed over, dropped by outcome (channel::OutcomeName).
  [[nodiscard]] std::vector<LinkStatsSample> Stats(const std::vector<LinkKey>& links,
                                                   double t) const;

  void EnableEventLog() { channel_.EnableRecords(); }
  [[nodiscard]] const channel::Medium& medium() const { return channel_.medium(); }
  [[nodiscard]] const MediumTotals& totals() const { return totals_; }

 private:
  struct Node {
    std::deque<PositionSample> queue;  // received, not yet offered, by t_tx
    double stamp = -1e300;             // t_tx of the newest sample received
    bool has_position = false;         // positions_ holds one of its samples' (not truth)
    std::uint32_t last_seq = 0;
    std::uint64_t gaps = 0;  // samples missing in the input sequence
  };
  [[nodiscard]] std::size_t IndexOf(int id) const;
  /// Exclusive: the medium may run up to (not including) this time.
  [[nodiscard]] double Horizon() const;
  [[nodiscard]] double EarliestQueued() const;
  void Advance(double t, std::vector<PositionDelivery>& out);
  void Log(double t_now, const std::vector<PositionDelivery>& due, std::vector<LinkEvent>& events);

  MediumChannel channel_;
  double period_;
  double max_hold_;
  std::vector<Node> nodes_;
  std::vector<Vec3> positions_;
  double t_medium_ = -1e300;  // last Advance
  bool started_ = false;      // a sample arrived (agents send from the epoch on)
  std::map<std::pair<int, int>, std::string> names_;  // profile applied last per pair
  MediumTotals totals_;
  // Event log: delivered frames waiting for their hand-over, by (src, dst, seq).
  std::map<std::tuple<int, int, std::uint32_t>, LinkEvent> awaiting_;
};

}  // namespace auvsim
