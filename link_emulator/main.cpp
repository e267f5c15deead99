// link_emulator: the emulated acoustic channel between the agents (DESIGN.md).
//   link_emulator --domain N --scenario FILE [--epoch UNIX_S] [--time-scale X]
//                 [--transport profile|shm|loopback|udp] [--participant-profile NAME]
//                 [--event-log]
// Every directed link runs the scenario's link profile (communication.link_profile: a name in
// $AUVSIM_PROFILES_DIR, deploy/profiles or the build's share/auvsim/profiles, or a path) in a
// ChannelLink seeded like the in-process engine's, switched by the scenario's link_schedule
// and by link_command.
// Exit status: 0 ok, 2 configuration error, 3 middleware error.
#include <spdlog/cfg/env.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <exception>
#include <filesystem>
#include <memory>
#include <string>
#include <system_error>

#include "common/channel_link.hpp"
#include "common/config.hpp"
#include "common/link_schedule.hpp"
#include "idl/bridge/participant.hpp"
#include "idl/bridge/sim_clock.hpp"
#include "idl/bridge/startup.hpp"
#include "link_emulator/emulator_node.hpp"

namespace {

constexpr int kExitConfig = 2;
constexpr int kExitMiddleware = 3;

std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free);

extern "C" void OnSignal(int /*sig*/) { g_stop.store(true); }

void InstallSignalHandlers() {
  struct sigaction sa {};
  sa.sa_handler = OnSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

double UnixNow() { return auvsim::SimClock(0.0, 1.0).Now(); }

/// The build's shared profiles (build/share/auvsim/profiles, next to build/bin), or empty.
std::string SharedProfilesDir() {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return {};
  const fs::path dir = exe.parent_path() / ".." / "share" / "auvsim" / "profiles";
  return fs::is_directory(dir, ec) ? fs::weakly_canonical(dir, ec).string() : std::string();
}

}  // namespace

int main(int argc, char** argv) {
  auto log = spdlog::stderr_color_mt("link_emulator");
  spdlog::set_default_logger(log);
  spdlog::cfg::load_env_levels();

  CLI::App app{"link_emulator: the emulated channel between the agents"};
  int domain = 0;
  double epoch = -1.0;
  double time_scale = 1.0;
  std::string scenario_path;
  std::string transport_name = "profile";
  std::string profile;
  std::string ready_file, epoch_file;
  bool event_log = false;
  app.add_option("--domain", domain, "DDS domain id of this run")
      ->required()
      ->check(CLI::Range(0, 232));
  app.add_option("--epoch", epoch, "UNIX time (s) of sim time 0 (default: now)");
  app.add_option("--time-scale", time_scale, "sim seconds per real second")
      ->check(CLI::PositiveNumber);
  app.add_option("--scenario", scenario_path, "scenario file")->required();
  app.add_option("--transport", transport_name, "profile | shm | loopback | udp")
      ->check(CLI::IsMember({"profile", "shm", "loopback", "udp"}));
  app.add_option("--participant-profile", profile,
                 "participant profile name in FASTRTPS_DEFAULT_PROFILES_FILE");
  app.add_option("--ready-file", ready_file, "create this file once the DDS entities exist");
  app.add_option("--epoch-file", epoch_file,
                 "wait for this file and read the epoch from it (the launcher's handshake)");
  app.add_flag("--event-log", event_log,
               "publish every sample's fate on link_events (the monitor records it)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitConfig;
  }

  auvsim::Scenario scenario;
  try {
    scenario = auvsim::LoadScenario(scenario_path);
  } catch (const std::exception& e) {
    log->error("{}", e.what());
    return kExitConfig;
  }
  // The channel of every link, as in the in-process engine: same profile, same per-link seeds
  // (LinkSeed(seed, src, dst)), so the same inputs give the same fates.
  auvsim::channel::LinkProfile base_profile;
  try {
    base_profile = auvsim::LoadScenarioProfile(scenario, SharedProfilesDir());
  } catch (const std::exception& e) {
    log->error("link profile: {}", e.what());
    return kExitConfig;
  }
  const std::uint64_t seed = scenario.seed;
  const auvsim::LinkFactory make_link = [base_profile, seed](int src, int dst) {
    return std::unique_ptr<auvsim::Link>(
        std::make_unique<auvsim::ChannelLink>(base_profile, seed, src, dst));
  };
  if (epoch < 0.0) epoch = UnixNow();
  auvsim::SimClock clock(epoch, time_scale);  // re-epoched below under the launcher

  InstallSignalHandlers();
  try {
    auvsim::EmulatorOptions options;
    options.participant.domain = domain;
    options.participant.name = "link_emulator";
    options.participant.transport = auvsim::dds::ParseTransport(transport_name);
    options.participant.profile = profile;
    options.base_profile = base_profile;
    options.profile_dirs = auvsim::ProfileSearchDirs(scenario_path);
    options.event_log = event_log;
    auvsim::EmulatorNode node(options, scenario, clock, make_link, log);
    if (event_log && !node.WaitForEventLogReader(20.0, g_stop) && !g_stop.load()) {
      log->warn(
          "event log: no link_events reader after 20 s; events go unrecorded until one "
          "matches");
    }
    auvsim::TouchReadyFile(ready_file);
    if (!epoch_file.empty()) {
      if (!auvsim::WaitForEpochFile(epoch_file, g_stop, 120.0, epoch)) {
        if (g_stop.load()) return 0;
        log->error("no epoch in {}", epoch_file);
        return kExitMiddleware;
      }
      clock.Reset(epoch, time_scale);
    }
    log->info("scenario '{}', domain {}, epoch {:.3f}, time scale {}, transport {}", scenario.name,
              domain, epoch, time_scale, transport_name);
    node.Run(g_stop);
    log->info("stopping");
  } catch (const auvsim::dds::MiddlewareError& e) {
    log->error("middleware: {}", e.what());
    return kExitMiddleware;
  } catch (const std::exception& e) {
    log->error("{}", e.what());
    return kExitMiddleware;
  }
  log->info("stopped");
  return 0;
}
