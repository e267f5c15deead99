// The link emulator's core, with no DDS and no clock: callers pass sim time in. One Link
// (common/link.hpp) per directed link decides each sample's fate and delivery time; the Relay
// counts what the links cannot see (unintended input gaps, delay statistics, unknown range)
// and hands out due deliveries across all links in delivery-time order.
// Thread-safe: Ingest / UpdatePosition run on DDS listener threads, TakeDue on the delivery
// thread, Stats on the main thread.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <unordered_map>
#include <utility>
#include <vector>

#include "common/histogram.hpp"
#include "common/leader_input.hpp"
#include "common/link.hpp"
#include "common/link_schedule.hpp"
#include "common/scenario.hpp"
#include "common/types.hpp"
#include "link_emulator/medium_relay.hpp"
#include "runtime/samples.hpp"

namespace auvsim {

/// A directed link: src (the leader, whose position is carried) -> dst (its follower).
using DirectedLink = LinkKey;

/// Every follower listens to its leader: one link (leader -> follower) per follower.
std::vector<DirectedLink> LinksFromScenario(const Scenario& scenario);

/// Makes the channel of one directed link (same shape as the in-process engine's factory).
using LinkFactory = std::function<std::unique_ptr<Link>(int src, int dst)>;

/// Ideal links for every pair (deliver at once, never drop).
LinkFactory IdealLinkFactory();

class Relay {
 public:
  Relay(std::vector<DirectedLink> links, const LinkFactory& make_link);

  /// A sample arrived from src at sim time t_now: counts input gaps by sequence number and
  /// sends it on every link from src. Returns false if no link carries src's samples.
  /// `writer`: the DDS writer that carried it (the shared medium waits for its sources).
  /// `p_true`: the sender's true position at s.t_tx, which ranges its links and its frames on
  /// the shared medium (never relayed); without it, the estimate s.p_N stands for it.
  bool Ingest(const PositionSample& s, const Vec3& p_true, double t_now,
              const WriterId& writer = WriterId{});
  bool Ingest(const PositionSample& s, double t_now, const WriterId& writer = WriterId{}) {
    return Ingest(s, s.p_N, t_now, writer);
  }
  /// A position_tx writer matched or was lost (MediumRelay::WriterMatched / WriterLost; the
  /// links do not need them).
  void WriterMatched(const WriterId& writer);
  void WriterLost(const WriterId& writer);

  /// The true position of a vehicle (from `truth`), for the range of its links.
  void UpdatePosition(int id, const Vec3& p_N);

  /// Sim time of the earliest pending delivery over all links, +inf if none.
  [[nodiscard]] double NextDeliveryTime() const;

  /// Releases every delivery due at or before t_now, ordered by t_rx (ties: link order).
  std::vector<PositionDelivery> TakeDue(double t_now);

  /// Cumulative per-link report at sim time t_now.
  [[nodiscard]] std::vector<LinkStatsSample> Stats(double t_now) const;

  /// Installs the scheduler of link profiles (its links must be links(), in that order). From
  /// then on every sample is submitted under the profile active at its time, and Stats names
  /// it. Links that are not ChannelLinks keep their channel (and report it as "ideal").
  void SetScheduler(std::unique_ptr<LinkScheduler> scheduler);
  /// Runs `fn` on the scheduler under the relay's lock (to add or clear overrides); false if
  /// none is installed.
  bool WithScheduler(const std::function<void(LinkScheduler&)>& fn);
  /// Applies the schedule up to t_now; returns every change applied since the previous call
  /// (also those applied while ingesting samples).
  std::vector<LinkProfileChange> AdvanceSchedule(double t_now);
  /// Sim time of the next scheduled profile change, +inf if none.
  [[nodiscard]] double NextScheduleChange() const;

  /// Runs the shared medium instead of the links (a profile with a medium block): from then
  /// on samples, deliveries, stats and profile changes go through it; the links stay unused.
  void UseMedium(std::unique_ptr<MediumRelay> medium);
  [[nodiscard]] bool medium() const { return medium_ != nullptr; }
  /// Runs `fn` on the medium under the relay's lock; false without one.
  bool WithMedium(const std::function<void(const MediumRelay&)>& fn) const;
  /// Profile changes the medium refused since the previous call ("1-2 -> p: why").
  std::vector<std::string> TakeRefusals();

  /// Turns the per-sample event log on (off by default, and then free): every drop is logged
  /// when the channel decides it, every delivery when TakeDue releases it.
  void EnableEventLog();
  /// The events logged since the previous call, in the order they happened.
  std::vector<LinkEvent> TakeEvents();

  /// Samples whose sequence number did not increase (duplicates or reordering upstream),
  /// samples from sources no link carries, and sends with no known range, since start.
  [[nodiscard]] std::uint64_t out_of_order_inputs() const;
  [[nodiscard]] std::uint64_t unrouted_inputs() const;
  /// Sequence numbers too far from their source's previous one (SequenceGuard::kJump).
  [[nodiscard]] std::uint64_t seq_jumps() const;
  [[nodiscard]] std::uint64_t unknown_range_sends() const;

  [[nodiscard]] const std::vector<DirectedLink>& links() const { return links_; }

 private:
  struct LinkState {
    std::unique_ptr<Link> link;
    std::uint64_t unintended_gaps = 0;
    DelayHistogram delay;
    // Event log only: when each scheduled sample was submitted, by seq, and how many copies
    // of it are still to be released.
    struct Scheduled {
      double t_in = 0.0;
      int copies = 0;
    };
    std::unordered_map<std::uint32_t, Scheduled> scheduled;
  };
  struct SourceState {
    SequenceGuard seq;
    std::vector<std::size_t> links;  // indices into state_ of the links from this source
  };

  void AdvanceLocked(double t_now);

  mutable std::mutex mutex_;
  std::unique_ptr<LinkScheduler> scheduler_;
  std::unique_ptr<MediumRelay> medium_;
  std::vector<std::string> refusals_;
  std::vector<LinkProfileChange> changes_;  // applied, not yet returned by AdvanceSchedule
  std::vector<DirectedLink> links_;
  std::vector<LinkState> state_;
  std::map<int, SourceState> sources_;
  std::map<int, Vec3> positions_;
  bool event_log_ = false;
  std::vector<LinkEvent> events_;
  std::uint64_t out_of_order_ = 0;
  std::uint64_t unrouted_ = 0;
  std::uint64_t seq_jumps_ = 0;
  std::uint64_t unknown_range_ = 0;
};

}  // namespace auvsim
