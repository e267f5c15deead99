#include "view/replay.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <utility>

#include "common/config/config.hpp"
#include "recording/recording.hpp"
#include "view/channels.hpp"
#include "view/server.hpp"

namespace auvsim::view {
namespace {

namespace fs = std::filesystem;

double WallNow() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

std::shared_ptr<const ReplayData> LoadReplay(const std::string& run_dir) {
  std::error_code ec;
  if (!fs::is_directory(run_dir, ec)) throw ViewError(run_dir + ": not a run directory");
  const std::string rec_path = (fs::path(run_dir) / "recording.sqlite").string();
  const std::string scenario_path = (fs::path(run_dir) / "scenario.yaml").string();
  if (!fs::exists(rec_path, ec)) {
    throw ViewError(run_dir + ": no recording.sqlite (a distributed run, auvsim run, makes one)");
  }
  if (!fs::exists(scenario_path, ec)) throw ViewError(run_dir + ": no scenario.yaml");
  auto data = std::make_shared<ReplayData>();
  Recording rec;
  try {
    data->config = FeedConfigFor(LoadScenario(scenario_path));
    rec = ReadRecording(rec_path);
    data->link_events = ReadLinkEvents(rec_path);
  } catch (const std::exception& e) {
    throw ViewError(std::string(e.what()));
  }
  if (rec.truth.empty()) throw ViewError(rec_path + ": no truth samples: nothing to show");
  data->complete = rec.complete();
  data->truth = std::move(rec.truth);
  data->links = std::move(rec.link_stats);
  data->events = std::move(rec.events);
  if (rec.medium.medium.present) data->medium = rec.medium;
  std::vector<ReplayData::Item>& order = data->order;
  const auto add = [&order](const auto& items, ReplayData::Kind kind, auto time_of) {
    for (std::size_t i = 0; i < items.size(); ++i) {
      order.push_back({time_of(items[i]), kind, static_cast<std::uint32_t>(i)});
    }
  };
  add(data->events, ReplayData::kEvent, [](const RunEvent& e) { return e.t; });
  add(data->links, ReplayData::kLink, [](const LinkStatsSample& l) { return l.t; });
  if (data->medium) order.push_back({data->medium->t, ReplayData::kMedium, 0});
  add(data->link_events, ReplayData::kLinkEvent, [](const LinkEvent& e) { return e.t_in; });
  add(data->truth, ReplayData::kTruth, [](const VehicleTruth& v) { return v.t; });
  std::stable_sort(order.begin(), order.end(),
                   [](const ReplayData::Item& a, const ReplayData::Item& b) {
                     return a.t < b.t || (a.t == b.t && a.kind < b.kind);
                   });
  data->t_start = std::min(0.0, data->truth.front().t);
  data->t_end = std::max(order.back().t, data->truth.back().t);
  return data;
}

ReplaySource::ReplaySource(std::shared_ptr<const ReplayData> data, double speed)
    : data_(std::move(data)),
      feed_(data_->config),
      playhead_(data_->t_start),
      speed_(std::clamp(speed, kMinSpeed, kMaxSpeed)) {}

void ReplaySource::Feed(const ReplayData::Item& item) {
  switch (item.kind) {
    case ReplayData::kEvent:
      feed_.Add(data_->events[item.index]);
      break;
    case ReplayData::kLink:
      feed_.Add(data_->links[item.index]);
      break;
    case ReplayData::kMedium:
      feed_.Add(*data_->medium);
      break;
    case ReplayData::kLinkEvent:
      feed_.Add(data_->link_events[item.index]);
      break;
    case ReplayData::kTruth:
      feed_.Add(data_->truth[item.index]);
      break;
  }
}

void ReplaySource::Poll(ChannelSet wanted, std::vector<Message>& out) {
  const double now = WallNow();
  // A poll that came late (a slow client is not polled) does not jump the playhead.
  const double dt = last_wall_ < 0.0 ? 0.0 : std::min(now - last_wall_, 0.25);
  last_wall_ = now;
  feed_.SetWanted(wanted);
  if (relatch_) {
    for (std::uint32_t ch = 0; ch < 64; ++ch) {
      if ((wanted & Bit(ch)) != 0) feed_.Latched(ch, out);
    }
    relatch_ = false;
  }
  // Nothing subscribed yet (a client that just connected): the playback waits for it.
  if (playing_ && wanted != 0) playhead_ = std::min(playhead_ + dt * speed_, data_->t_end);
  std::size_t fed = 0;
  const std::vector<ReplayData::Item>& order = data_->order;
  while (cursor_ < order.size() && order[cursor_].t <= playhead_) {
    if (++fed > kMaxItemsPerPoll) {
      playhead_ = order[cursor_].t;  // the rest next poll
      break;
    }
    Feed(order[cursor_++]);
  }
  if (cursor_ == order.size() && !finished_ && playhead_ >= data_->t_end) {
    feed_.Finish();
    finished_ = true;
    playing_ = false;
    state_changed_ = true;
  }
  feed_.Take(out);
  if ((wanted & Bit(kPlayback)) != 0 && (state_changed_ || now - last_state_wall_ >= 0.25)) {
    const std::uint64_t ns = LogTimeNs(playhead_);
    const nlohmann::json state = {
        {"timestamp", {{"sec", ns / 1000000000u}, {"nsec", ns % 1000000000u}}},
        {"t", playhead_},
        {"t_start", data_->t_start},
        {"t_end", data_->t_end},
        {"playing", playing_},
        {"ended", finished_},
        {"speed", speed_}};
    out.push_back(Message{kPlayback, ns, state.dump()});
    state_changed_ = false;
    last_state_wall_ = now;
  }
}

std::uint64_t ReplaySource::TimeNs() const { return LogTimeNs(playhead_); }

void ReplaySource::Latched(std::uint32_t channel, std::vector<Message>& out) {
  feed_.Latched(channel, out);
}

void ReplaySource::Seek(double t) {
  feed_ = ViewFeed(data_->config);
  feed_.SetWanted(0);  // the state up to t (events, status, links), no messages
  cursor_ = 0;
  const std::vector<ReplayData::Item>& order = data_->order;
  while (cursor_ < order.size() && order[cursor_].t <= t) Feed(order[cursor_++]);
  std::vector<Message> none;
  feed_.Take(none);
  playhead_ = t;
  finished_ = false;
  relatch_ = true;
  state_changed_ = true;
}

std::string ReplaySource::Playback(const PlaybackRequest& r) {
  if (r.speed > 0.0) {
    if (!std::isfinite(r.speed)) return "speed must be a finite number";
    speed_ = std::clamp(r.speed, kMinSpeed, kMaxSpeed);
  }
  if (r.action == "pause") {
    playing_ = false;
  } else if (r.action == "play") {
    if (finished_) Seek(data_->t_start);
    playing_ = true;
  } else if (r.action == "seek") {
    if (!std::isfinite(r.t)) return "seek: t must be a finite number";
    Seek(std::clamp(r.t, data_->t_start, data_->t_end));
  } else if (r.action != "speed") {
    return "unknown action '" + r.action.substr(0, 32) + "' (play, pause, seek, speed)";
  }
  state_changed_ = true;
  return {};
}

}  // namespace auvsim::view
