// auv_agent: one AUV as one process. The pure VehicleAgent (plant + controller) stepped by a
// fixed-rate loop against absolute deadlines on the shared sim clock; DDS only at the edges:
// position_tx out at the communication rate (a vehicle that leads another, and on a shared
// medium every vehicle: its modem's frames take slots and collide as in-process), truth out at
// the monitor rate, position_rx in (this vehicle's partition only) for a follower; nothing
// else goes over DDS per tick. Agents never read truth.
#pragma once

#include <atomic>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/base/histogram.hpp"
#include "common/model/agent.hpp"
#include "common/model/leader_input.hpp"
#include "common/model/scenario.hpp"
#include "idl/bridge/participant.hpp"
#include "runtime/process_cli.hpp"
#include "runtime/sim_clock.hpp"

namespace auvsim {

/// The options every run process takes (runtime/process_cli.hpp; `cli.epoch` resolved: >= 0)
/// and the agent's own.
struct AgentOptions {
  ProcessCli cli;  // cli.stats_out: loop statistics (JSON) at exit; cli.security_dir: identity
                   // agent_<id>; cli.ready_file: touched once every writer and reader matched
  int id = 0;
  double duration_s = -1.0;  // < 0: the scenario's duration
  double discovery_timeout_s = 30.0;
};

/// Loop and link counters, published with truth and logged at 1 Hz.
struct AgentCounters {
  std::uint64_t ticks = 0;
  std::uint64_t overruns = 0;  // deadlines missed (ticks whose start was late by a period)
  double worst_tick_s = 0.0;   // longest tick (wall clock)
};

class AgentNode {
 public:
  /// Builds the agent and every DDS entity, or throws (ConfigError: exit 2,
  /// dds::MiddlewareError: exit 3).
  /// `stop` is the process's stop flag (set by the signal handler; the loop checks it).
  AgentNode(const AgentOptions& options, std::atomic<bool>& stop);
  ~AgentNode();

  /// Waits until the position and truth writers (and a follower's position_rx reader) have
  /// matched their peers, then creates the ready file. False on timeout or stop. Meanwhile it
  /// joins again when the launcher asks (RejoinRequestPath, runtime/startup.hpp).
  bool WaitForPeers();
  /// Waits for the epoch file, if one was given, at most cli.epoch_timeout_s (--epoch-timeout,
  /// as the emulator and the monitor). False on timeout or stop.
  bool WaitForEpoch();
  /// Runs the loop until the duration is reached or a stop is requested. Returns the exit
  /// status: 0 done, 1 the vehicle diverged.
  int Run();

 private:
  /// Makes the participant (participant id `participant_id`, < 0: Fast DDS picks) and its
  /// writers and readers.
  void Join(int participant_id);
  /// When the launcher asked (RejoinRequestPath): a new participant with the id it gave and new
  /// writers and readers, the old participant kept, not deleted. True if it joined again.
  bool RejoinIfAsked(double waited_s);
  void DrainDeliveries(double t_now);
  void PublishPosition(double t);
  void PublishTruth(double t);
  void LogStatus(double t) const;
  void WriteStats() const;
  /// The leader position the controller follows at sim time t: the input's estimate, or the
  /// vehicle's own virtual point before any sample.
  [[nodiscard]] Vec3 LeaderAt(double t) const;
  /// Publishes the position sample (a vehicle that leads another, or every vehicle on a shared
  /// medium) and truth due at sim time t.
  void PublishDue(double t);
  /// Advances the plant by one step from sim time t.
  void Step(double t);
  /// True (and logged, diverged_at_ set) when the state at sim time t has diverged.
  bool Diverged(double t);
  /// After tick k - 1: when the deadline of tick k + 1 has passed, integrates (and publishes)
  /// every tick up to now at once; returns the new k (at most `steps`).
  long CatchUp(long k, long steps);

  AgentOptions options_;
  Scenario scenario_;
  const VehicleSpec* spec_ = nullptr;
  std::unique_ptr<VehicleAgent> agent_;
  AgentVector x_;
  LeaderInput input_;
  SimClock clock_;
  std::atomic<bool>& stop_;
  AgentCounters counters_;
  TickHistogram wake_late_;      // wake-up lateness after each deadline (s, wall)
  TickHistogram tick_duration_;  // compute time of each tick (s, wall)
  std::uint32_t seq_ = 0;
  double next_position_t_ = 0.0;
  double next_truth_t_ = 0.0;
  std::uint64_t truth_published_ = 0;  // truth samples the writer accepted (stats: truth_published)
  std::optional<double> diverged_at_;  // sim time the vehicle diverged (it stops then)

  // A participant replaced by a rejoin stays until the agent ends: deleting it would remove
  // its shared-memory segment while a hub may still have its messages queued, and Fast DDS
  // 2.9.1's listener then blocks that hub's port (docs/design.md "DDS-Security").
  // Before their participants, which they listen to.
  std::vector<std::unique_ptr<dds::DiscoveryCounter>> retired_discovery_;
  std::vector<std::unique_ptr<dds::Participant>> retired_;
  int rejoins_ = 0;
  // Before the participant, which it listens to: the participants it discovered (stats).
  std::unique_ptr<dds::DiscoveryCounter> discovery_ = std::make_unique<dds::DiscoveryCounter>();
  std::unique_ptr<dds::Participant> participant_;
  eprosima::fastdds::dds::DataWriter* position_writer_ = nullptr;
  eprosima::fastdds::dds::DataWriter* truth_writer_ = nullptr;
  eprosima::fastdds::dds::DataReader* rx_reader_ = nullptr;
};

}  // namespace auvsim
