// The launcher of `auvsim run` (RunDistributed), in its phases: validate and prepare
// everything before starting anything, spawn the processes (on their hosts, with --hosts),
// wait until every one is ready, write the shared epoch and supervise, stop them in order,
// and add how each ended to summary.json.
#pragma once

#include <cstddef>
#include <ctime>
#include <map>
#include <string>
#include <vector>

#include "common/model/scenario.hpp"
#include "launcher/process_group.hpp"
#include "launcher/run_hosts.hpp"
#include "launcher/run_options.hpp"
#include "runtime/process_cli.hpp"

namespace auvsim::cli {

class RunLauncher {
 public:
  explicit RunLauncher(const RunOptions& options) : o_(options) {}
  ~RunLauncher();
  RunLauncher(const RunLauncher&) = delete;
  RunLauncher& operator=(const RunLauncher&) = delete;

  /// The whole run; the exit status of `auvsim run`.
  int Run();

 private:
  // 1. Validate and prepare. Each returns kExitOk or the status to exit with, having said why.
  int LoadRunScenario();
  int PrepareDirectory();
  int CheckRefusals();
  int LoadRunHosts();
  int TakeDomainAndSecurity();
  void WriteRunInfo() const;
  // 2. Spawn everything (throws std::runtime_error when a process cannot be started).
  void SpawnAll();
  /// false: the start failed meanwhile (its timeout, a signal, a death): spawn no more.
  bool AwaitWave();
  static constexpr std::size_t kWaveFromVehicles = 100;       // larger runs start in waves
  static constexpr std::size_t kWave = 25;                    // agents per wave
  static constexpr std::size_t kSecureWaveFromVehicles = 16;  // secure: waves from here
  static constexpr std::size_t kSecureWave = 12;              // agents per secure wave
  static constexpr int kMaxStartRestarts = 2;  // restarts of one process while starting
  static constexpr double kSlowStartS = 60.0;  // a secure start this long is warned of
  /// A secure start of more agents than this is large: while it starts, the hubs are busy
  /// for minutes, and killing an agent whose messages a hub still holds blocks the hub's port
  /// (docs/design.md "DDS-Security"). So it unsticks no process while its waves start, and
  /// afterwards only the last few (StuckFew), kLargeStuckS after the others' last progress,
  /// when the hubs have nothing else left to do: kLargeStuckFew restarted across hosts
  /// (restarting five at once poisoned both hubs), RejoinIds joining again on one host.
  static constexpr std::size_t kLargeSecureStartVehicles = 100;
  static constexpr std::size_t kLargeStuckFew = 2;
  static constexpr std::size_t kLargeStuckRejoins = 8;  // the same, joining again (RejoinStuck)
  static constexpr double kLargeStuckS = 30.0;
  [[nodiscard]] bool LargeSecureStart() const;
  /// Participant ids kept free after the run's processes, for agents that join again
  /// (RejoinStuck): the hubs announce themselves to them too. Twice kLargeStuckRejoins: each
  /// of the last few may join again twice.
  [[nodiscard]] int RejoinIds() const;
  /// The first of them: the id after the run's processes' (emulator 0, monitor 1, agents
  /// 2..N+1).
  [[nodiscard]] int FirstRejoinId() const;
  struct ReadyFile;
  /// Secure, shared memory, one host (AnnouncesToChosenIds, known before security is made): a
  /// stuck agent joins again with a new participant instead of being restarted.
  [[nodiscard]] bool RejoinsInPlace() const;
  /// A test hook (tests/integration/run_security_test.cpp, RunRejoinTest): the vehicle id in the
  /// environment variable AUVSIM_TEST_HIDDEN_AGENT starts with a participant id no hub announces
  /// itself to (HiddenParticipantId) and announces itself to the monitor only, so the link emulator
  /// never hears of it: the state a handshake that never completes leaves (matched the monitor,
  /// never the emulator). -1: none (or not a RejoinsInPlace run).
  [[nodiscard]] int HiddenAgent() const;
  /// A secure one-host start (RejoinsInPlace) of more destinations than this puts the link
  /// emulator's position_rx writers on participants of kRxGroupSize destinations each
  /// (RxGroup, runtime/process_cli.hpp), which only their agents discover.
  static constexpr std::size_t kRxGroupFromDestinations = 50;
  static constexpr std::size_t kRxGroupSize = 25;
  /// The link emulator's RxGroups: participant ids from HiddenParticipantId() + 1 on, each
  /// announced to its agents' participant ids (vehicle k of the scenario: 2 + k) and to the
  /// RejoinIds. None for smaller or other starts.
  [[nodiscard]] std::vector<RxGroup> RxGroups() const;
  [[nodiscard]] int HiddenParticipantId() const;
  void StartDiscoveryServer();
  /// Spawns `spec` on the host that runs `process` (its command prefix first); `ready` is
  /// the name of its ready file.
  void SpawnOnHost(const std::string& process, ChildSpec spec, const std::string& ready);
  [[nodiscard]] std::vector<std::string> CommonArgs(const std::string& exe) const;
  [[nodiscard]] const RunHost* HostOf(const std::string& process) const;
  /// Secure, shared memory, one host: discovery goes to chosen participant ids only
  /// (ParticipantOptions::announce_ids): each agent announces itself to the link emulator
  /// and the monitor (kInfrastructureIds), they to every process of the run.
  [[nodiscard]] bool AnnouncesToChosenIds() const;
  // 3. Until every process is ready, one dies, the start-up timeout or a signal.
  bool WaitReady();
  /// A secure start whose last few processes stay not ready while the others are: restarts
  /// them, each at most kMaxStartRestarts times (Fast DDS 2.9.1's handshake race,
  /// docs/design.md "DDS-Security").
  void RestartStuck(const std::vector<const ReadyFile*>& not_ready);
  /// As RestartStuck, but an agent is not killed: it is asked to join again with a new
  /// participant (one of the RejoinIds ids, its old participant kept: RejoinRequestPath),
  /// each at most kMaxStartRestarts times; a process that is not an agent is restarted.
  void RejoinStuck(const std::vector<const ReadyFile*>& not_ready);
  /// RejoinStuck where agents join again in place, else RestartStuck.
  void UnstickStuck(const std::vector<const ReadyFile*>& not_ready);
  /// How many of the last not-ready processes a stuck start may unstick at once.
  [[nodiscard]] std::size_t StuckFew() const;
  /// A process that ended during start-up: restarted once when it crashed (a Fast DDS
  /// assertion or signal, not bad input), saying which and why (its log's last words); false
  /// when it is not (then the start fails).
  bool RetryCrashedStart(std::size_t child);
  /// RetryCrashedStart for every process that ended; false when one of them was not restarted.
  bool RetryEveryCrashedStart();
  void StartupFailed();
  [[nodiscard]] std::string NotReady() const;
  [[nodiscard]] std::vector<const ReadyFile*> NotReadyFiles() const;  // in the order spawned
  [[nodiscard]] bool IsReady(const ReadyFile& r) const;
  // 4. The run itself, from the epoch until the agents finish or a stop.
  void Supervise(double epoch);
  void SampleResources(double epoch);
  /// Reports the children that ended now; true when the run must stop (--on-death stop).
  bool HandleExits(double epoch);
  // 5. Agents, emulator, monitor, then the discovery server and whatever is left.
  void OrderlyStop();
  void StopEverything();
  // 6. summary.json and what is printed at the end.
  void WriteSummary();
  void PrintOutcome();

  const RunOptions& o_;
  Scenario sc_;
  double duration_ = 0.0;
  std::string bin_, dir_, scenario_file_, security_dir_, epoch_file_, ready_dir_;
  int domain_ = -1;
  double startup_timeout_s_ = 30.0;  // --startup-timeout, or the default for the run's size
  int span_ = 1;                     // consecutive domains whose port blocks the run uses
  std::time_t launch_unix_ = 0;      // when the launcher began (what /dev/shm files are new)
  int lock_fd_ = -1;
  std::vector<RunHost> hosts_;                  // empty: everything on this machine
  std::vector<std::string> server_args_;        // --discovery-server ADDRESS, if any
  std::map<std::string, int> participant_ids_;  // host ("": this one) -> the next free id
  std::vector<RxGroup> rx_groups_;  // the link emulator's (RxGroups), set with the domain
  ProcessGroup group_;
  /// A process that says it is ready with a file in ready_dir_.
  struct ReadyFile {
    std::string name;          // of the file, in ready_dir_
    std::string host;          // where it runs (with --hosts; empty: this machine)
    std::size_t child = 0;     // its index in group_
    int rejoins = 0;           // times it was asked to join again (RejoinStuck)
    double rejoined_at = 0.0;  // when it was last asked
  };
  std::vector<ReadyFile> ready_;               // in the order spawned
  std::vector<std::string> startup_restarts_;  // ready file names restarted by RestartStuck
  std::vector<std::string> startup_rejoins_;   // ready file names asked to join again
  std::vector<std::string> crash_restarts_;    // processes restarted after a start-up crash
  std::vector<std::string> reasons_;           // why the run failed
  int rc_ = 0;
  double t_launch_ = 0.0, t_ready_ = 0.0, miss_rate_ = 0.0;
};

}  // namespace auvsim::cli
