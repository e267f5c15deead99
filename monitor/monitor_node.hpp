// The formation_monitor process's node: records the run durably and shows the formation error
// live. It owns what the run writes (the recording, the live view) and the DDS readers
// (MonitorReaders), and runs the loop that drains the readers into the recording on its own
// thread: it commits at least every second, prints a status line every second, records
// link_command, link_profile and other events (common/base/run_record.hpp RunEvent), and at the end
// closes the recording and writes the run directory from it (WriteRunDirectory).
#pragma once

#include <spdlog/logger.h>

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "common/base/messages.hpp"
#include "common/base/run_record.hpp"
#include "common/channel/link_schedule.hpp"
#include "common/model/scenario.hpp"
#include "monitor/monitor_readers.hpp"
#include "recording/formation_status.hpp"
#include "recording/recording.hpp"
#include "runtime/process_cli.hpp"
#include "runtime/sim_clock.hpp"
#include "view/live.hpp"

namespace auvsim {

/// The options every run process takes (runtime/process_cli.hpp) and the monitor's own.
struct MonitorOptions {
  ProcessCli cli;          // cli.epoch < 0: now
  double duration = -1.0;  // sim s; < 0: the scenario's duration, 0: never
  double linger_s = 0.0;   // after the duration, wall s to wait for the stop at the most
  std::string out_dir;     // the run directory; empty: DefaultRunDirectory(scenario)
  int view_port = -1;      // < 0: no live view
  std::string view_address = "127.0.0.1";
};

/// The monitor cannot start for its input: the scenario, the live view (address, port, page)
/// or the recording's directory (exit 2). The message says what failed.
class MonitorSetupError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class MonitorNode {
 public:
  /// Loads the scenario, starts the live view (with a view port), creates the recording and
  /// every DDS entity, then creates the ready file. Throws MonitorSetupError (exit 2) or
  /// dds::MiddlewareError (exit 3; recorded as a monitor_error event first).
  /// `stop` is the process's stop flag (set by the signal handler; the loop checks it).
  MonitorNode(MonitorOptions options, std::atomic<bool>& stop, std::shared_ptr<spdlog::logger> log);
  ~MonitorNode();
  MonitorNode(const MonitorNode&) = delete;
  MonitorNode& operator=(const MonitorNode&) = delete;

  /// Waits for the epoch file, if one was given, and re-epochs the clock and the recording.
  /// False on timeout or stop: nothing was recorded, and no run directory is written.
  bool WaitForEpoch();
  /// Records until the duration, a run_control stop request or a signal, closes the recording
  /// and writes the run directory. Returns the exit status: 0, 1 the run directory was not
  /// written, 3 a middleware error while recording.
  int Run();

 private:
  /// Starts the live view and writes where it listens to DIR/view.json.
  void StartView();
  /// Creates the recording and writes the run's meta data.
  void OpenRecording();
  /// The DDS readers, with what they accept from the wire; then the ready file.
  void CreateReaders();
  /// The loop: returns why the recording ended ("duration", "run_control", "signal"). After
  /// the duration it lingers (at most linger_s wall seconds) so the emulator's final counters
  /// still arrive.
  std::string RecordUntilEnd();
  /// The last drain (what is still in the readers' queues) and the session's counters.
  std::string Ended(const std::string& end_reason);
  void CloseRecording(const std::string& end_reason);
  /// Writes the run directory from the closed recording; false (logged) on failure.
  bool WriteRun() const;
  /// Records an event (and shows it in the view).
  void Event(const RunEvent& e);
  void Drain();
  /// One truth_gap event per vehicle whose recording misses samples, at its first gap.
  void RecordTruthGaps();
  void RecordEventLog();
  void RecordCommand(const LinkCommand& c);
  /// Records the report; a change of the link's reported profile is a link_profile event.
  void RecordLinkStats(const LinkStatsSample& l);

  MonitorOptions options_;
  std::atomic<bool>& stop_;
  std::shared_ptr<spdlog::logger> log_;
  Scenario scenario_;
  SimClock clock_{0.0, 1.0};  // set once the epoch is known; re-epoched by WaitForEpoch
  // Destroyed in reverse: the readers (the participant) first, then the view, the recording.
  std::unique_ptr<RecordingWriter> rec_;
  std::unique_ptr<view::LiveView> view_;  // nullptr: no live view
  std::unique_ptr<MonitorReaders> readers_;

  // What the loop tracks between drains.
  FormationTracker tracker_;
  const std::vector<LinkKey> scenario_links_;
  const std::vector<std::filesystem::path> profile_dirs_;
  std::vector<VehicleTruth> truth_;
  std::vector<LinkStatsSample> links_;
  std::vector<LinkCommand> commands_;
  std::vector<LinkEvent> link_events_;
  std::uint64_t lost_event_batches_ = 0, lost_reported_ = 0, events_recorded_ = 0;
  std::map<std::pair<int, int>, std::string> link_profile_;  // last reported, per link
};

}  // namespace auvsim
