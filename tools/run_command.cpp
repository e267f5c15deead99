// `auvsim run SCENARIO`: the distributed run. One auv_agent process per vehicle, the
// link_emulator between them and the formation_monitor recording, on a private DDS domain;
// the launcher validates first, starts everything, waits for discovery, sets the shared epoch,
// supervises, and stops everything cleanly.
#include "tools/run_command.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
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
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "common/config.hpp"
#include "common/run_output.hpp"
#include "runtime/security.hpp"
#include "tools/cli_common.hpp"
#include "tools/process_group.hpp"
#include "tools/run_capacity.hpp"
#include "tools/run_security.hpp"
#include "tools/run_truth.hpp"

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

std::string Fixed(double x, int digits = 6) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, x);
  return buf;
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

/// The stats file a process wrote at exit (logs/...), or an empty object.
nlohmann::json ReadStats(const std::string& dir, const Child& c) {
  std::string file = c.spec.name + "_stats.json";
  if (c.spec.name.rfind("auv_agent[", 0) == 0) {
    file = "agent_" + c.spec.name.substr(10, c.spec.name.size() - 11) + "_stats.json";
  }
  std::ifstream f(dir + "/logs/" + file);
  nlohmann::json j = nlohmann::json::object();
  try {
    if (f) f >> j;
  } catch (const std::exception&) {
    j = nlohmann::json::object();
  }
  return j.is_object() ? j : nlohmann::json::object();
}

/// What every process rejected from the wire (per process and in total, per reason), and a
/// vehicle that stopped because it diverged: summary.json's `rejections`, `diverged`, `failure`.
void AddRejections(const std::string& dir, const std::vector<Child>& children,
                   nlohmann::json& summary) {
  nlohmann::json per_process = nlohmann::json::object();
  nlohmann::json total = nlohmann::json::object();
  for (const Child& c : children) {
    const nlohmann::json st = ReadStats(dir, c);
    if (const auto it = st.find("rejected_by"); it != st.end() && it->is_object()) {
      per_process[c.spec.name] = *it;
      for (const auto& [kind, n] : it->items()) {
        total[kind] = total.value(kind, std::uint64_t{0}) + n.get<std::uint64_t>();
      }
    }
    if (const auto it = st.find("diverged_at"); it != st.end() && it->is_number()) {
      summary["diverged"] = true;
      if (summary.value("failure", nlohmann::json()).is_null()) {
        summary["failure"] =
            c.spec.name + " diverged at t = " + Fixed(it->get<double>(), 3) + " s and stopped";
      }
    }
  }
  summary["rejections"] = {{"total", total}, {"by_process", per_process}};
}

/// How many agents summary.json names as the slowest.
constexpr std::size_t kSlowestShown = 5;

/// Whether the machine kept up: the deadline-miss rate over all agents (missed / (on time +
/// missed) ticks, from each agent's stats) and the slowest agents, as summary.json's
/// `saturation`. Returns the overall miss rate (0 when no agent reported).
double AddSaturation(const std::string& dir, const std::vector<Child>& children,
                     double max_miss_rate, nlohmann::json& summary) {
  struct Agent {
    std::string name;
    std::uint64_t ticks = 0, overruns = 0;
    double rate = 0.0, tick_p99_s = 0.0, wake_late_p99_s = 0.0;
  };
  std::vector<Agent> agents;
  std::uint64_t ticks = 0, overruns = 0;
  for (const Child& c : children) {
    if (c.spec.name.rfind("auv_agent[", 0) != 0) continue;
    const nlohmann::json st = ReadStats(dir, c);
    Agent a{c.spec.name, st.value("ticks", std::uint64_t{0}),
            st.value("overruns", std::uint64_t{0})};
    const std::uint64_t all = a.ticks + a.overruns;
    a.rate = all == 0 ? 0.0 : static_cast<double>(a.overruns) / static_cast<double>(all);
    a.tick_p99_s = st.value("tick_p99_s", 0.0);
    a.wake_late_p99_s = st.value("wake_late_p99_s", 0.0);
    ticks += a.ticks;
    overruns += a.overruns;
    agents.push_back(a);
  }
  std::sort(agents.begin(), agents.end(), [](const Agent& x, const Agent& y) {
    return x.rate != y.rate ? x.rate > y.rate : x.name < y.name;
  });
  nlohmann::json slowest = nlohmann::json::array();
  for (std::size_t i = 0; i < agents.size() && i < kSlowestShown; ++i) {
    const Agent& a = agents[i];
    if (a.overruns == 0) break;
    slowest.push_back({{"name", a.name},
                       {"miss_rate", a.rate},
                       {"overruns", a.overruns},
                       {"ticks", a.ticks},
                       {"tick_p99_s", a.tick_p99_s},
                       {"wake_late_p99_s", a.wake_late_p99_s}});
  }
  const double rate = ticks + overruns == 0
                          ? 0.0
                          : static_cast<double>(overruns) / static_cast<double>(ticks + overruns);
  summary["saturation"] = {
      {"miss_rate", rate},
      {"overruns", overruns},
      {"deadlines", ticks + overruns},
      {"agents_reporting", agents.size()},
      {"slowest", slowest},
      {"max_miss_rate", max_miss_rate < 0.0 ? nlohmann::json() : nlohmann::json(max_miss_rate)},
      {"exceeded", max_miss_rate >= 0.0 && rate > max_miss_rate}};
  return rate;
}

/// The processes of `names` without a ready file in `ready_dir`: the first few by name and
/// how many in all ("agent_7, agent_9 (2 of 63)").
std::string NotReady(const std::string& ready_dir, const std::vector<std::string>& names) {
  constexpr std::size_t kNamed = 8;
  std::string out;
  std::size_t missing = 0;
  std::error_code ec;
  for (const std::string& n : names) {
    if (fs::exists(ready_dir + "/" + n, ec)) continue;
    if (++missing <= kNamed) out += (out.empty() ? "" : ", ") + n;
  }
  if (missing > kNamed) out += ", ...";
  return out + " (" + std::to_string(missing) + " of " + std::to_string(names.size()) + ")";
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

/// Starts the run's Fast DDS discovery server (fast-discovery-server, server id 0, on
/// 127.0.0.1 and a port of the run's domain) when `discovery` asks for it; returns the
/// address the processes are given ("127.0.0.1:port"), or empty for simple discovery.
/// Throws std::runtime_error when a server was asked for and cannot be started.
std::string StartDiscoveryServer(const RunOptions& o, const Scenario& sc, int domain,
                                 const std::string& dir, ProcessGroup& group) {
  const bool want = o.discovery == "server" ||
                    (o.discovery == "auto" &&
                     static_cast<int>(sc.vehicles.size()) >= kDiscoveryServerFromVehicles);
  if (!want) return {};
  // Fast DDS 2.9.1's discovery server does not take part in DDS-Security: its server never
  // authenticates a client and its clients never authenticate each other, so no secure
  // endpoint would ever match (security with the discovery server came with Fast DDS 2.10;
  // docs/design.md "DDS-Security").
  if (!o.insecure) {  // --discovery server: refused before anything starts (RunDistributed)
    std::printf(
        "note: DDS-Security on: simple discovery (Fast DDS 2.9.1's discovery server "
        "does not work with DDS-Security; --insecure for one)\n");
    return {};
  }
  const std::string exe = FindOnPath("fast-discovery-server");
  if (exe.empty()) {
    if (o.discovery == "server") {
      throw std::runtime_error("fast-discovery-server is not on PATH (package fastdds-tools)");
    }
    std::printf("note: fast-discovery-server is not on PATH: simple discovery\n");
    return {};
  }
  const std::string port = std::to_string(11811 + domain);
  group.Spawn(ChildSpec{"discovery_server",
                        {exe, "-i", "0", "-l", "127.0.0.1", "-p", port},
                        dir + "/logs/discovery_server.log"});
  return "127.0.0.1:" + port;
}

}  // namespace

namespace {
std::string DomainLockPath(int d) {
  const char* tmp = std::getenv("TMPDIR");
  const std::string dir = (tmp != nullptr && *tmp != '\0') ? tmp : "/tmp";
  return dir + "/auvsim-domain-" + std::to_string(d) + ".lock";
}
std::map<int, int> g_lock_domains;  // lock fd -> the domain whose lock file it holds
}  // namespace

int AcquireDomain(int requested, int& lock_fd) {
  const auto try_lock = [&](int d) {
    const std::string path = DomainLockPath(d);
    const int fd = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd < 0) return false;
    // The holder removes the file when it releases it: a lock on a file that is no longer
    // the one at the path (removed between our open and flock) does not count.
    struct stat at_path {
    }, held{};
    if (flock(fd, LOCK_EX | LOCK_NB) != 0 || fstat(fd, &held) != 0 ||
        stat(path.c_str(), &at_path) != 0 || held.st_ino != at_path.st_ino ||
        held.st_dev != at_path.st_dev) {
      close(fd);
      return false;
    }
    lock_fd = fd;
    g_lock_domains[fd] = d;
    return true;
  };
  if (requested >= 0) return try_lock(requested) ? requested : -1;
  const int start = static_cast<int>(getpid() % 199);
  for (int i = 0; i < 199; ++i) {
    const int d = 1 + (start + i) % 199;
    if (try_lock(d)) return d;
  }
  return -1;
}

void ReleaseDomain(int lock_fd) {
  if (lock_fd < 0) return;
  if (const auto it = g_lock_domains.find(lock_fd); it != g_lock_domains.end()) {
    unlink(DomainLockPath(it->second).c_str());  // while still locked: no one else holds it
    g_lock_domains.erase(it);
  }
  close(lock_fd);
}

void AddRunCommand(CLI::App& app, RunOptions& o) {
  CLI::App* run = app.add_subcommand(
      "run",
      "Run a scenario distributed: one process per AUV over Fast DDS, the link emulator "
      "between them, the formation monitor recording");
  run->add_option("scenario", o.scenario, "Scenario file (YAML)")->required();
  run->add_option("--out", o.out, "Run directory (default runs/<timestamp>-<scenario>)");
  run->add_option("--time-scale", o.time_scale, "Sim seconds per real second (default 1)")
      ->check(CLI::Range(0.01, 1000.0));
  run->add_option("--duration", o.duration, "Sim seconds to run (default: the scenario's)")
      ->check(CLI::PositiveNumber);
  run->add_option("--domain", o.domain, "DDS domain id (default: a free one)")
      ->check(CLI::Range(0, 232));
  run->add_option("--transport", o.transport, "shm (one machine, default) | loopback | udp")
      ->check(CLI::IsMember({"shm", "loopback", "udp", "profile"}));
  run->add_option("--on-death", o.on_death,
                  "When a process dies: continue (report it, default), stop the run, or "
                  "restart it")
      ->check(CLI::IsMember({"continue", "stop", "restart"}));
  run->add_option("--startup-timeout", o.startup_timeout_s,
                  "Seconds to wait for every process to discover its peers")
      ->check(CLI::PositiveNumber);
  run->add_option("--profile", o.link_profile,
                  "Link profile (name in deploy/profiles or a file), overriding the scenario's");
  run->add_flag("--plot", o.plot, "Write the plots at the end");
  run->add_flag("--event-log", o.event_log,
                "Record every sample's fate per link (sent at, fate, reason, delivered at) in "
                "recording.sqlite, table link_events");
  run->add_flag("-q,--quiet", o.quiet, "No live status line");
  run->add_option("--max-miss-rate", o.max_miss_rate,
                  "Fail the run (exit 1) when the agents miss more than this fraction of their "
                  "deadlines (0..1; summary.json 'saturation' has the rate and the slowest agents)")
      ->check(CLI::Range(0.0, 1.0));
  run->add_option("--discovery", o.discovery,
                  "simple | server (a Fast DDS discovery server for the run, started by the "
                  "launcher) | auto (server from " +
                      std::to_string(kDiscoveryServerFromVehicles) + " vehicles on; default)")
      ->check(CLI::IsMember({"auto", "simple", "server"}));
  run->add_flag("--insecure,!--secure", o.insecure,
                "No DDS-Security: every participant on the domain may read and write every "
                "topic (a foreign DDS tool). Default --secure: a run CA, certificates and "
                "permissions per role in RUN_DIR/security");
}

int RunDistributed(const RunOptions& o) {
  // 1. Validate everything before starting anything.
  Scenario sc;
  try {
    sc = o.preloaded != nullptr ? *o.preloaded : LoadScenario(o.scenario);
  } catch (const ConfigError& e) {
    std::cerr << e.what() << '\n';
    return kExitBadInput;
  }
  if (!o.link_profile.empty()) sc.communication.link_profile = o.link_profile;
  // Distributed runs always exchange sampled positions.
  sc.communication.mode = CommunicationSpec::Mode::kSampled;
  const double duration = o.duration > 0.0 ? o.duration : sc.duration_s;
  sc.duration_s = duration;
  if (sc.metrics.transient_s >= duration) {
    const double t = 0.3 * duration;
    std::printf("note: metrics.transient_s %.1f s does not fit a %.1f s run: using %.1f s\n",
                sc.metrics.transient_s, duration, t);
    sc.metrics.transient_s = t;
  }
  if (const std::string w = CapacityWarning(sc, o.time_scale, std::thread::hardware_concurrency());
      !w.empty()) {
    std::printf("%s\n", w.c_str());
  }
  const std::string bin = ExecutableDir();
  for (const char* exe : {"auv_agent", "link_emulator", "formation_monitor"}) {
    if (access((bin + "/" + exe).c_str(), X_OK) != 0) {
      std::cerr << "auvsim run: " << bin << "/" << exe << " is missing: build it first\n";
      return kExitBadInput;
    }
  }
  const std::string dir = o.out.empty() ? DefaultRunDirectory(sc) : o.out;
  std::error_code ec;
  fs::create_directories(dir + "/logs", ec);
  if (ec) {
    std::cerr << "auvsim run: cannot create " << dir << ": " << ec.message() << '\n';
    return kExitBadInput;
  }
  // The processes read the resolved scenario, so every one runs exactly the same thing.
  const std::string scenario_file = fs::absolute(dir + "/scenario.yaml").string();
  const std::string dumped = DumpScenario(sc);
  try {  // what the processes will load must load: check it before starting any of them
    ParseScenario(dumped, scenario_file, dir);
  } catch (const ConfigError& e) {
    std::cerr << e.what() << '\n';
    return kExitBadInput;
  }
  if (!WriteAtomically(scenario_file, dumped)) {
    std::cerr << "auvsim run: cannot write " << scenario_file << '\n';
    return kExitBadInput;
  }
  if (!o.insecure && o.discovery == "server") {
    std::cerr << "auvsim run: --discovery server needs --insecure: Fast DDS 2.9.1's discovery "
                 "server does not work with DDS-Security (it came with Fast DDS 2.10)\n";
    return kExitBadInput;
  }
  // A secure shared-memory run discovers without a server and over unicast ports only: the
  // processes plus a few tools (auvsim link, observers) must fit in the ids it announces to.
  if (!o.insecure && o.transport == "shm" &&
      static_cast<int>(sc.vehicles.size()) + 8 > dds::kShmSecureMaxParticipants) {
    std::cerr << "auvsim run: " << sc.vehicles.size()
              << " vehicles: a secure run over shared memory takes at most "
              << dds::kShmSecureMaxParticipants - 8
              << " (Fast DDS 2.9.1 has no discovery server with DDS-Security); use --insecure\n";
    return kExitBadInput;
  }
  int lock_fd = -1;
  const int domain = AcquireDomain(o.domain, lock_fd);
  if (domain < 0) {
    std::cerr << "auvsim run: no free DDS domain"
              << (o.domain >= 0 ? " (domain " + std::to_string(o.domain) + " is in use)" : "")
              << '\n';
    return kExitBadInput;
  }
  // The run's certificates and permissions, made before anything starts.
  std::string security_dir;
  if (!o.insecure) {
    security_dir = fs::absolute(dir + "/security").string();
    std::vector<int> ids;
    for (const VehicleSpec& v : sc.vehicles) ids.push_back(v.id);
    if (const std::string err = CreateRunSecurity(security_dir, domain, ids); !err.empty()) {
      std::cerr << "auvsim run: " << err << '\n';
      ReleaseDomain(lock_fd);
      return kExitMiddleware;
    }
  }
  // What makes a live run findable (`auvsim link set --run DIR`): kept after the run.
  const nlohmann::json run_info = {
      {"domain", domain},
      {"pid", static_cast<long>(getpid())},
      {"transport", o.transport},
      {"time_scale", o.time_scale},
      {"scenario", scenario_file},
      {"security", security_dir.empty() ? nlohmann::json() : nlohmann::json(security_dir)}};
  WriteAtomically(dir + "/run.json", run_info.dump(2) + "\n");

  const double t_launch = MonotonicNow();
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  const std::string epoch_file = fs::absolute(dir + "/epoch").string();
  const std::string ready_dir = fs::absolute(dir + "/.ready").string();
  fs::remove(epoch_file, ec);
  fs::remove_all(ready_dir, ec);
  fs::create_directories(ready_dir, ec);
  const std::string ts = Fixed(o.time_scale);
  std::vector<std::string> common_args_extra;  // the discovery server's address, if any
  const auto common_args = [&](const std::string& exe) {
    std::vector<std::string> args{
        bin + "/" + exe, "--scenario", scenario_file,  "--domain", std::to_string(domain),
        "--epoch-file",  epoch_file,   "--time-scale", ts,         "--transport",
        o.transport};
    args.insert(args.end(), common_args_extra.begin(), common_args_extra.end());
    if (!security_dir.empty()) args.insert(args.end(), {"--security", security_dir});
    return args;
  };
  ProcessGroup group;
  std::vector<std::string> ready_names;
  try {
    const std::string server = StartDiscoveryServer(o, sc, domain, dir, group);
    if (!server.empty()) {
      common_args_extra = {"--discovery-server", server};
      std::printf("discovery server at %s\n", server.c_str());
    }
    ChildSpec emu{"link_emulator", common_args("link_emulator"), dir + "/logs/link_emulator.log"};
    emu.argv.insert(emu.argv.end(),
                    {"--ready-file", ready_dir + "/link_emulator", "--stats-out",
                     fs::absolute(dir + "/logs/link_emulator_stats.json").string()});
    if (o.event_log) emu.argv.emplace_back("--event-log");
    group.Spawn(emu);
    ready_names.emplace_back("link_emulator");
    ChildSpec mon{"formation_monitor", common_args("formation_monitor"),
                  dir + "/logs/formation_monitor.log", !o.quiet};
    mon.argv.insert(
        mon.argv.end(),
        {"--out", fs::absolute(dir).string(), "--duration", Fixed(duration, 3), "--ready-file",
         ready_dir + "/formation_monitor", "--linger", "20", "--stats-out",
         fs::absolute(dir + "/logs/formation_monitor_stats.json").string()});
    group.Spawn(mon);
    ready_names.emplace_back("formation_monitor");
    for (const VehicleSpec& v : sc.vehicles) {
      const std::string name = "auv_agent[" + std::to_string(v.id) + "]";
      ChildSpec a{name, common_args("auv_agent"),
                  dir + "/logs/auv_agent_" + std::to_string(v.id) + ".log"};
      a.argv.insert(
          a.argv.end(),
          {"--id", std::to_string(v.id), "--duration", Fixed(duration, 3), "--discovery-timeout",
           Fixed(o.startup_timeout_s, 3), "--ready-file",
           ready_dir + "/agent_" + std::to_string(v.id), "--stats-out",
           fs::absolute(dir + "/logs/agent_" + std::to_string(v.id) + "_stats.json").string()});
      group.Spawn(a);
      ready_names.push_back("agent_" + std::to_string(v.id));
    }
  } catch (const std::exception& e) {
    std::cerr << "auvsim run: " << e.what() << '\n';
    ReleaseDomain(lock_fd);
    return kExitMiddleware;
  }
  std::printf("run %s: domain %d%s, %zu processes, time scale %g, logs in %s/logs\n",
              sc.name.c_str(), domain, security_dir.empty() ? " (INSECURE)" : ", DDS-Security on",
              group.children().size(), o.time_scale, dir.c_str());
  std::fflush(stdout);

  // 2. Wait for discovery: every process reports ready once its DDS entities exist and (agents)
  // its writers and readers have matched their peers.
  bool all_ready = false;
  while (MonotonicNow() - t_launch < o.startup_timeout_s && g_signal.load() == 0) {
    all_ready = true;
    for (const std::string& n : ready_names)
      all_ready = all_ready && fs::exists(ready_dir + "/" + n, ec);
    if (all_ready) break;
    group.Poll();
    bool died = false;
    for (const Child& c : group.children()) died = died || !c.running;
    if (died) break;
    SleepSeconds(0.02);
  }
  const double t_ready = MonotonicNow() - t_launch;
  int rc = kExitOk;
  std::vector<std::string> reasons;
  if (!all_ready) {
    for (const Child& c : group.children()) {
      if (!c.running) reasons.push_back(c.spec.name + " " + c.Describe() + " during start-up");
    }
    if (reasons.empty() && g_signal.load() == 0) {
      reasons.push_back("discovery did not complete within " + Fixed(o.startup_timeout_s, 0) +
                        " s; not ready: " + NotReady(ready_dir, ready_names));
    }
    if (g_signal.load() != 0) reasons.push_back("interrupted during start-up");
    rc = kExitMiddleware;
    for (const Child& c : group.children()) {
      if (c.exit_code == kExitBadInput) rc = kExitBadInput;
    }
  } else {
    // 3. The shared epoch, a little in the future so everyone starts stepping together.
    group.NoteShmSegments();
    const double epoch = UnixNow() + 0.5;
    WriteAtomically(epoch_file, Fixed(epoch, 6) + "\n");
    std::printf("all %zu processes ready after %.2f s; t = 0 at epoch %.3f\n",
                group.children().size(), t_ready, epoch);
    std::fflush(stdout);

    // 4. Supervise until the agents finish (duration) or a stop is requested.
    const auto is_agent = [](const Child& c) { return c.spec.name.rfind("auv_agent", 0) == 0; };
    bool stop_run = false;
    double next_sample = MonotonicNow();
    double next_progress = MonotonicNow();
    while (!stop_run) {
      if (o.on_progress && MonotonicNow() >= next_progress) {
        next_progress += 1.0;
        o.on_progress((UnixNow() - epoch) * o.time_scale, duration);
      }
      // Resource use of every process, every 2 s: memory growth and CPU per process.
      if (MonotonicNow() >= next_sample) {
        next_sample += 2.0;
        group.NoteShmSegments();
        const double t_sim = (UnixNow() - epoch) * o.time_scale;
        for (Child& c : group.children()) {
          if (!c.running) continue;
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
      if (g_signal.load() != 0) {
        reasons.push_back(std::string("stopped by ") + strsignal(g_signal.load()));
        break;
      }
      for (std::size_t i : group.Poll()) {
        Child& c = group.children()[i];
        const double t_sim = (UnixNow() - epoch) * o.time_scale;
        if (!c.Failed()) continue;
        const std::string what = c.spec.name + " (pid " + std::to_string(c.pid) + ") " +
                                 c.Describe() + " at t = " + Fixed(t_sim, 1) + " s";
        std::fprintf(stderr, "\nauvsim run: %s\n", what.c_str());
        reasons.push_back(what);
        if (o.on_death == "stop") {
          stop_run = true;
        } else if (o.on_death == "restart" && is_agent(c)) {
          std::fprintf(stderr, "auvsim run: restarting %s\n", c.spec.name.c_str());
          group.Respawn(i);
        }
      }
      bool agents_running = false;
      for (const Child& c : group.children())
        agents_running = agents_running || (c.running && is_agent(c));
      if (!agents_running) break;
      SleepSeconds(0.05);
    }
    // 5. Orderly stop: agents, then the emulator (it publishes its final counters and event
    // log and waits until the monitor has them), then the monitor, which after its duration
    // keeps recording until told (--linger) and then writes the run directory.
    const auto is_monitor = [](const Child& c) { return c.spec.name == "formation_monitor"; };
    const auto is_emulator = [](const Child& c) { return c.spec.name == "link_emulator"; };
    group.SignalIf(SIGTERM, is_agent);
    group.WaitFor(is_agent, 5.0);
    group.SignalIf(SIGTERM, is_emulator);
    group.WaitFor(is_emulator, 5.0);
    group.SignalIf(SIGTERM, is_monitor);
    group.WaitFor(is_monitor, 15.0);
  }
  // The discovery server last; SIGINT is its orderly stop (it removes its shared memory).
  const auto is_server = [](const Child& c) { return c.spec.name == "discovery_server"; };
  group.SignalIf(SIGINT, is_server);
  group.WaitFor(is_server, 5.0);
  group.SignalIf(SIGTERM, [](const Child&) { return true; });
  if (!group.WaitFor([](const Child&) { return true; }, 10.0)) {
    group.SignalIf(SIGKILL, [](const Child&) { return true; });
    group.WaitFor([](const Child&) { return true; }, 5.0);
  }
  for (const Child& c : group.children()) {
    if (c.Failed() && rc == kExitOk) rc = kExitRunFailed;
  }
  // What killed children left in /dev/shm (a clean exit leaves nothing).
  if (const std::size_t n = group.CleanShm(domain); n > 0) {
    std::printf("removed %zu shared-memory file(s) left by killed processes\n", n);
  }
  if (!reasons.empty() && rc == kExitOk) rc = kExitRunFailed;

  // 6. Record how every process ended, in summary.json (written by the monitor).
  const std::string summary_path = dir + "/summary.json";
  nlohmann::json summary = nlohmann::json::object();
  if (std::ifstream f(summary_path); f) {
    try {
      f >> summary;
    } catch (const std::exception&) {
      summary = nlohmann::json::object();
    }
  }
  nlohmann::json procs = nlohmann::json::array();
  for (const Child& c : group.children()) {
    procs.push_back({{"name", c.spec.name},
                     {"status", c.Describe()},
                     {"failed", c.Failed()},
                     {"restarts", c.restarts},
                     {"cpu_s", c.cpu_s},
                     {"rss_kb",
                      {{"first", c.rss_first_kb},
                       {"last", c.rss_last_kb},
                       {"max", c.rss_max_kb},
                       {"first_t", c.rss_first_t},
                       {"last_t", c.rss_last_t},
                       {"growth_kb_per_sim_hour", c.RssGrowthKbPerSimHour()},
                       {"growth_method", "least-squares slope over the second half of the run"}}}});
  }
  summary["processes"] = procs;
  AddRejections(dir, group.children(), summary);
  if (!reasons.empty()) summary["complete"] = false;  // a saturated run is complete, but failed
  const double miss_rate = AddSaturation(dir, group.children(), o.max_miss_rate, summary);
  {
    std::vector<int> ids;
    for (const VehicleSpec& v : sc.vehicles) ids.push_back(v.id);
    summary["truth"] = TruthAccounting(CountTruth(dir, ids));
  }
  if (o.max_miss_rate >= 0.0 && miss_rate > o.max_miss_rate) {
    reasons.push_back("deadline-miss rate " + Fixed(miss_rate * 100.0, 3) + " % above the limit " +
                      Fixed(o.max_miss_rate * 100.0, 3) + " % (--max-miss-rate)");
    if (rc == kExitOk) rc = kExitRunFailed;
  }
  summary["launcher"] = {
      {"domain", domain},       {"time_scale", o.time_scale},      {"startup_s", t_ready},
      {"on_death", o.on_death}, {"secure", !security_dir.empty()}, {"problems", reasons}};
  WriteAtomically(summary_path, summary.dump(2) + "\n");
  fs::remove_all(ready_dir, ec);
  ReleaseDomain(lock_fd);

  if (o.plot && fs::exists(dir + "/trajectory.csv", ec)) MakePlots(dir, o.quiet);
  std::printf("\nrun directory: %s\n", dir.c_str());
  for (const Child& c : group.children()) {
    if (c.Failed()) std::printf("  %s: %s\n", c.spec.name.c_str(), c.Describe().c_str());
  }
  std::printf("deadline misses: %.3f %% over all agents\n", miss_rate * 100.0);
  for (const std::string& r : reasons) std::printf("problem: %s\n", r.c_str());
  std::printf("%s\n", rc == kExitOk ? "run completed" : "run FAILED");
  return rc;
}

}  // namespace auvsim::cli
