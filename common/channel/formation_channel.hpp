// The channel between the vehicles of a formation: what both engines drive. The in-process
// engine and the link emulator hand it every position sample a vehicle sends and take from it
// the deliveries that are due; what happens between (delay, loss, capacity, collisions) is the
// implementation's. Two implementations: pipes, one independent link per leader -> follower
// pair (PipeChannel, common/channel/pipe_channel.hpp), and one shared acoustic medium for every
// vehicle (MediumChannel, common/channel/medium_channel.hpp). MakeChannel, the one place that tells
// them apart, picks by the profile (a `medium:` block). Pure: no clock, no DDS, no threads
// (the link emulator's Relay locks around it); callers pass sim time in.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/base/messages.hpp"
#include "common/base/run_record.hpp"
#include "common/base/types.hpp"
#include "common/channel/link.hpp"
#include "common/channel/link_profile.hpp"
#include "common/channel/link_schedule.hpp"
#include "common/model/scenario.hpp"

namespace auvsim {

class ScenarioMedium;

/// A DDS writer of position samples, by its publication handle (GUID). The all-zero id is a
/// source that never goes away (the in-process engine, tests without DDS).
using WriterId = std::array<std::uint8_t, 16>;

/// Makes the link of one directed pipe (src -> dst).
using LinkFactory = std::function<std::unique_ptr<Link>(int src, int dst)>;

class Channel {
 public:
  virtual ~Channel() = default;

  /// Whether the channel carries samples of vehicle `id` (pipes: a leader of some follower;
  /// the shared medium: every vehicle, whose frames its followers decode and the others
  /// overhear). The engines send only these vehicles' samples.
  [[nodiscard]] virtual bool Carries(int id) const = 0;

  /// A sample from its source, reaching the channel at sim time t_now, carried by `writer`,
  /// with the source's true position at s.t_tx (`p_true`: the range of what it sends; never
  /// relayed, receivers get the estimate s.p_N). Returns false if nothing carries it. With
  /// `events`, the fates decided now are appended there (the per-sample event log).
  virtual bool Submit(const PositionSample& s, const Vec3& p_true, double t_now,
                      const WriterId& writer, std::vector<LinkEvent>* events) = 0;
  /// The true position of a vehicle (from `truth`, or the engine's state), for ranges.
  virtual void UpdatePosition(int id, const Vec3& p_N) = 0;
  /// A position_tx writer matched or was lost (only the shared medium waits for writers).
  virtual void WriterMatched(const WriterId& /*writer*/) {}
  virtual void WriterLost(const WriterId& /*writer*/) {}

  /// Every delivery due at or before t_now, ordered by delivery time. With `events`, the
  /// deliveries handed over (and fates decided meanwhile) are appended there.
  virtual std::vector<PositionDelivery> TakeDue(double t_now, std::vector<LinkEvent>* events) = 0;
  /// When TakeDue next has something to do (+inf: nothing pending, or only a new sample or a
  /// lost writer can change that).
  [[nodiscard]] virtual double NextDueTime() const = 0;

  /// Why `profile` cannot run on this channel (empty: it can).
  [[nodiscard]] virtual std::string Check(const channel::LinkProfile& profile) const = 0;
  /// A profile change of one directed link (a schedule entry or a link command). Returns why
  /// it was refused (the channel then stays as it was), or empty.
  virtual std::string Apply(const LinkProfileChange& change) = 0;
  /// The profile every link starts on (the base of a LinkScheduler).
  [[nodiscard]] virtual channel::LinkProfile BaseProfile() const = 0;

  /// The directed links of the formation, in scenario order.
  [[nodiscard]] virtual const std::vector<LinkKey>& links() const = 0;
  /// The link_stats of every link at sim time t (without unintended_gaps, which the caller
  /// counts from the input sequence: one gap counter for every channel).
  [[nodiscard]] virtual std::vector<LinkStatsSample> Stats(double t) const = 0;
  /// The run record's counters of one link.
  [[nodiscard]] virtual LinkCounters Counters(const LinkKey& link) const = 0;
  /// The shared medium's own counters (per node, per pair), if the channel is one.
  [[nodiscard]] virtual std::optional<MediumRecord> Record() const { return std::nullopt; }
  /// The shared medium itself (its MAC, its per-frame records), if the channel is one.
  [[nodiscard]] virtual ScenarioMedium* shared_medium() { return nullptr; }

  /// Samples sent with no known range (an end whose position was never given), since start.
  [[nodiscard]] virtual std::uint64_t unknown_range_sends() const { return 0; }
  /// Turns on the records the per-sample event log is built from (off: free).
  virtual void EnableEventLog() {}
  /// One line for the log: what runs.
  [[nodiscard]] virtual std::string Describe() const = 0;
};

/// Ideal links for every pair (deliver at once, never drop).
LinkFactory IdealLinkFactory();

/// The channel of a scenario on `profile`: the shared medium when the profile has a `medium:`
/// block, else pipes, each link made by `make_link` (empty: a ChannelLink of the profile,
/// seeded per link like every run of the same scenario). Throws channel::ProfileError when a
/// medium does not fit the scenario's vehicles.
std::unique_ptr<Channel> MakeChannel(const channel::LinkProfile& profile, const Scenario& scenario,
                                     const LinkFactory& make_link = {});

}  // namespace auvsim
