// The replay of a finished run (`auvsim view RUN_DIR`): the run's recording.sqlite through the
// same feed (view/feed.hpp) and server as the live view, so a replay shows the live run's
// messages. Each client plays its own copy: play, pause, seek and speed (the auvsim.playback
// op) change that client's playback only, never the recording.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/base/messages.hpp"
#include "view/feed.hpp"
#include "view/protocol.hpp"

namespace auvsim::view {

/// A run directory's recording, in time order.
struct ReplayData {
  FeedConfig config;
  std::vector<VehicleTruth> truth;
  std::vector<LinkStatsSample> links;
  std::vector<LinkEvent> link_events;  // with --event-log
  std::vector<RunEvent> events;
  std::optional<MediumStatsSample> medium;  // the newest (the recording keeps one)
  enum Kind : std::uint8_t { kEvent, kLink, kMedium, kLinkEvent, kTruth };
  struct Item {
    double t;
    Kind kind;
    std::uint32_t index;
  };
  std::vector<Item> order;  // everything above by time (link events by their time on the air)
  double t_start = 0.0, t_end = 0.0;
  bool complete = false;  // the monitor closed the recording cleanly
};

/// Reads RUN_DIR/scenario.yaml and RUN_DIR/recording.sqlite. Throws ViewError saying what is
/// wrong (not a directory, no recording, a recording without truth, a bad scenario).
std::shared_ptr<const ReplayData> LoadReplay(const std::string& run_dir);

class ReplaySource final : public Source {
 public:
  /// Plays from the start at `speed` (sim s per wall s).
  ReplaySource(std::shared_ptr<const ReplayData> data, double speed);

  void Poll(ChannelSet wanted, std::vector<Message>& out) override;
  [[nodiscard]] std::uint64_t TimeNs() const override;
  void Latched(std::uint32_t channel, std::vector<Message>& out) override;
  std::string Playback(const PlaybackRequest& request) override;

  /// Largest number of recorded items fed per poll: a high speed plays in steps of this.
  static constexpr std::size_t kMaxItemsPerPoll = 20000;
  static constexpr double kMinSpeed = 0.01, kMaxSpeed = 1000.0;

 private:
  void Feed(const ReplayData::Item& item);
  void Seek(double t);

  std::shared_ptr<const ReplayData> data_;
  ViewFeed feed_;
  std::size_t cursor_ = 0;
  double playhead_ = 0.0;
  double speed_ = 1.0;
  bool playing_ = true;
  bool finished_ = false;  // the feed has had everything
  bool relatch_ = false;   // after a seek: resend the latched messages
  bool state_changed_ = true;
  double last_wall_ = -1.0;
  double last_state_wall_ = -1.0;
};

}  // namespace auvsim::view
