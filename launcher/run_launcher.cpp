// `auvsim run SCENARIO`: the distributed run. One auv_agent process per vehicle, the
// link_emulator between them and the formation_monitor recording, on a private DDS domain;
// the launcher validates first, starts everything (with --hosts, each process through the
// command of the host that runs it), waits for discovery, sets the shared epoch, supervises,
// and stops everything cleanly.
#include "launcher/run_launcher.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "common/channel/channel_link.hpp"
#include "common/config/config.hpp"
#include "common/experiments/run_output.hpp"
#include "launcher/programs.hpp"
#include "launcher/run_capacity.hpp"
#include "launcher/run_security.hpp"
#include "launcher/run_summary.hpp"
#include "launcher/run_truth.hpp"
#include "runtime/security.hpp"
#include "runtime/startup.hpp"

namespace auvsim::cli {

namespace fs = std::filesystem;

namespace {

std::atomic<int> g_signal{0};
void OnSignal(int sig) { g_signal.store(sig); }

double UnixNow() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

bool WriteAtomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp);
    f << text;
    if (!f) return false;
  }
  return std::rename(tmp.c_str(), path.c_str()) == 0;
}

/// The executable `name` on $PATH, or empty.
std::string FindOnPath(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path != nullptr ? path : "/usr/bin:/bin");
  for (std::string d; std::getline(dirs, d, ':');) {
    const std::string exe = (d.empty() ? "." : d) + "/" + name;
    if (access(exe.c_str(), X_OK) == 0) return exe;
  }
  return {};
}

std::vector<int> VehicleIds(const Scenario& sc) {
  std::vector<int> ids;
  for (const VehicleSpec& v : sc.vehicles) ids.push_back(v.id);
  return ids;
}

bool IsAgent(const Child& c) { return c.spec.name.rfind("auv_agent", 0) == 0; }
bool Any(const Child& /*c*/) { return true; }

}  // namespace

RunLauncher::~RunLauncher() { ReleaseDomain(lock_fd_); }

int RunLauncher::Run() {
  for (int (RunLauncher::*step)() :
       {&RunLauncher::LoadRunScenario, &RunLauncher::PrepareDirectory, &RunLauncher::CheckRefusals,
        &RunLauncher::LoadRunHosts, &RunLauncher::TakeDomainAndSecurity}) {
    if (const int rc = (this->*step)(); rc != kExitOk) return rc;
  }
  WriteRunInfo();
  t_launch_ = MonotonicNow();
  launch_unix_ = std::time(nullptr);
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  // What a secure start costs: two handshakes per agent (docs/design.md "DDS-Security"), in
  // waves on a large run, and the time it may take.
  if (AnnouncesToChosenIds()) {
    const std::size_t n = sc_.vehicles.size();
    std::printf(
        "note: DDS-Security on: %zu handshake(s), each agent with the link emulator and "
        "the monitor%s; start-up timeout %.0f s\n",
        2 * n + 1,
        n > kSecureWaveFromVehicles
            ? fmt::format(", agents started {} at a time", kSecureWave).c_str()
            : "",
        startup_timeout_s_);
  }
  try {
    SpawnAll();
  } catch (const std::exception& e) {
    std::cerr << "auvsim run: " << e.what() << '\n';
    return kExitMiddleware;
  }
  std::printf("run %s: domain %d%s, %zu processes%s, time scale %g, logs in %s/logs\n",
              sc_.name.c_str(), domain_,
              security_dir_.empty() ? " (INSECURE)" : ", DDS-Security on", group_.children().size(),
              hosts_.empty() ? "" : fmt::format(" on {} hosts", hosts_.size()).c_str(),
              o_.time_scale, dir_.c_str());
  std::fflush(stdout);
  if (WaitReady()) {
    // The shared epoch, a little in the future so everyone starts stepping together.
    group_.NoteShmSegments();
    const double epoch = UnixNow() + 0.5;
    WriteAtomically(epoch_file_, fmt::format("{:.6f}\n", epoch));
    std::printf("all %zu processes ready after %.2f s; t = 0 at epoch %.3f\n",
                group_.children().size(), t_ready_, epoch);
    std::fflush(stdout);
    Supervise(epoch);
    OrderlyStop();
  } else {
    StartupFailed();
  }
  StopEverything();
  WriteSummary();
  if (o_.plot && fs::exists(dir_ + "/trajectory.csv")) MakePlots(dir_, o_.quiet);
  PrintOutcome();
  return rc_;
}

// ---------------------------------------------------------------------------------------------
// 1. Validate everything before starting anything.

int RunLauncher::LoadRunScenario() {
  try {
    sc_ = o_.preloaded != nullptr ? *o_.preloaded : LoadScenario(o_.scenario);
  } catch (const ConfigError& e) {
    std::cerr << e.what() << '\n';
    return kExitBadInput;
  }
  if (!o_.link_profile.empty()) sc_.communication.link_profile = o_.link_profile;
  // Distributed runs always exchange sampled positions.
  sc_.communication.mode = CommunicationSpec::Mode::kSampled;
  duration_ = o_.duration > 0.0 ? o_.duration : sc_.duration_s;
  sc_.duration_s = duration_;
  if (sc_.metrics.transient_s >= duration_) {
    const double t = 0.3 * duration_;
    std::printf("note: metrics.transient_s %.1f s does not fit a %.1f s run: using %.1f s\n",
                sc_.metrics.transient_s, duration_, t);
    sc_.metrics.transient_s = t;
  }
  if (const std::string w = CapacityWarning(sc_, o_.time_scale, std::thread::hardware_concurrency(),
                                            OnSharedMedium(sc_));
      !w.empty()) {
    std::printf("%s\n", w.c_str());
  }
  bin_ = ExecutableDir();
  for (const char* exe : {"auv_agent", "link_emulator", "formation_monitor"}) {
    if (access((bin_ + "/" + exe).c_str(), X_OK) != 0) {
      std::cerr << "auvsim run: " << bin_ << "/" << exe << " is missing: build it first\n";
      return kExitBadInput;
    }
  }
  return kExitOk;
}

int RunLauncher::PrepareDirectory() {
  dir_ = o_.out.empty() ? DefaultRunDirectory(sc_) : o_.out;
  std::error_code ec;
  fs::create_directories(dir_ + "/logs", ec);
  if (ec) {
    std::cerr << "auvsim run: cannot create " << dir_ << ": " << ec.message() << '\n';
    return kExitBadInput;
  }
  // The processes read the resolved scenario, so every one runs exactly the same thing.
  scenario_file_ = fs::absolute(dir_ + "/scenario.yaml").string();
  const std::string dumped = DumpScenario(sc_);
  try {  // what the processes will load must load: check it before starting any of them
    ParseScenario(dumped, scenario_file_, dir_);
  } catch (const ConfigError& e) {
    std::cerr << e.what() << '\n';
    return kExitBadInput;
  }
  if (!WriteAtomically(scenario_file_, dumped)) {
    std::cerr << "auvsim run: cannot write " << scenario_file_ << '\n';
    return kExitBadInput;
  }
  return kExitOk;
}

int RunLauncher::CheckRefusals() {
  if (!o_.insecure && o_.discovery == "server") {
    std::cerr << "auvsim run: --discovery server needs --insecure: Fast DDS 2.9.1's discovery "
                 "server does not work with DDS-Security (it came with Fast DDS 2.10)\n";
    return kExitBadInput;
  }
  if (!o_.hosts_file.empty() && o_.transport != "udp") {
    std::cerr << "auvsim run: --hosts needs --transport udp (the hosts reach each other over "
                 "the network; --transport "
              << o_.transport << " stays on one machine)\n";
    return kExitBadInput;
  }
  return kExitOk;
}

int RunLauncher::LoadRunHosts() {
  if (o_.hosts_file.empty()) return kExitOk;
  try {
    hosts_ = LoadHosts(o_.hosts_file, VehicleIds(sc_));
  } catch (const ConfigError& e) {
    std::cerr << e.what() << '\n';
    return kExitBadInput;
  }
  return kExitOk;
}

int RunLauncher::TakeDomainAndSecurity() {
  // Every process of a host has its own participant id (SpawnOnHost): the emulator, the
  // monitor and the agents, at most all on one host.
  span_ = DomainSpan(sc_.vehicles.size() + 2);
  startup_timeout_s_ = o_.startup_timeout_s > 0.0
                           ? o_.startup_timeout_s
                           : StartupTimeoutS(sc_.vehicles.size(), !o_.insecure);
  domain_ = AcquireDomain(o_.domain, lock_fd_, span_);
  if (domain_ < 0) {
    std::cerr << "auvsim run: no free DDS domain"
              << (o_.domain >= 0 ? " (domain " + std::to_string(o_.domain) + " is in use)" : "")
              << '\n';
    return kExitBadInput;
  }
  // The run's certificates and permissions, made before anything starts.
  if (!o_.insecure) {
    security_dir_ = fs::absolute(dir_ + "/security").string();
    if (const std::string err = CreateRunSecurity(security_dir_, domain_, VehicleIds(sc_));
        !err.empty()) {
      std::cerr << "auvsim run: " << err << '\n';
      return kExitMiddleware;
    }
  }
  return kExitOk;
}

void RunLauncher::WriteRunInfo() const {
  // What makes a live run findable (`auvsim link set --run DIR`): kept after the run.
  nlohmann::json run_info = {
      {"domain", domain_},
      {"pid", static_cast<long>(getpid())},
      {"transport", o_.transport},
      {"time_scale", o_.time_scale},
      {"scenario", scenario_file_},
      {"security", security_dir_.empty() ? nlohmann::json() : nlohmann::json(security_dir_)}};
  // A tool joining the run (auvsim link) announces itself to these only: it talks to the link
  // emulator and the monitor, and so never authenticates with every agent.
  if (AnnouncesToChosenIds()) {
    run_info["infrastructure_participant_ids"] = {dds::kInfrastructureIds[0],
                                                  dds::kInfrastructureIds[1]};
  }
  if (!hosts_.empty()) {
    nlohmann::json hosts = nlohmann::json::array();
    for (const RunHost& h : hosts_) {
      nlohmann::json processes = nlohmann::json::array();
      if (h.link_emulator) processes.push_back("link_emulator");
      if (h.formation_monitor) processes.push_back("formation_monitor");
      for (const int id : h.vehicles) processes.push_back("auv_agent[" + std::to_string(id) + "]");
      hosts.push_back({{"name", h.name},
                       {"address", h.address},
                       {"command", h.command},
                       {"processes", processes}});
    }
    run_info["hosts"] = hosts;
  }
  WriteAtomically(dir_ + "/run.json", run_info.dump(2) + "\n");
}

// ---------------------------------------------------------------------------------------------
// 2. Spawn.

std::vector<std::string> RunLauncher::CommonArgs(const std::string& exe) const {
  std::vector<std::string> args{bin_ + "/" + exe,
                                "--scenario",
                                scenario_file_,
                                "--domain",
                                std::to_string(domain_),
                                "--epoch-file",
                                epoch_file_,
                                "--time-scale",
                                fmt::format("{:.6f}", o_.time_scale),
                                "--transport",
                                o_.transport};
  args.insert(args.end(), server_args_.begin(), server_args_.end());
  if (!security_dir_.empty()) args.insert(args.end(), {"--security", security_dir_});
  args.insert(args.end(), {"--lease", fmt::format("{:.1f}", LeaseS(sc_.vehicles.size())),
                           "--epoch-timeout", fmt::format("{:.1f}", startup_timeout_s_ + 10.0)});
  return args;
}

const RunHost* RunLauncher::HostOf(const std::string& process) const {
  for (const RunHost& h : hosts_) {
    if ((process == "link_emulator" && h.link_emulator) ||
        (process == "formation_monitor" && h.formation_monitor) ||
        (process == "discovery_server" && &h == &hosts_.front())) {
      return &h;
    }
    for (const int id : h.vehicles) {
      if (process == "auv_agent[" + std::to_string(id) + "]") return &h;
    }
  }
  return nullptr;
}

void RunLauncher::SpawnOnHost(const std::string& process, ChildSpec spec,
                              const std::string& ready) {
  const RunHost* h = HostOf(process);
  if (h != nullptr) {
    spec.host = h->name;
    // Every process but the server discovers through the hosts' addresses (not multicast:
    // docs/reference.md "Several hosts").
    const std::vector<std::string>& prefix = h->command;
    if (process != "discovery_server") {
      std::string peers;
      for (const RunHost& p : hosts_) peers += (peers.empty() ? "" : ",") + p.address;
      spec.argv.insert(spec.argv.end(), {"--peers", peers});
    }
    spec.program_arg = prefix.size();
    spec.argv.insert(spec.argv.begin(), prefix.begin(), prefix.end());
  }
  // Each process of a host its own participant id, so that no two race for the same ports.
  if (process != "discovery_server") {
    const int id = participant_ids_[spec.host]++;
    spec.argv.insert(spec.argv.end(), {"--participant-id", std::to_string(id)});
    if (AnnouncesToChosenIds()) {
      const bool infrastructure = process == "link_emulator" || process == "formation_monitor";
      if (infrastructure && id != dds::kInfrastructureIds[process == "link_emulator" ? 0 : 1]) {
        throw std::runtime_error(process + " would get participant id " + std::to_string(id) +
                                 ", not its own");
      }
      // Every process of the run (emulator, monitor, agents), and the ids a tool joining it
      // (auvsim link, an observer) gets, as every participant did before.
      const int last =
          std::max(static_cast<int>(sc_.vehicles.size()) + 1, dds::kShmSecureMaxParticipants - 1);
      spec.argv.insert(
          spec.argv.end(),
          {"--announce-to", infrastructure ? "0-" + std::to_string(last)
                                           : fmt::format("{},{}", dds::kInfrastructureIds[0],
                                                         dds::kInfrastructureIds[1])});
    }
  }
  group_.Spawn(spec);
  if (!ready.empty()) {
    ready_.push_back({ready, h != nullptr ? h->name : "", group_.children().size() - 1});
  }
}

bool RunLauncher::AnnouncesToChosenIds() const {
  return !security_dir_.empty() && o_.transport == "shm" && hosts_.empty();
}

/// Starts the run's Fast DDS discovery server (fast-discovery-server, server id 0, on a port
/// of the run's domain; on 127.0.0.1, or with --hosts on the first host and its address) when
/// --discovery asks for it, and gives every process its address. Throws std::runtime_error
/// when a server was asked for and cannot be started.
void RunLauncher::StartDiscoveryServer() {
  const bool want = o_.discovery == "server" ||
                    (o_.discovery == "auto" &&
                     static_cast<int>(sc_.vehicles.size()) >= kDiscoveryServerFromVehicles);
  if (!want) return;
  // Fast DDS 2.9.1's discovery server does not take part in DDS-Security: its server never
  // authenticates a client and its clients never authenticate each other, so no secure
  // endpoint would ever match (security with the discovery server came with Fast DDS 2.10;
  // docs/design.md "DDS-Security").
  if (!o_.insecure) {  // --discovery server: refused before anything starts (CheckRefusals)
    std::printf(
        "note: DDS-Security on: simple discovery (Fast DDS 2.9.1's discovery server "
        "does not work with DDS-Security; --insecure for one)\n");
    return;
  }
  const std::string exe = FindOnPath("fast-discovery-server");
  if (exe.empty()) {
    if (o_.discovery == "server") {
      throw std::runtime_error("fast-discovery-server is not on PATH (package fastdds-tools)");
    }
    std::printf("note: fast-discovery-server is not on PATH: simple discovery\n");
    return;
  }
  const std::string address = hosts_.empty() ? "127.0.0.1" : hosts_.front().address;
  // In the run's own port block, where no participant listens (RTPS: multicast at +0 and +1,
  // participant k at +10 + 2k and +11 + 2k).
  const std::string port = std::to_string(7400 + 250 * domain_ + 2);
  SpawnOnHost("discovery_server",
              ChildSpec{"discovery_server",
                        {exe, "-i", "0", "-l", address, "-p", port},
                        dir_ + "/logs/discovery_server.log"},
              "");
  server_args_ = {"--discovery-server", address + ":" + port};
  std::printf("discovery server at %s:%s%s\n", address.c_str(), port.c_str(),
              hosts_.empty() ? "" : (" (host " + hosts_.front().name + ")").c_str());
}

void RunLauncher::SpawnAll() {
  epoch_file_ = fs::absolute(dir_ + "/epoch").string();
  ready_dir_ = fs::absolute(dir_ + "/.ready").string();
  std::error_code ec;
  fs::remove(epoch_file_, ec);
  fs::remove_all(ready_dir_, ec);
  fs::create_directories(ready_dir_, ec);
  StartDiscoveryServer();
  const auto stats = [&](const std::string& name) {
    return fs::absolute(dir_ + "/logs/" + name + "_stats.json").string();
  };
  ChildSpec emu{"link_emulator", CommonArgs("link_emulator"), dir_ + "/logs/link_emulator.log"};
  emu.argv.insert(emu.argv.end(), {"--ready-file", ready_dir_ + "/link_emulator", "--stats-out",
                                   stats("link_emulator")});
  if (o_.event_log) emu.argv.emplace_back("--event-log");
  SpawnOnHost("link_emulator", emu, "link_emulator");
  ChildSpec mon{"formation_monitor", CommonArgs("formation_monitor"),
                dir_ + "/logs/formation_monitor.log", !o_.quiet};
  mon.argv.insert(mon.argv.end(), {"--out", fs::absolute(dir_).string(), "--duration",
                                   fmt::format("{:.3f}", duration_), "--ready-file",
                                   ready_dir_ + "/formation_monitor", "--linger", "20",
                                   "--stats-out", stats("formation_monitor")});
  if (o_.view_port >= 0) {
    mon.argv.insert(mon.argv.end(),
                    {"--view", std::to_string(o_.view_port), "--view-address", o_.view_address});
    PrintViewAddress(o_.view_address, o_.view_port, dir_);
  }
  SpawnOnHost("formation_monitor", mon, "formation_monitor");
  // Waves: through the discovery server beyond kWaveFromVehicles (the server's N x N
  // endpoint announcements); with DDS-Security beyond kSecureWaveFromVehicles, so that only a
  // wave's handshakes are under way at once (each a few signatures and a key agreement on a
  // shared core; Fast DDS 2.9.1 loses some when many run at once: docs/design.md "DDS-Security").
  const bool secure = !security_dir_.empty();
  const std::size_t n = sc_.vehicles.size();
  const std::size_t wave = secure ? kSecureWave : kWave;
  const bool waves = secure ? n > kSecureWaveFromVehicles : n > kWaveFromVehicles;
  std::size_t spawned = 0;
  for (const VehicleSpec& v : sc_.vehicles) {
    // A start that has already failed (timeout, a signal, a death) spawns no more.
    if (waves && spawned > 0 && spawned % wave == 0 && !AwaitWave()) return;
    ++spawned;
    const std::string id = std::to_string(v.id);
    ChildSpec a{"auv_agent[" + id + "]", CommonArgs("auv_agent"),
                dir_ + "/logs/auv_agent_" + id + ".log"};
    a.argv.insert(a.argv.end(),
                  {"--id", id, "--duration", fmt::format("{:.3f}", duration_),
                   "--discovery-timeout", fmt::format("{:.3f}", startup_timeout_s_), "--ready-file",
                   ready_dir_ + "/agent_" + id, "--stats-out", stats("agent_" + id)});
    SpawnOnHost(a.name, a, "agent_" + id);
  }
}

/// Waits until all but a few of the processes started so far are ready (or kWaveS passed): a
/// large run starts its agents in waves (docs/design.md "Discovery"). In a secure start, when
/// the last few made no progress for kStuckS while the rest got ready, it restarts them
/// (RestartStuck: each at most kMaxStartRestarts times).
bool RunLauncher::AwaitWave() {
  constexpr double kWaveS = 30.0;
  constexpr double kStuckS = 5.0;
  const bool secure = !security_dir_.empty();
  constexpr std::size_t slack = 2;  // the next wave need not wait for a slow last one
  const double until = std::min(MonotonicNow() + kWaveS, t_launch_ + startup_timeout_s_);
  std::size_t ready_before = 0;
  double last_progress = MonotonicNow();
  while (MonotonicNow() < until && g_signal.load() == 0) {
    const std::vector<const ReadyFile*> not_ready = NotReadyFiles();
    const std::size_t ready = ready_.size() - not_ready.size();
    if (ready + slack >= ready_.size()) return true;
    if (ready > ready_before) {
      ready_before = ready;
      last_progress = MonotonicNow();
    }
    const std::size_t few = std::max<std::size_t>(2, kSecureWave / 4);
    if (secure && not_ready.size() <= few && MonotonicNow() - last_progress > kStuckS) {
      RestartStuck(not_ready);
      last_progress = MonotonicNow();
    }
    group_.Poll();
    if (!RetryEveryCrashedStart()) return false;
    SleepSeconds(0.1);
  }
  return g_signal.load() == 0 && MonotonicNow() - t_launch_ < startup_timeout_s_;
}

// ---------------------------------------------------------------------------------------------
// 3. Wait for discovery: every process reports ready once its DDS entities exist and (agents)
// its writers and readers have matched their peers.

bool RunLauncher::WaitReady() {
  // When the last few processes are still not ready this long after the others' last
  // progress (through the server, which progresses in steps, 20 s), they are stuck (two
  // start-up races of Fast DDS 2.9.1, docs/design.md "Discovery"): restarted, each at most
  // kMaxStartRestarts times.
  const double stuck_s = server_args_.empty() ? 5.0 : 20.0;
  const bool race_prone = !security_dir_.empty() || !server_args_.empty();
  bool all_ready = false;
  std::size_t ready_before = 0;
  double last_progress = MonotonicNow();
  while (MonotonicNow() - t_launch_ < startup_timeout_s_ && g_signal.load() == 0) {
    const std::vector<const ReadyFile*> not_ready = NotReadyFiles();
    all_ready = not_ready.empty();
    if (all_ready) break;
    if (ready_.size() - not_ready.size() > ready_before) {
      ready_before = ready_.size() - not_ready.size();
      last_progress = MonotonicNow();
    }
    const std::size_t few = std::max<std::size_t>(2, ready_.size() / 10);
    if (race_prone && not_ready.size() <= few && MonotonicNow() - last_progress > stuck_s) {
      RestartStuck(not_ready);
      last_progress = MonotonicNow();
    }
    group_.Poll();
    if (!RetryEveryCrashedStart()) break;
    SleepSeconds(0.05);
  }
  t_ready_ = MonotonicNow() - t_launch_;
  return all_ready;
}

/// The last line of `path` that says why a process ended: Fast DDS's assertion or an error
/// line if there is one, else the last non-empty line ("" when there is none).
std::string WhyInLog(const std::string& path) {
  std::ifstream f(path);
  std::string line, last, why;
  while (std::getline(f, line)) {
    if (line.empty()) continue;
    last = line;
    if (line.find("Assertion") != std::string::npos || line.find("error") != std::string::npos ||
        line.find("terminate") != std::string::npos) {
      why = line;
    }
  }
  const std::string& out = why.empty() ? last : why;
  return out.size() > 300 ? out.substr(0, 300) + "..." : out;
}

bool RunLauncher::RetryEveryCrashedStart() {
  bool all = true;
  for (std::size_t i = 0; i < group_.children().size(); ++i) {
    if (!group_.children()[i].running && !RetryCrashedStart(i)) all = false;
  }
  return all;
}

std::vector<const RunLauncher::ReadyFile*> RunLauncher::NotReadyFiles() const {
  std::vector<const ReadyFile*> not_ready;
  for (const ReadyFile& r : ready_) {
    if (!IsReady(r)) not_ready.push_back(&r);
  }
  return not_ready;
}

bool RunLauncher::RetryCrashedStart(std::size_t i) {
  const Child& c = group_.children()[i];
  // A bad scenario or argument fails the same way again; a stop was asked for; an agent
  // that crashed once already, or more than a few of the run's, point at more than a race.
  const bool crashed = c.signal.has_value() ||
                       (c.exit_code && *c.exit_code != kExitOk && *c.exit_code != kExitBadInput);
  const std::size_t most = std::max<std::size_t>(3, ready_.size() / 20);
  const std::string why = WhyInLog(c.spec.log_path);
  if (!crashed || c.restarts > 0 || g_signal.load() != 0 || crash_restarts_.size() >= most) {
    const std::string reason = c.spec.name + ": " + why;
    if (!why.empty() && std::find(reasons_.begin(), reasons_.end(), reason) == reasons_.end()) {
      reasons_.push_back(reason);
    }
    return false;
  }
  std::fprintf(stderr, "auvsim run: %s %s during start-up (%s): restarting it\n",
               c.spec.name.c_str(), c.Describe().c_str(),
               why.empty() ? "nothing in its log" : why.c_str());
  for (const ReadyFile& r : ready_) {  // what it said before it crashed does not count
    std::error_code ec;
    if (r.child == i) fs::remove(ready_dir_ + "/" + r.name, ec);
  }
  crash_restarts_.push_back(c.spec.name);
  group_.Respawn(i);
  return true;
}

void RunLauncher::RestartStuck(const std::vector<const ReadyFile*>& not_ready) {
  for (const ReadyFile* r : not_ready) {
    const std::size_t i = r->child;
    if (group_.children()[i].restarts >= kMaxStartRestarts || !group_.children()[i].running) {
      continue;
    }
    std::fprintf(stderr,
                 "auvsim run: %s not ready %.0f s after launch, the others ready: restarting "
                 "it (a %s start-up race of Fast DDS 2.9.1, docs/design.md \"Discovery\")\n",
                 group_.children()[i].spec.name.c_str(), MonotonicNow() - t_launch_,
                 server_args_.empty() ? "secure" : "discovery server");
    group_.Signal(i, SIGTERM);
    if (!group_.WaitFor([&](const Child& c) { return &c == &group_.children()[i]; }, 3.0)) {
      group_.Signal(i, SIGKILL);
      group_.WaitFor([&](const Child& c) { return &c == &group_.children()[i]; }, 2.0);
    }
    group_.Respawn(i);
    startup_restarts_.push_back(r->name);
  }
}

bool RunLauncher::IsReady(const ReadyFile& r) const {
  std::error_code ec;
  return fs::exists(ready_dir_ + "/" + r.name, ec);
}

/// The processes without a ready file: the first few by name (with their hosts) and how many
/// in all ("agent_7, agent_9 (2 of 63)", "agent_5 on h3 (1 of 8)").
std::string RunLauncher::NotReady() const {
  constexpr std::size_t kNamed = 8;
  std::string out;
  std::size_t missing = 0;
  for (const ReadyFile& r : ready_) {
    if (IsReady(r)) continue;
    if (++missing > kNamed) continue;
    out += (out.empty() ? "" : ", ") + r.name;
    if (!r.host.empty()) out += " on " + r.host;
  }
  if (missing > kNamed) out += ", ...";
  return out + " (" + std::to_string(missing) + " of " + std::to_string(ready_.size()) + ")";
}

void RunLauncher::StartupFailed() {
  for (const Child& c : group_.children()) {
    if (!c.running) reasons_.push_back(c.spec.name + " " + c.Describe() + " during start-up");
  }
  if (reasons_.empty() && g_signal.load() == 0) {
    reasons_.push_back(fmt::format("discovery did not complete within {:.0f} s; not ready: {}",
                                   startup_timeout_s_, NotReady()));
  }
  if (g_signal.load() != 0) reasons_.push_back("interrupted during start-up");
  rc_ = kExitMiddleware;
  for (const Child& c : group_.children()) {
    if (c.exit_code == kExitBadInput) rc_ = kExitBadInput;
  }
}

// ---------------------------------------------------------------------------------------------
// 4. Supervise until the agents finish (duration) or a stop is requested.

void RunLauncher::Supervise(double epoch) {
  double next_sample = MonotonicNow();
  double next_progress = MonotonicNow();
  for (;;) {
    if (o_.on_progress && MonotonicNow() >= next_progress) {
      next_progress += 1.0;
      o_.on_progress((UnixNow() - epoch) * o_.time_scale, duration_);
    }
    // Resource use of every process, every 2 s: memory growth and CPU per process.
    if (MonotonicNow() >= next_sample) {
      next_sample += 2.0;
      SampleResources(epoch);
    }
    if (g_signal.load() != 0) {
      reasons_.push_back(std::string("stopped by ") + strsignal(g_signal.load()));
      return;
    }
    if (HandleExits(epoch)) return;
    bool agents_running = false;
    for (const Child& c : group_.children())
      agents_running = agents_running || (c.running && IsAgent(c));
    if (!agents_running) return;
    SleepSeconds(0.05);
  }
}

void RunLauncher::SampleResources(double epoch) {
  group_.NoteShmSegments();
  const double t_sim = (UnixNow() - epoch) * o_.time_scale;
  for (Child& c : group_.children()) {
    if (!c.running) continue;
    if (c.spec.program_arg > 0) {
      // Through a host's command: /proc describes the program only if that command exec'd it
      // (`ip netns exec` does; `ssh` runs it elsewhere and stays the pid).
      const fs::path path = c.spec.argv[c.spec.program_arg];
      std::error_code ec;
      const fs::path real = fs::canonical(path, ec);  // a symlink's target is what runs
      const std::string program = (ec ? path : real).filename().string();
      const std::string exe = ProcExeName(c.pid);
      if (exe != program) {
        c.resources_unavailable = "pid " + std::to_string(c.pid) + " runs '" + exe +
                                  "' (the host's command), not " + program;
        continue;
      }
    }
    const ProcStats st = ReadProcStats(c.pid);
    if (!st.ok) continue;
    if (c.rss_first_kb == 0 && t_sim >= 0.0) {
      c.rss_first_kb = st.rss_kb;
      c.rss_first_t = t_sim;
    }
    c.rss_last_kb = st.rss_kb;
    c.rss_last_t = t_sim;
    if (t_sim >= 0.0) c.rss_samples.emplace_back(t_sim, st.rss_kb);
    c.rss_max_kb = std::max(c.rss_max_kb, st.rss_kb);
    c.cpu_s = st.cpu_s;
  }
}

bool RunLauncher::HandleExits(double epoch) {
  bool stop_run = false;
  for (std::size_t i : group_.Poll()) {
    Child& c = group_.children()[i];
    if (!c.Failed()) continue;
    const double t_sim = (UnixNow() - epoch) * o_.time_scale;
    const std::string what =
        fmt::format("{} (pid {}{}) {} at t = {:.1f} s", c.spec.name, c.pid,
                    c.spec.host.empty() ? "" : ", host " + c.spec.host, c.Describe(), t_sim);
    std::fprintf(stderr, "\nauvsim run: %s\n", what.c_str());
    reasons_.push_back(what);
    if (o_.on_death == "stop") {
      stop_run = true;
    } else if (o_.on_death == "restart" && IsAgent(c)) {
      std::fprintf(stderr, "auvsim run: restarting %s\n", c.spec.name.c_str());
      group_.Respawn(i);
    }
  }
  return stop_run;
}

// ---------------------------------------------------------------------------------------------
// 5. Orderly stop: agents, then the emulator (it publishes its final counters and event log and
// waits until the monitor has them), then the monitor, which after its duration keeps
// recording until told (--linger) and then writes the run directory.

void RunLauncher::OrderlyStop() {
  const auto is_monitor = [](const Child& c) { return c.spec.name == "formation_monitor"; };
  const auto is_emulator = [](const Child& c) { return c.spec.name == "link_emulator"; };
  group_.SignalIf(SIGTERM, IsAgent);
  group_.WaitFor(IsAgent, 5.0);
  group_.SignalIf(SIGTERM, is_emulator);
  group_.WaitFor(is_emulator, 5.0);
  group_.SignalIf(SIGTERM, is_monitor);
  group_.WaitFor(is_monitor, 15.0);
}

void RunLauncher::StopEverything() {
  // The discovery server last; SIGINT is its orderly stop (it removes its shared memory).
  const auto is_server = [](const Child& c) { return c.spec.name == "discovery_server"; };
  group_.SignalIf(SIGINT, is_server);
  group_.WaitFor(is_server, 5.0);
  group_.SignalIf(SIGTERM, Any);
  if (!group_.WaitFor(Any, 10.0)) {
    group_.SignalIf(SIGKILL, Any);
    group_.WaitFor(Any, 5.0);
  }
  for (const Child& c : group_.children()) {
    if (c.Failed() && rc_ == kExitOk) rc_ = kExitRunFailed;
  }
  // What killed children left in /dev/shm (a clean exit leaves nothing).
  if (const std::size_t n = group_.CleanShm(domain_, span_, launch_unix_); n > 0) {
    std::printf("removed %zu shared-memory file(s) left by killed processes\n", n);
  }
  if (!reasons_.empty() && rc_ == kExitOk) rc_ = kExitRunFailed;
}

// ---------------------------------------------------------------------------------------------
// 6. Record how every process ended, in summary.json (written by the monitor).

void RunLauncher::WriteSummary() {
  const std::string summary_path = dir_ + "/summary.json";
  nlohmann::json summary = nlohmann::json::object();
  if (std::ifstream f(summary_path); f) {
    try {
      f >> summary;
    } catch (const std::exception&) {
      summary = nlohmann::json::object();
    }
  }
  summary["processes"] = ProcessesJson(group_.children());
  AddRejections(dir_, group_.children(), summary);
  if (!reasons_.empty()) summary["complete"] = false;  // a saturated run is complete, but failed
  miss_rate_ = AddSaturation(dir_, group_.children(), o_.max_miss_rate, summary);
  summary["truth"] = TruthAccounting(CountTruth(dir_, VehicleIds(sc_)));
  if (o_.max_miss_rate >= 0.0 && miss_rate_ > o_.max_miss_rate) {
    reasons_.push_back(
        fmt::format("deadline-miss rate {:.3f} % above the limit {:.3f} % "
                    "(--max-miss-rate)",
                    miss_rate_ * 100.0, o_.max_miss_rate * 100.0));
    if (rc_ == kExitOk) rc_ = kExitRunFailed;
  }
  summary["launcher"] = {{"domain", domain_},
                         {"time_scale", o_.time_scale},
                         {"startup_s", t_ready_},
                         {"on_death", o_.on_death},
                         {"secure", !security_dir_.empty()},
                         {"problems", reasons_},
                         {"startup_restarts", startup_restarts_},
                         {"startup_crash_restarts", crash_restarts_}};
  if (!hosts_.empty()) summary["launcher"]["hosts"] = fs::absolute(o_.hosts_file).string();
  WriteAtomically(summary_path, summary.dump(2) + "\n");
  std::error_code ec;
  fs::remove_all(ready_dir_, ec);
  ReleaseDomain(lock_fd_);
  lock_fd_ = -1;
}

void RunLauncher::PrintOutcome() {
  std::printf("\nrun directory: %s\n", dir_.c_str());
  for (const Child& c : group_.children()) {
    if (c.Failed()) std::printf("  %s: %s\n", c.spec.name.c_str(), c.Describe().c_str());
  }
  std::printf("deadline misses: %.3f %% over all agents\n", miss_rate_ * 100.0);
  for (const std::string& r : reasons_) std::printf("problem: %s\n", r.c_str());
  std::printf("%s\n", rc_ == kExitOk ? "run completed" : "run FAILED");
}

}  // namespace auvsim::cli
