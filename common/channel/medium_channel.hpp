// The shared acoustic medium as the formation's channel (a profile with a `medium:` block;
// formation_channel.hpp): one channel::Medium for every vehicle instead of one link per
// directed pair, driven the same way by the in-process engine and the link emulator. Pure (no
// DDS, no clock, not thread-safe: the emulator's Relay locks around it).
//
// The medium's MAC takes, at each of its
// events (a TDMA slot start, an ALOHA attempt), the newest sample whose time stamp t_tx (the
// agent's measurement time) is at or before the event. Samples reach the emulator some time
// after t_tx (a wall-clock latency that grows without bound under machine load), so the
// medium runs behind the clock: it is advanced only up to the horizon before which every
// awaited node's newest sample is known. Agents send every `sample_period_s` on the shared
// clock, so after node i's sample stamped w_i its next one is stamped w_i + period at the
// earliest and everything before min_i (w_i + period) is settled. There is no timeout: a node
// is awaited for as long as the DDS writer that carried its samples is alive. Only the loss
// of that writer (the agent exited: at once; it crashed: after its participant's lease) lets
// the medium go on without it (WriterLost). A node not heard from yet is awaited while some
// live writer has carried nothing yet (it may be that node's); without writer tracking (no
// WriterMatched call) every node is awaited until heard. A sample that arrives after the
// medium went past its stamp (from a node let go, or a writer that was never announced) is
// offered late, and counted.
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <map>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "common/base/messages.hpp"
#include "common/base/types.hpp"
#include "common/channel/channel_link.hpp"
#include "common/channel/formation_channel.hpp"
#include "common/channel/link_schedule.hpp"
#include "common/channel/medium.hpp"
#include "common/model/scenario.hpp"

namespace auvsim {

/// The relay's own counters, for logs.
struct MediumTotals {
  std::uint64_t late_inputs = 0;   // samples offered after the medium passed their stamp
  std::uint64_t nodes_let_go = 0;  // nodes no longer awaited: every writer of theirs was lost
};

class MediumChannel final : public Channel {
 public:
  /// Throws channel::ProfileError if the profile does not fit the scenario's vehicles.
  MediumChannel(const channel::LinkProfile& profile, const Scenario& scenario);

  [[nodiscard]] bool Carries(int id) const override { return IndexOf(id) < nodes_.size(); }
  /// A sample from its source (a vehicle of the scenario with a finite stamp; false otherwise),
  /// queued until the medium reaches its stamp; `p_true` ranges its frames (as in-process).
  bool Submit(const PositionSample& s, const Vec3& p_true, double t_now, const WriterId& writer,
              std::vector<LinkEvent>* events) override;
  /// A position_tx writer matched (its samples may follow) or was lost (unmatched, or its
  /// liveliness lost): a node all of whose writers are lost is no longer awaited.
  void WriterMatched(const WriterId& writer) override;
  void WriterLost(const WriterId& writer) override;
  /// The true position of a vehicle (truth), used until its samples carry one.
  void UpdatePosition(int id, const Vec3& p_N) override;

  /// Runs the medium as far as it is settled (never beyond t_now) and returns the deliveries
  /// due by then, in delivery-time order. With the event log on, fates go to `events`.
  std::vector<PositionDelivery> TakeDue(double t_now, std::vector<LinkEvent>* events) override;
  [[nodiscard]] double NextDueTime() const override;

  /// Profiles without a medium block always fit (they only add loss on top); one with a
  /// medium block must fit the scenario's vehicles and MAC.
  [[nodiscard]] std::string Check(const channel::LinkProfile& profile) const override;
  /// A profile with a medium block switches the medium and MAC for everyone (refused: the
  /// medium stays as it was); every profile's loss, blackouts and range table apply on top on
  /// that link.
  std::string Apply(const LinkProfileChange& change) override;
  [[nodiscard]] channel::LinkProfile BaseProfile() const override { return medium().profile(); }

  [[nodiscard]] const std::vector<LinkKey>& links() const override { return links_; }
  /// sent = the source's emissions, delivered = handed over, dropped by outcome
  /// (channel::OutcomeName), on the listened pairs.
  [[nodiscard]] std::vector<LinkStatsSample> Stats(double t) const override;
  [[nodiscard]] LinkCounters Counters(const LinkKey& link) const override {
    return channel_.Counters(link.src, link.dst);
  }
  [[nodiscard]] std::optional<MediumRecord> Record() const override { return channel_.Record(); }
  [[nodiscard]] ScenarioMedium* shared_medium() override { return &channel_; }
  void EnableEventLog() override { channel_.EnableRecords(); }
  [[nodiscard]] std::string Describe() const override;

  [[nodiscard]] const channel::Medium& medium() const { return channel_.medium(); }
  [[nodiscard]] const MediumTotals& totals() const { return totals_; }

 private:
  struct Queued {
    PositionSample sample;
    Vec3 p_true;  // the sender's true position at sample.t_tx
  };
  struct Node {
    std::deque<Queued> queue;    // received, not yet offered, by t_tx
    double stamp = -1e300;       // t_tx of the newest sample received
    bool has_position = false;   // positions_ holds the true position of one of its samples
    std::set<WriterId> writers;  // every writer that carried one of its samples
  };
  [[nodiscard]] std::size_t IndexOf(int id) const;
  /// Whether the medium waits for node n's next sample.
  [[nodiscard]] bool Awaited(const Node& n) const;
  /// Exclusive: the medium may run up to (not including) this time (+inf: nobody awaited).
  [[nodiscard]] double Horizon() const;
  [[nodiscard]] double EarliestQueued() const;
  void Advance(double t, std::vector<PositionDelivery>& out);
  void Log(double t_now, const std::vector<PositionDelivery>& due, std::vector<LinkEvent>& events);

  ScenarioMedium channel_;
  std::vector<LinkKey> links_;
  double period_;
  std::vector<Node> nodes_;
  // Matched writers, and whether each has carried a sample yet.
  std::map<WriterId, bool> live_writers_;
  std::set<WriterId> lost_writers_;  // a late sample of theirs does not bring them back
  bool tracking_writers_ = false;    // WriterMatched was called
  std::vector<Vec3> positions_;
  double t_medium_ = -1e300;  // last Advance
  bool started_ = false;      // a sample arrived (agents send from the epoch on)
  std::map<std::pair<int, int>, std::string> names_;  // profile applied last per pair
  MediumTotals totals_;
  // Event log: delivered frames waiting for their hand-over, by (src, dst, seq).
  std::map<std::tuple<int, int, std::uint32_t>, LinkEvent> awaiting_;
};

}  // namespace auvsim
