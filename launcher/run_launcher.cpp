// `auvsim run SCENARIO`: the distributed run. One auv_agent process per vehicle, the
// link_emulator between them and the formation_monitor recording, on a private DDS domain;
// the launcher validates first, starts everything (with --hosts, each process through the
// command of the host that runs it), waits for discovery, sets the shared epoch, supervises,
// and stops everything cleanly. This file validates and spawns; run_startup.cpp waits for the
// processes to start, run_supervise.cpp supervises, stops and records how each ended.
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
#include "launcher/run_launcher_detail.hpp"
#include "launcher/run_security.hpp"
#include "launcher/run_summary.hpp"
#include "launcher/run_truth.hpp"
#include "runtime/security.hpp"
#include "runtime/startup.hpp"

namespace auvsim::cli {

namespace fs = std::filesystem;

using namespace launcher_detail;  // NOLINT(google-build-using-namespace): the launcher's own

namespace {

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
  // What a secure start costs: two handshakes per agent (docs/design.md "DDS-Security"), and
  // one more per follower whose deliveries come from a group's participant (RxGroups), in
  // waves on a large run, and the time it may take.
  if (AnnouncesToChosenIds()) {
    const std::size_t n = sc_.vehicles.size();
    std::size_t grouped = 0;
    for (const RxGroup& g : rx_groups_) grouped += g.vehicles.size();
    std::printf(
        "note: DDS-Security on: %zu handshake(s), each agent with the link emulator and "
        "the monitor%s%s; start-up timeout %.0f s\n",
        2 * n + 1 + grouped,
        rx_groups_.empty() ? ""
                           : fmt::format(", each follower with its delivery group's participant "
                                         "({} groups of at most {})",
                                         rx_groups_.size(), kRxGroupSize)
                                 .c_str(),
        n > kSecureWaveFromVehicles
            ? fmt::format(", agents started {} at a time", kSecureWave).c_str()
            : "",
        startup_timeout_s_);
    if (const double s = SecureStartupEstimateS(n); s > kSlowStartS) {
      std::printf(
          "warning: a secure start of %zu agents takes about %.0f s on an idle 2-core machine "
          "(docs/benchmarks.md \"Start-up against N\"): the k-th agent's costs grow with k\n",
          n, s);
    }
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
  std::size_t ids =
      static_cast<std::size_t>(FirstRejoinId() + (RejoinsInPlace() ? RejoinIds() : 0));
  if (HiddenAgent() >= 0) ids = std::max(ids, static_cast<std::size_t>(HiddenParticipantId()) + 1);
  rx_groups_ = RxGroups();  // the emulator's groups: their ids are the run's too
  for (const RxGroup& g : rx_groups_) {
    ids = std::max(ids, static_cast<std::size_t>(g.participant_id) + 1);
  }
  span_ = DomainSpan(ids);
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
    // The emulator's delivery groups (RxGroups): a tool that reads their position_rx
    // announces itself to these ids too, since they announce themselves to their agents only.
    nlohmann::json groups = nlohmann::json::array();
    for (const RxGroup& g : rx_groups_) {
      groups.push_back({{"participant_id", g.participant_id}, {"vehicles", g.vehicles}});
    }
    if (!groups.empty()) run_info["rx_groups"] = groups;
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
    int id = participant_ids_[spec.host]++;
    std::string announce;
    if (AnnouncesToChosenIds()) {
      const bool infrastructure = process == "link_emulator" || process == "formation_monitor";
      if (infrastructure && id != dds::kInfrastructureIds[process == "link_emulator" ? 0 : 1]) {
        throw std::runtime_error(process + " would get participant id " + std::to_string(id) +
                                 ", not its own");
      }
      // Every process of the run (emulator, monitor, agents), the ids agents may join again
      // with (RejoinIds), and the ids a tool joining it (auvsim link, an observer) gets, as
      // every participant did before.
      const int last =
          std::max(FirstRejoinId() + RejoinIds() - 1, dds::kShmSecureMaxParticipants - 1);
      announce = infrastructure
                     ? "0-" + std::to_string(last)
                     : fmt::format("{},{}", dds::kInfrastructureIds[0], dds::kInfrastructureIds[1]);
      // An agent whose deliveries come from a group's participant announces itself to it too.
      for (const RxGroup& g : rx_groups_) {
        for (std::size_t k = 0; k < g.vehicles.size(); ++k) {
          if (process != "auv_agent[" + std::to_string(g.vehicles[k]) + "]") continue;
          if (id != g.announce_ids[k]) {  // the group announces itself to the id RxGroups gave
            throw std::runtime_error(process + " would get participant id " + std::to_string(id) +
                                     ", not " + std::to_string(g.announce_ids[k]));
          }
          announce += "," + std::to_string(g.participant_id);
        }
      }
      if (process == "auv_agent[" + std::to_string(HiddenAgent()) + "]") {
        // The test hook (HiddenAgent): an id no hub announces itself to, the monitor only told.
        id = HiddenParticipantId();
        announce = std::to_string(dds::kInfrastructureIds[1]);
      }
    }
    spec.argv.insert(spec.argv.end(), {"--participant-id", std::to_string(id)});
    if (!announce.empty()) spec.argv.insert(spec.argv.end(), {"--announce-to", announce});
  }
  group_.Spawn(spec);
  if (!ready.empty()) {
    ready_.push_back({ready, h != nullptr ? h->name : "", group_.children().size() - 1});
  }
}

bool RunLauncher::AnnouncesToChosenIds() const {
  return !security_dir_.empty() && o_.transport == "shm" && hosts_.empty();
}

int RunLauncher::HiddenAgent() const {
  const char* v = std::getenv("AUVSIM_TEST_HIDDEN_AGENT");
  if (v == nullptr || !RejoinsInPlace()) return -1;
  try {
    return std::stoi(v);
  } catch (const std::exception&) {
    return -1;
  }
}

int RunLauncher::HiddenParticipantId() const {
  return std::max(FirstRejoinId() + RejoinIds(), dds::kShmSecureMaxParticipants);
}

std::vector<RxGroup> RunLauncher::RxGroups() const {
  if (!RejoinsInPlace()) return {};
  std::vector<int> destinations, ids;
  for (std::size_t k = 0; k < sc_.vehicles.size(); ++k) {
    if (!sc_.vehicles[k].leader) continue;
    destinations.push_back(sc_.vehicles[k].id);
    ids.push_back(2 + static_cast<int>(k));  // SpawnOnHost's order: emulator, monitor, agents
  }
  if (destinations.size() <= kRxGroupFromDestinations) return {};
  std::vector<RxGroup> groups;
  for (std::size_t i = 0; i < destinations.size(); i += kRxGroupSize) {
    RxGroup g;
    g.participant_id = HiddenParticipantId() + 1 + static_cast<int>(groups.size());
    const std::size_t end = std::min(destinations.size(), i + kRxGroupSize);
    g.vehicles.assign(destinations.begin() + static_cast<std::ptrdiff_t>(i),
                      destinations.begin() + static_cast<std::ptrdiff_t>(end));
    g.announce_ids.assign(ids.begin() + static_cast<std::ptrdiff_t>(i),
                          ids.begin() + static_cast<std::ptrdiff_t>(end));
    for (int r = 0; r < RejoinIds(); ++r) g.announce_ids.push_back(FirstRejoinId() + r);
    groups.push_back(std::move(g));
  }
  return groups;
}

int RunLauncher::FirstRejoinId() const { return static_cast<int>(sc_.vehicles.size()) + 2; }

int RunLauncher::RejoinIds() const { return static_cast<int>(2 * kLargeStuckRejoins); }

bool RunLauncher::RejoinsInPlace() const {
  return !o_.insecure && o_.transport == "shm" && hosts_.empty();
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
  for (const RxGroup& g : rx_groups_)
    emu.argv.insert(emu.argv.end(), {"--rx-group", FormatRxGroup(g)});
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

}  // namespace auvsim::cli
