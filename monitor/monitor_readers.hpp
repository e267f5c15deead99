// The formation_monitor's DDS side: readers of truth, link_stats, link_command, link_events and
// run_control that buffer what arrives for the node's loop (monitor/monitor_node.hpp, which
// records and computes metrics on its own thread). Builds every entity in its constructor (or
// throws auvsim::dds::MiddlewareError).
#pragma once

#include <spdlog/logger.h>

#include <atomic>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <utility>
#include <vector>

#include "common/base/messages.hpp"
#include "idl/bridge/participant.hpp"
#include "runtime/rejections.hpp"
#include "runtime/sim_clock.hpp"

namespace auvsim {

/// What the monitor accepts from the wire; everything else is rejected and counted.
struct MonitorChecks {
  std::set<int> ids;                    // the scenario's vehicles
  std::set<std::pair<int, int>> links;  // the scenario's directed links
  const SimClock* clock = nullptr;      // for "not in the future"; nullptr: no time check
  double max_future_s = 0.1;            // clock tolerance (sim s)
  double truth_period_s = 0.1;          // truth of one vehicle comes at most every half period
  std::size_t max_buffered = 100000;    // per kind, between two drains
};

class MonitorReaders {
 public:
  MonitorReaders(const dds::ParticipantOptions& options, std::shared_ptr<spdlog::logger> log,
                 MonitorChecks checks = {});
  ~MonitorReaders();
  MonitorReaders(const MonitorReaders&) = delete;
  MonitorReaders& operator=(const MonitorReaders&) = delete;

  /// Appends everything received since the previous call.
  void Drain(std::vector<VehicleTruth>& truth, std::vector<LinkStatsSample>& links);
  /// As above, with the link commands seen since the previous call.
  void Drain(std::vector<VehicleTruth>& truth, std::vector<LinkStatsSample>& links,
             std::vector<LinkCommand>& commands);
  /// The per-sample link events received since the previous call (the emulator's
  /// --event-log), and how many batches of them were lost on the way (gaps in batch_seq).
  void DrainEvents(std::vector<LinkEvent>& events, std::uint64_t& lost_batches);
  /// The newest medium_stats received since the previous call (shared medium only), if any.
  std::optional<MediumStatsSample> TakeMedium();
  /// A run_control stop request arrived.
  [[nodiscard]] bool stop_requested() const { return stop_requested_.load(); }
  /// What was turned away from the wire, per "topic/reason".
  [[nodiscard]] const dds::Rejections& rejections() const { return rejections_; }

 private:
  class Listener;
  /// Checks under mutex_; true if `v` may be recorded (else counted).
  bool AcceptTruth(const VehicleTruth& v);
  bool AcceptStats(const LinkStatsSample& s);
  bool AcceptMedium(const MediumStatsSample& s);
  /// Room for one more of a kind buffered until the next drain (else counted as overflow).
  bool Room(std::size_t buffered, const char* topic);

  std::shared_ptr<spdlog::logger> log_;
  MonitorChecks checks_;
  dds::Rejections rejections_;
  std::mutex mutex_;
  std::map<int, double> last_truth_t_;  // per vehicle
  std::map<std::pair<int, int>, std::uint64_t> stats_per_link_;
  std::vector<VehicleTruth> truth_;
  std::vector<LinkStatsSample> links_;
  std::vector<LinkCommand> commands_;
  std::vector<LinkEvent> events_;
  std::optional<MediumStatsSample> medium_;
  std::uint64_t last_batch_ = 0;
  std::uint64_t lost_batches_ = 0;
  std::atomic<bool> stop_requested_{false};
  std::unique_ptr<Listener> listener_;  // outlives the readers
  dds::DiscoveryCounter discovery_;     // outlives the participant: logs failed authentications
  std::unique_ptr<dds::Participant> participant_;  // deleted first
  eprosima::fastdds::dds::DataReader* truth_reader_ = nullptr;
  eprosima::fastdds::dds::DataReader* stats_reader_ = nullptr;
  eprosima::fastdds::dds::DataReader* control_reader_ = nullptr;
  eprosima::fastdds::dds::DataReader* command_reader_ = nullptr;
  eprosima::fastdds::dds::DataReader* events_reader_ = nullptr;
  eprosima::fastdds::dds::DataReader* medium_reader_ = nullptr;
};

}  // namespace auvsim
