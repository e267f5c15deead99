// The view's messages from what the monitor records: the one place where truth, link reports,
// per-sample link events, run events and medium reports become channel messages
// (view/channels.hpp). Pure (no threads, clocks or sockets): a live run feeds it as samples
// arrive (view/live.hpp), a replay feeds it the recording in time order (view/replay.hpp), and
// both get the same messages for the same data.
//
//  * Truth is grouped by tick (every agent stamps its truth k / monitor_hz on the same grid): a
//    tick is emitted once every vehicle's sample is in, or, without some, once a sample more
//    than `grace_s` newer has arrived. Per tick: /vehicles, /poses/*, /formation/pairs (pair
//    error |eta1_f - eta1_l - d| with the leader's sample of the same tick), /scene every
//    scene_every-th tick, /status and /tf at each new whole second. (FeedConfigFor: grace 2 s
//    or 5 ticks, silence 2 s or 10 ticks, /scene at 5 Hz or less.)
//  * A vehicle without truth for silence_s while others go on is a vehicle_silent event (its
//    process died or stalled; vehicle_resumed when it comes back).
//  * /status's delivery ratio sums the newest link report per link that is at least 1 s older
//    than the tick, so that it does not depend on which report arrived first.
//  * On a shared medium, the per-sample link events (--event-log) of one emission (sender,
//    seq, time on the air) are one frame, emitted when every other node's outcome is in (or
//    30 s of sim time later, with what came).
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "common/base/messages.hpp"
#include "common/model/scenario.hpp"
#include "view/protocol.hpp"

namespace auvsim::view {

/// What the feed needs of the scenario.
struct FeedConfig {
  std::string scenario;
  double duration_s = 0.0;
  double monitor_hz = 10.0;      // the truth rate
  std::vector<int> ids;          // in the scenario's order
  std::map<int, int> leader;     // follower -> its leader
  std::map<int, Vec3> offset;    // follower -> d, NED (m)
  bool medium = false;           // a shared medium: link events are frames
  double frame_airtime_s = 0.0;  // one frame's time on the air (s)
  double grace_s = 2.0;          // how long a tick waits for a missing vehicle (sim s)
  double silence_s = 2.0;        // truth missing this long: vehicle_silent (sim s)
  int scene_every = 2;           // /scene every n-th tick
};

/// The scenario's FeedConfig (a link profile that does not load counts as no medium).
FeedConfig FeedConfigFor(const Scenario& sc);

struct FeedCounters {
  std::uint64_t ticks = 0;
  std::uint64_t partial_ticks = 0;  // emitted without every vehicle
  std::uint64_t late_truth = 0;     // arrived after its tick was emitted: not shown
  std::uint64_t frames = 0;
  std::uint64_t partial_frames = 0;
};

/// Sim time in ns as a message time (0 for times before the start).
std::uint64_t LogTimeNs(double t);

class ViewFeed {
 public:
  explicit ViewFeed(FeedConfig config);

  /// The channels whose messages are made (the others cost nothing); the event history, the
  /// newest status and the newest report per link are kept whatever is wanted.
  void SetWanted(ChannelSet wanted) { wanted_ = wanted; }
  void Add(const VehicleTruth& v);
  void Add(const LinkStatsSample& s);
  void Add(const LinkEvent& e);
  void Add(const RunEvent& e);
  void Add(const MediumStatsSample& m);
  /// The end of the data: emits the pending ticks and frames.
  void Finish();
  /// Appends the messages made since the last call.
  void Take(std::vector<Message>& out);
  /// What a new subscriber of `channel` gets first: the event history (/events), the newest
  /// status (/status), the newest report of each link (/links), the newest medium report.
  void Latched(std::uint32_t channel, std::vector<Message>& out) const;
  /// The newest sim time seen in truth or events (s).
  [[nodiscard]] double newest_t() const { return newest_t_; }
  [[nodiscard]] const FeedCounters& counters() const { return counters_; }
  [[nodiscard]] const FeedConfig& config() const { return c_; }

 private:
  struct LinkReport {
    double t;
    std::uint64_t sent, delivered;
  };
  using FrameKey = std::tuple<int, std::uint32_t, double>;  // sender, seq, t on the air

  [[nodiscard]] bool Want(std::uint32_t channel) const { return (wanted_ & Bit(channel)) != 0; }
  void Push(std::uint32_t channel, double t, std::string payload);
  void EmitReadyTicks(bool all);
  void EmitTick(double t, std::vector<VehicleTruth>& samples);
  void DetectSilence(double t, const std::vector<VehicleTruth>& samples);
  void EmitStatus(double t, const std::vector<VehicleTruth>& samples);
  void EmitScene(double t, const std::vector<VehicleTruth>& samples);
  void EmitFrame(std::map<FrameKey, std::vector<LinkEvent>>::iterator it);
  void EmitOldFrames(double t);
  [[nodiscard]] std::optional<double> DeliveryBefore(double t) const;

  FeedConfig c_;
  std::map<int, std::size_t> index_;  // id -> position in c_.ids
  ChannelSet wanted_ = ~ChannelSet{0};
  std::vector<Message> out_;
  FeedCounters counters_;
  double newest_t_ = 0.0;
  double newest_truth_t_ = -1e300;
  double last_tick_t_ = -1e300;  // newest tick emitted
  std::map<double, std::vector<VehicleTruth>> pending_;
  std::map<int, double> last_seen_;
  std::set<int> silent_;
  long last_status_second_ = -1000000;
  std::map<std::pair<int, int>, std::deque<LinkReport>> reports_;
  std::map<std::pair<int, int>, LinkStatsSample> newest_link_;
  std::optional<Message> status_, medium_;
  std::deque<Message> history_;     // /events
  std::size_t events_pending_ = 0;  // of history_'s newest, made but not yet taken
  bool status_pending_ = false;     // status_ made but not yet taken
  std::map<FrameKey, std::vector<LinkEvent>> frames_;
  std::set<FrameKey> emitted_frames_;
  std::deque<FrameKey> emitted_order_;
};

}  // namespace auvsim::view
