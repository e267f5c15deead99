#include "monitor/monitor_readers.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "auvsim_msgs.h"
#include "idl/bridge/convert.hpp"
#include "idl/bridge/qos.hpp"
#include "runtime/command_guard.hpp"

namespace auvsim {

namespace fdds = eprosima::fastdds::dds;

class MonitorReaders::Listener final : public fdds::DataReaderListener {
 public:
  explicit Listener(MonitorReaders& owner) : owner_(owner) {}
  void on_data_available(fdds::DataReader* reader) override {
    if (reader == owner_.truth_reader_) {
      msgs::VehicleTruth m;
      std::lock_guard lock(owner_.mutex_);
      while (dds::TakeNext(reader, m)) {
        const VehicleTruth v = dds::FromMsg(m);
        if (owner_.AcceptTruth(v) && owner_.Room(owner_.truth_.size(), "truth")) {
          owner_.truth_.push_back(v);
        }
      }
    } else if (reader == owner_.stats_reader_) {
      msgs::LinkStats m;
      std::lock_guard lock(owner_.mutex_);
      while (dds::TakeNext(reader, m)) {
        LinkStatsSample l = dds::FromMsg(m);
        if (owner_.AcceptStats(l) && owner_.Room(owner_.links_.size(), "link_stats")) {
          owner_.links_.push_back(std::move(l));
        }
      }
    } else if (reader == owner_.command_reader_) {
      msgs::LinkCommand m;
      std::lock_guard lock(owner_.mutex_);
      while (dds::TakeNext(reader, m)) {
        LinkCommand c = dds::FromMsg(m);
        if (const auto problem = dds::CheckLinkCommand(c)) {
          std::string what = std::to_string(c.cmd_seq);  // GCC 12: no "#" + string (-Wrestrict)
          what.insert(0, 1, '#');
          what += ": " + problem->message;
          owner_.rejections_.Count("link_command/" + problem->kind, what);
        } else if (owner_.Room(owner_.commands_.size(), "link_command")) {
          owner_.commands_.push_back(std::move(c));
        }
      }
    } else if (reader == owner_.events_reader_) {
      msgs::LinkEventBatch m;
      std::lock_guard lock(owner_.mutex_);
      while (dds::TakeNext(reader, m)) {
        if (m.batch_seq() > owner_.last_batch_ + 1) {
          owner_.lost_batches_ += m.batch_seq() - owner_.last_batch_ - 1;
        }
        owner_.last_batch_ = std::max(owner_.last_batch_, m.batch_seq());
        if (!owner_.Room(owner_.events_.size(), "link_events")) continue;
        for (const auto& e : m.events()) owner_.events_.push_back(dds::FromMsg(e));
      }
    } else if (reader == owner_.medium_reader_) {
      msgs::MediumStats m;
      std::lock_guard lock(owner_.mutex_);
      while (dds::TakeNext(reader, m)) {
        MediumStatsSample s = dds::FromMsg(m);
        if (!owner_.AcceptMedium(s)) continue;
        if (!owner_.medium_ || s.t >= owner_.medium_->t) owner_.medium_ = std::move(s);
      }
    } else if (reader == owner_.control_reader_) {
      msgs::RunControl m;
      while (dds::TakeNext(reader, m)) {
        if (m.stop()) {
          owner_.log_->info("run_control #{}: stop requested ({})", m.cmd_seq(), m.reason());
          owner_.stop_requested_.store(true);
        }
      }
    }
  }

 private:
  MonitorReaders& owner_;
};

MonitorReaders::MonitorReaders(const dds::ParticipantOptions& options,
                               std::shared_ptr<spdlog::logger> log, MonitorChecks checks)
    : log_(std::move(log)),
      checks_(std::move(checks)),
      rejections_(log_),
      listener_(std::make_unique<Listener>(*this)) {
  dds::ParticipantOptions po = options;
  if (po.listener == nullptr) po.listener = &discovery_;
  participant_ = std::make_unique<dds::Participant>(po);
  truth_reader_ = participant_->CreateReader(dds::TopicKind::kTruth, dds::TruthRecorderReaderQos(),
                                             listener_.get());
  stats_reader_ = participant_->CreateReader(dds::TopicKind::kLinkStats, listener_.get());
  control_reader_ = participant_->CreateReader(dds::TopicKind::kRunControl, listener_.get());
  command_reader_ = participant_->CreateReader(dds::TopicKind::kLinkCommand, listener_.get());
  events_reader_ = participant_->CreateReader(dds::TopicKind::kLinkEvents, listener_.get());
  medium_reader_ = participant_->CreateReader(dds::TopicKind::kMediumStats, listener_.get());
}

bool MonitorReaders::AcceptTruth(const VehicleTruth& v) {
  const auto reject = [&](const char* why) {
    rejections_.Count(std::string("truth/") + why,
                      "id " + std::to_string(v.id) + " t " + std::to_string(v.t));
    return false;
  };
  if (checks_.ids.count(v.id) == 0) return reject("wrong_source");
  const bool finite = std::isfinite(v.t) && v.eta.allFinite() && v.nu.allFinite() &&
                      v.tau.allFinite() && v.p_desired.allFinite() && v.p_estimate.allFinite() &&
                      v.tau_delivered.allFinite() && std::isfinite(v.worst_tick_s) &&
                      std::isfinite(v.info_age_s);
  if (!finite) return reject("non_finite");
  if (v.t < -checks_.max_future_s) return reject("before_start");
  if (checks_.clock != nullptr && v.t > checks_.clock->Now() + checks_.max_future_s) {
    return reject("future");
  }
  // One vehicle's truth comes once per period: a sample less than half a period after the
  // previous one is a replay or a flood (this bounds what is recorded per vehicle).
  const auto last = last_truth_t_.find(v.id);
  if (last != last_truth_t_.end() && v.t < last->second + 0.5 * checks_.truth_period_s) {
    return reject("too_soon");
  }
  last_truth_t_[v.id] = v.t;
  return true;
}

bool MonitorReaders::AcceptStats(const LinkStatsSample& s) {
  const auto reject = [&](const char* why) {
    rejections_.Count(std::string("link_stats/") + why,
                      std::to_string(s.src) + "-" + std::to_string(s.dst));
    return false;
  };
  if (checks_.links.count({s.src, s.dst}) == 0) return reject("unknown_link");
  if (!std::isfinite(s.t) || !std::isfinite(s.delay_mean) || !std::isfinite(s.delay_max)) {
    return reject("non_finite");
  }
  if (checks_.clock != nullptr && s.t > checks_.clock->Now() + checks_.max_future_s) {
    return reject("future");
  }
  if (s.profile.size() > 256) return reject("field_too_long");
  if (!dds::IsText(s.profile)) return reject("not_text");
  // The emulator reports every link once per second and at each profile change: a budget of
  // four a second (plus 100) bounds what a flood can make the recording hold.
  std::uint64_t& n = stats_per_link_[{s.src, s.dst}];
  const double now = checks_.clock != nullptr ? std::max(0.0, checks_.clock->Now()) : 0.0;
  if (checks_.clock != nullptr && static_cast<double>(n) >= 100.0 + 4.0 * now) {
    return reject("over_budget");
  }
  ++n;
  return true;
}

bool MonitorReaders::AcceptMedium(const MediumStatsSample& s) {
  const auto reject = [&](const char* why) {
    rejections_.Count(std::string("medium_stats/") + why, "t " + std::to_string(s.t));
    return false;
  };
  const MediumRecord& r = s.medium;
  if (!std::isfinite(s.t) || !std::isfinite(r.airtime_s) || !std::isfinite(r.cycle_s)) {
    return reject("non_finite");
  }
  if (checks_.clock != nullptr && s.t > checks_.clock->Now() + checks_.max_future_s) {
    return reject("future");
  }
  for (const std::string* text : {&r.profile, &r.mac, &r.mode}) {
    if (text->size() > 256) return reject("field_too_long");
    if (!dds::IsText(*text)) return reject("not_text");
  }
  const auto known = [&](int id) { return checks_.ids.empty() || checks_.ids.count(id) > 0; };
  for (const MediumNodeRecord& n : r.nodes) {
    if (!known(n.id)) return reject("wrong_source");
    if (!std::isfinite(n.airtime_s)) return reject("non_finite");
  }
  for (const MediumPairRecord& p : r.pairs) {
    if (!known(p.src) || !known(p.dst) || p.src == p.dst) return reject("unknown_link");
  }
  return true;
}

std::optional<MediumStatsSample> MonitorReaders::TakeMedium() {
  std::lock_guard lock(mutex_);
  std::optional<MediumStatsSample> out = std::move(medium_);
  medium_.reset();
  return out;
}

bool MonitorReaders::Room(std::size_t buffered, const char* topic) {
  if (buffered < checks_.max_buffered) return true;
  rejections_.Count(std::string(topic) + "/overflow", "buffer full until the next drain");
  return false;
}

void MonitorReaders::DrainEvents(std::vector<LinkEvent>& events, std::uint64_t& lost_batches) {
  std::lock_guard lock(mutex_);
  events.insert(events.end(), events_.begin(), events_.end());
  events_.clear();
  lost_batches = lost_batches_;
}

MonitorReaders::~MonitorReaders() { participant_.reset(); }

void MonitorReaders::Drain(std::vector<VehicleTruth>& truth, std::vector<LinkStatsSample>& links) {
  std::lock_guard lock(mutex_);
  truth.insert(truth.end(), truth_.begin(), truth_.end());
  links.insert(links.end(), links_.begin(), links_.end());
  truth_.clear();
  links_.clear();
}

void MonitorReaders::Drain(std::vector<VehicleTruth>& truth, std::vector<LinkStatsSample>& links,
                           std::vector<LinkCommand>& commands) {
  Drain(truth, links);
  std::lock_guard lock(mutex_);
  commands.insert(commands.end(), commands_.begin(), commands_.end());
  commands_.clear();
}

}  // namespace auvsim
