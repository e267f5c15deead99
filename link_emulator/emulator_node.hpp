// The link_emulator process's node: the only path between agents. Subscribes position_tx
// (all sources) and truth (geometry: the true range drives propagation delay and range loss),
// republishes position_rx per destination (one writer in each destination's partition, on the
// node's participant or on the participant of the destination's RxGroup) on time
// through the Relay and the DeliveryThread, and publishes link_stats at 1 Hz sim (and at once when
// a link changes profile), and on a shared medium its per-node and per-pair counters
// (medium_stats) with every link_stats report. The link profiles follow the scenario's
// link_schedule and the link_command topic. On a profile with a `medium:` block every vehicle's
// samples go through one shared medium (MediumChannel). Builds every DDS entity in its constructor
// (or throws auvsim::dds::MiddlewareError) and tears them down in one place: the Participant
// member, destroyed first (members go in reverse order).
#pragma once

#include <spdlog/logger.h>

#include <atomic>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "common/channel/link_profile.hpp"
#include "common/model/leader_input.hpp"
#include "common/model/scenario.hpp"
#include "idl/bridge/participant.hpp"
#include "link_emulator/delivery_thread.hpp"
#include "link_emulator/relay.hpp"
#include "runtime/process_cli.hpp"
#include "runtime/rejections.hpp"
#include "runtime/sim_clock.hpp"

namespace auvsim {

struct EmulatorOptions {
  dds::ParticipantOptions participant;
  double stats_period_s = 1.0;  // sim s between link_stats reports
  // The scenario's profile, which every link runs unless its link_schedule or a link_command
  // says otherwise (and returns to when an override ends or is cleared).
  channel::LinkProfile base_profile = channel::IdealProfile();
  std::vector<std::filesystem::path> profile_dirs;  // where link_command profile names are
  bool event_log = false;  // publish every sample's fate on link_events (for the recording)
  // Destinations whose position_rx writers go on a participant of their own (RxGroup); the
  // others' stay on the emulator's participant.
  std::vector<RxGroup> rx_groups;
};

class EmulatorNode {
 public:
  /// The channel is the scenario's on options.base_profile (MakeChannel: pipes, or the shared
  /// medium for a profile with a `medium:` block).
  EmulatorNode(const EmulatorOptions& options, const Scenario& scenario, const SimClock& clock,
               std::shared_ptr<spdlog::logger> log);
  ~EmulatorNode();
  EmulatorNode(const EmulatorNode&) = delete;
  EmulatorNode& operator=(const EmulatorNode&) = delete;

  /// Runs until `stop` (or a run_control stop request); publishes link_stats every period.
  void Run(const std::atomic<bool>& stop);

  /// With the event log on: waits up to `timeout_s` (wall) for a link_events reader (the
  /// monitor) to match, so that no event is published before anyone listens. True if one did.
  bool WaitForEventLogReader(double timeout_s, const std::atomic<bool>& stop) const;

  /// What was turned away from the wire, per "topic/reason".
  [[nodiscard]] const dds::Rejections& rejections() const { return rejections_; }

 private:
  class Listener;
  void PublishStats(double t);
  void PublishEvents();
  /// Applies a link_command (common/channel/link_schedule.hpp semantics) as dds::PlanLinkCommand
  /// reads it, the reading the monitor records; returns why it was refused, or an empty string.
  std::string ApplyCommand(const LinkCommand& c);
  /// Applies the schedule up to t, logs every change; true if there was one.
  bool ApplySchedule(double t);
  /// Validates a position_tx sample before it is relayed (common/model/leader_input.hpp); false
  /// (counted) when it or its true position is invalid. Stale samples are relayed (the relay
  /// counts them).
  bool ValidatePosition(const PositionSample& s, const Vec3& p_true, double t_now);
  void OnPositionTx();
  /// A position_tx writer matched (true) or was lost (false).
  void OnPositionWriter(const eprosima::fastdds::dds::InstanceHandle_t& writer, bool matched);
  void OnTruth();
  void OnLinkCommand();
  void OnRunControl();

  EmulatorOptions options_;
  const SimClock& clock_;
  std::shared_ptr<spdlog::logger> log_;
  Relay relay_;
  dds::Rejections rejections_;
  std::mutex validate_mutex_;
  std::map<int, PositionValidator> validators_;        // position_tx, per vehicle of the scenario
  std::map<int, PositionValidator> true_validators_;   // position_tx's true positions
  std::map<int, PositionValidator> truth_validators_;  // truth (one reader thread)
  std::atomic<bool> stop_requested_{false};
  std::atomic<std::uint64_t> write_failures_{0};
  std::atomic<std::uint64_t> commands_applied_{0};
  std::atomic<std::uint64_t> commands_refused_{0};
  std::unique_ptr<Listener> listener_;  // outlives the participant's entities
  std::unique_ptr<DeliveryThread> delivery_;
  dds::DiscoveryCounter discovery_;  // outlives the participant: logs failed authentications
  std::unique_ptr<dds::Participant> participant_;                   // destroyed after the groups'
  std::vector<std::unique_ptr<dds::Participant>> rx_participants_;  // options_.rx_groups'
  eprosima::fastdds::dds::DataReader* tx_reader_ = nullptr;
  eprosima::fastdds::dds::DataReader* truth_reader_ = nullptr;
  eprosima::fastdds::dds::DataReader* command_reader_ = nullptr;
  eprosima::fastdds::dds::DataReader* control_reader_ = nullptr;
  std::map<int, eprosima::fastdds::dds::DataWriter*> rx_writers_;  // position_rx, per dst
  eprosima::fastdds::dds::DataWriter* stats_writer_ = nullptr;
  eprosima::fastdds::dds::DataWriter* events_writer_ = nullptr;  // only with event_log
  eprosima::fastdds::dds::DataWriter* medium_writer_ = nullptr;  // only on a shared medium
  std::uint64_t event_batches_ = 0;
  std::uint64_t events_published_ = 0;
};

}  // namespace auvsim
