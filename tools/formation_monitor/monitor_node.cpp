#include "tools/formation_monitor/monitor_node.hpp"

#include <algorithm>
#include <utility>

#include "auvsim_msgs.h"
#include "idl/bridge/convert.hpp"
#include "idl/bridge/qos.hpp"

namespace auvsim {

namespace fdds = eprosima::fastdds::dds;

class MonitorNode::Listener final : public fdds::DataReaderListener {
 public:
  explicit Listener(MonitorNode& node) : node_(node) {}
  void on_data_available(fdds::DataReader* reader) override {
    if (reader == node_.truth_reader_) {
      msgs::VehicleTruth m;
      std::vector<VehicleTruth> got;
      while (dds::TakeNext(reader, m)) got.push_back(dds::FromMsg(m));
      std::lock_guard lock(node_.mutex_);
      node_.truth_.insert(node_.truth_.end(), got.begin(), got.end());
    } else if (reader == node_.stats_reader_) {
      msgs::LinkStats m;
      std::vector<LinkStatsSample> got;
      while (dds::TakeNext(reader, m)) got.push_back(dds::FromMsg(m));
      std::lock_guard lock(node_.mutex_);
      node_.links_.insert(node_.links_.end(), got.begin(), got.end());
    } else if (reader == node_.command_reader_) {
      msgs::LinkCommand m;
      std::vector<LinkCommand> got;
      while (dds::TakeNext(reader, m)) got.push_back(dds::FromMsg(m));
      std::lock_guard lock(node_.mutex_);
      node_.commands_.insert(node_.commands_.end(), got.begin(), got.end());
    } else if (reader == node_.events_reader_) {
      msgs::LinkEventBatch m;
      std::lock_guard lock(node_.mutex_);
      while (dds::TakeNext(reader, m)) {
        if (m.batch_seq() > node_.last_batch_ + 1) {
          node_.lost_batches_ += m.batch_seq() - node_.last_batch_ - 1;
        }
        node_.last_batch_ = std::max(node_.last_batch_, m.batch_seq());
        for (const auto& e : m.events()) node_.events_.push_back(dds::FromMsg(e));
      }
    } else if (reader == node_.control_reader_) {
      msgs::RunControl m;
      while (dds::TakeNext(reader, m)) {
        if (m.stop()) {
          node_.log_->info("run_control #{}: stop requested ({})", m.cmd_seq(), m.reason());
          node_.stop_requested_.store(true);
        }
      }
    }
  }

 private:
  MonitorNode& node_;
};

MonitorNode::MonitorNode(const dds::ParticipantOptions& options,
                         std::shared_ptr<spdlog::logger> log)
    : log_(std::move(log)), listener_(std::make_unique<Listener>(*this)) {
  participant_ = std::make_unique<dds::Participant>(options);
  truth_reader_ = participant_->CreateReader(dds::TopicKind::kTruth, dds::TruthRecorderReaderQos(),
                                             listener_.get());
  stats_reader_ = participant_->CreateReader(dds::TopicKind::kLinkStats, listener_.get());
  control_reader_ = participant_->CreateReader(dds::TopicKind::kRunControl, listener_.get());
  command_reader_ = participant_->CreateReader(dds::TopicKind::kLinkCommand, listener_.get());
  events_reader_ = participant_->CreateReader(dds::TopicKind::kLinkEvents, listener_.get());
}

void MonitorNode::DrainEvents(std::vector<LinkEvent>& events, std::uint64_t& lost_batches) {
  std::lock_guard lock(mutex_);
  events.insert(events.end(), events_.begin(), events_.end());
  events_.clear();
  lost_batches = lost_batches_;
}

MonitorNode::~MonitorNode() { participant_.reset(); }

void MonitorNode::Drain(std::vector<VehicleTruth>& truth, std::vector<LinkStatsSample>& links) {
  std::lock_guard lock(mutex_);
  truth.insert(truth.end(), truth_.begin(), truth_.end());
  links.insert(links.end(), links_.begin(), links_.end());
  truth_.clear();
  links_.clear();
}

void MonitorNode::Drain(std::vector<VehicleTruth>& truth, std::vector<LinkStatsSample>& links,
                        std::vector<LinkCommand>& commands) {
  Drain(truth, links);
  std::lock_guard lock(mutex_);
  commands.insert(commands.end(), commands_.begin(), commands_.end());
  commands_.clear();
}

}  // namespace auvsim
