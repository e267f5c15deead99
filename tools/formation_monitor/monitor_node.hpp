// The formation_monitor's DDS side: readers of truth, link_stats, link_command, link_events and
// run_control that buffer what arrives for the main loop (which records and computes metrics on its
// own thread). Builds every entity in its constructor (or throws auvsim::dds::MiddlewareError).
#pragma once

#include <spdlog/logger.h>

#include <atomic>
#include <memory>
#include <mutex>
#include <vector>

#include "idl/bridge/participant.hpp"
#include "idl/bridge/samples.hpp"

namespace auvsim {

class MonitorNode {
 public:
  MonitorNode(const dds::ParticipantOptions& options, std::shared_ptr<spdlog::logger> log);
  ~MonitorNode();
  MonitorNode(const MonitorNode&) = delete;
  MonitorNode& operator=(const MonitorNode&) = delete;

  /// Appends everything received since the previous call.
  void Drain(std::vector<VehicleTruth>& truth, std::vector<LinkStatsSample>& links);
  /// As above, with the link commands seen since the previous call.
  void Drain(std::vector<VehicleTruth>& truth, std::vector<LinkStatsSample>& links,
             std::vector<LinkCommand>& commands);
  /// The per-sample link events received since the previous call (the emulator's
  /// --event-log), and how many batches of them were lost on the way (gaps in batch_seq).
  void DrainEvents(std::vector<LinkEvent>& events, std::uint64_t& lost_batches);
  /// A run_control stop request arrived.
  [[nodiscard]] bool stop_requested() const { return stop_requested_.load(); }

 private:
  class Listener;

  std::shared_ptr<spdlog::logger> log_;
  std::mutex mutex_;
  std::vector<VehicleTruth> truth_;
  std::vector<LinkStatsSample> links_;
  std::vector<LinkCommand> commands_;
  std::vector<LinkEvent> events_;
  std::uint64_t last_batch_ = 0;
  std::uint64_t lost_batches_ = 0;
  std::atomic<bool> stop_requested_{false};
  std::unique_ptr<Listener> listener_;             // outlives the readers
  std::unique_ptr<dds::Participant> participant_;  // deleted first
  eprosima::fastdds::dds::DataReader* truth_reader_ = nullptr;
  eprosima::fastdds::dds::DataReader* stats_reader_ = nullptr;
  eprosima::fastdds::dds::DataReader* control_reader_ = nullptr;
  eprosima::fastdds::dds::DataReader* command_reader_ = nullptr;
  eprosima::fastdds::dds::DataReader* events_reader_ = nullptr;
};

}  // namespace auvsim
