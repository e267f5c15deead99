// The link emulator's core, with no DDS and no clock: callers pass sim time in. The channel
// (common/channel/formation_channel.hpp: pipes or the shared medium, the same the in-process engine
// drives) decides each sample's fate and delivery time; the Relay makes it thread-safe, runs
// the link schedule and live commands over it, and counts what reaches it per source: input
// gaps, reordering and refused sequence jumps (one SequenceGuard per source, whatever the
// channel), samples from sources nothing carries.
// Thread-safe: Ingest / UpdatePosition run on DDS listener threads, TakeDue on the delivery
// thread, Stats on the main thread.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "common/base/messages.hpp"
#include "common/base/types.hpp"
#include "common/channel/formation_channel.hpp"
#include "common/channel/link_schedule.hpp"
#include "common/model/leader_input.hpp"
#include "common/model/scenario.hpp"

namespace auvsim {

class Relay {
 public:
  explicit Relay(std::unique_ptr<Channel> channel);
  /// Pipes over `links`, each made by `make_link` (tests).
  Relay(std::vector<LinkKey> links, const LinkFactory& make_link);

  /// A sample arrived from src at sim time t_now: counts input gaps by sequence number and
  /// submits it to the channel. Returns false if the channel carries nothing from src.
  /// `writer`: the DDS writer that carried it (the shared medium waits for its sources).
  /// `p_true`: the sender's true position at s.t_tx, which ranges its links and its frames on
  /// the shared medium (never relayed); without it, the estimate s.p_N stands for it.
  bool Ingest(const PositionSample& s, const Vec3& p_true, double t_now,
              const WriterId& writer = WriterId{});
  bool Ingest(const PositionSample& s, double t_now, const WriterId& writer = WriterId{}) {
    return Ingest(s, s.p_N, t_now, writer);
  }
  /// A position_tx writer matched or was lost (Channel::WriterMatched / WriterLost).
  void WriterMatched(const WriterId& writer);
  void WriterLost(const WriterId& writer);

  /// The true position of a vehicle (from `truth`), for the range of its links.
  void UpdatePosition(int id, const Vec3& p_N);

  /// Sim time of the earliest pending delivery, +inf if none.
  [[nodiscard]] double NextDeliveryTime() const;

  /// Releases every delivery due at or before t_now, ordered by t_rx.
  std::vector<PositionDelivery> TakeDue(double t_now);

  /// Cumulative per-link report at sim time t_now.
  [[nodiscard]] std::vector<LinkStatsSample> Stats(double t_now) const;
  /// The shared medium's counters, if the channel is one (topic medium_stats).
  [[nodiscard]] std::optional<MediumRecord> Record() const;
  /// Why `profile` cannot run on the channel (empty: it can).
  [[nodiscard]] std::string Check(const channel::LinkProfile& profile) const;
  /// One line for the log: what runs.
  [[nodiscard]] std::string Describe() const;
  /// Runs `fn` on the channel under the relay's lock.
  void WithChannel(const std::function<void(const Channel&)>& fn) const;

  /// Installs the scheduler of link profiles (its links must be links(), in that order). From
  /// then on every sample is submitted under the profile active at its time, and Stats names
  /// it.
  void SetScheduler(std::unique_ptr<LinkScheduler> scheduler);
  /// Runs `fn` on the scheduler under the relay's lock (to add or clear overrides); false if
  /// none is installed.
  bool WithScheduler(const std::function<void(LinkScheduler&)>& fn);
  /// Applies the schedule up to t_now; returns every change applied since the previous call
  /// (also those applied while ingesting samples).
  std::vector<LinkProfileChange> AdvanceSchedule(double t_now);
  /// Sim time of the next scheduled profile change, +inf if none.
  [[nodiscard]] double NextScheduleChange() const;
  /// Profile changes the channel refused since the previous call ("1-2 -> p: why").
  std::vector<std::string> TakeRefusals();

  /// Turns the per-sample event log on (off by default, and then free): every drop is logged
  /// when the channel decides it, every delivery when TakeDue releases it.
  void EnableEventLog();
  /// The events logged since the previous call, in the order they happened.
  std::vector<LinkEvent> TakeEvents();

  /// Samples whose sequence number did not increase (duplicates or reordering upstream),
  /// samples from sources the channel does not carry, and sends with no known range, since
  /// start.
  [[nodiscard]] std::uint64_t out_of_order_inputs() const;
  [[nodiscard]] std::uint64_t unrouted_inputs() const;
  /// Sequence numbers too far from their source's previous one (SequenceGuard::kJump).
  [[nodiscard]] std::uint64_t seq_jumps() const;
  [[nodiscard]] std::uint64_t unknown_range_sends() const;

  [[nodiscard]] const std::vector<LinkKey>& links() const { return channel_->links(); }

 private:
  struct SourceState {
    SequenceGuard seq;
    std::uint64_t gaps = 0;  // samples missing in its input sequence (local loss)
  };

  void AdvanceLocked(double t_now);
  std::vector<LinkEvent>* EventsLocked() { return event_log_ ? &events_ : nullptr; }

  mutable std::mutex mutex_;
  std::unique_ptr<Channel> channel_;
  std::unique_ptr<LinkScheduler> scheduler_;
  std::vector<std::string> refusals_;
  std::vector<LinkProfileChange> changes_;  // applied, not yet returned by AdvanceSchedule
  std::map<int, SourceState> sources_;
  bool event_log_ = false;
  std::vector<LinkEvent> events_;
  std::uint64_t out_of_order_ = 0;
  std::uint64_t unrouted_ = 0;
  std::uint64_t seq_jumps_ = 0;
};

}  // namespace auvsim
