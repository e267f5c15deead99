// link_emulator: the emulated acoustic channel between the agents (docs/design.md).
//   link_emulator --domain N --scenario FILE [--epoch UNIX_S] [--time-scale X]
//                 [--transport profile|shm|loopback|udp] [--participant-profile NAME]
//                 [--event-log] [--rx-group ID/VEHICLES/PEERS ...]
// Every directed link runs the scenario's link profile (communication.link_profile: a name in
// $AUVSIM_PROFILES_DIR, deploy/profiles or the build's share/auvsim/profiles, or a path) in a
// ChannelLink seeded like the in-process engine's, switched by the scenario's link_schedule
// and by link_command. A profile with a `medium:` block runs one shared acoustic medium for
// every vehicle instead (common/channel/medium_channel.hpp); common/channel/formation_channel.hpp
// makes either. Exit status: 0 ok, 2 configuration error, 3 middleware error.
#include <spdlog/cfg/env.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <exception>
#include <filesystem>
#include <memory>
#include <set>
#include <string>
#include <system_error>

#include "common/channel/channel_link.hpp"
#include "common/channel/link_schedule.hpp"
#include "common/config/config.hpp"
#include "idl/bridge/participant.hpp"
#include "link_emulator/emulator_node.hpp"
#include "runtime/exit_status.hpp"
#include "runtime/process_cli.hpp"
#include "runtime/signals.hpp"
#include "runtime/sim_clock.hpp"
#include "runtime/startup.hpp"

namespace {

constexpr int kExitConfig = auvsim::kExitBadInput;
using auvsim::kExitMiddleware;

double UnixNow() { return auvsim::SimClock(0.0, 1.0).Now(); }

}  // namespace

int main(int argc, char** argv) {
  auto log = spdlog::stderr_color_mt("link_emulator");
  spdlog::set_default_logger(log);
  spdlog::cfg::load_env_levels();

  CLI::App app{"link_emulator: the emulated channel between the agents"};
  auvsim::ProcessCli cli;
  bool event_log = false;
  auvsim::AddProcessOptions(app, cli);
  app.add_flag("--event-log", event_log,
               "publish every sample's fate on link_events (the monitor records it)");
  std::vector<auvsim::RxGroup> rx_groups;
  app.add_option_function<std::vector<std::string>>(
      "--rx-group",
      [&rx_groups](const std::vector<std::string>& items) {
        for (const std::string& item : items) rx_groups.push_back(auvsim::ParseRxGroup(item));
      },
      "ID/VEHICLES/PEERS, repeatable: the position_rx writers of VEHICLES (e.g. 2-26) on a "
      "participant of their own, with participant id ID, announced to the participant ids "
      "PEERS (their agents'); secure shared memory (the launcher gives it to large runs)");
  if (const auto rc = auvsim::ParseProcessArgs(app, argc, argv, kExitConfig)) return *rc;

  auvsim::Scenario scenario;
  try {
    scenario = auvsim::LoadScenario(cli.scenario_path);
  } catch (const std::exception& e) {
    log->error("{}", e.what());
    return kExitConfig;
  }
  // The channel of every link, as in the in-process engine: same profile, same per-link seeds
  // (LinkSeed(seed, src, dst)), so the same inputs give the same fates.
  auvsim::channel::LinkProfile base_profile;
  try {
    base_profile = auvsim::LoadScenarioProfile(scenario);
  } catch (const std::exception& e) {
    log->error("link profile: {}", e.what());
    return kExitConfig;
  }
  {  // Each --rx-group vehicle a vehicle of the scenario, in one group only.
    std::set<int> grouped;
    for (const auvsim::RxGroup& g : rx_groups) {
      for (const int v : g.vehicles) {
        const bool known = scenario.Find(v) != nullptr;
        if (!known || !grouped.insert(v).second) {
          log->error("--rx-group {}: vehicle {} {}", auvsim::FormatRxGroup(g), v,
                     known ? "is in an earlier group too" : "is not in the scenario");
          return kExitConfig;
        }
      }
    }
  }
  if (cli.epoch < 0.0) cli.epoch = UnixNow();
  auvsim::SimClock clock(cli.epoch, cli.time_scale);  // re-epoched below under the launcher

  std::atomic<bool>& g_stop = auvsim::InstallStopSignals();
  try {
    auvsim::EmulatorOptions options;
    options.participant = auvsim::ParticipantFromCli(cli, "link_emulator", "link_emulator");
    options.participant.hub = true;  // every agent's position_tx comes in here
    options.base_profile = base_profile;
    options.profile_dirs = auvsim::ProfileSearchDirs(cli.scenario_path);
    options.event_log = event_log;
    options.rx_groups = rx_groups;
    auvsim::EmulatorNode node(options, scenario, clock, log);
    if (event_log && !node.WaitForEventLogReader(20.0, g_stop) && !g_stop.load()) {
      log->warn(
          "event log: no link_events reader after 20 s; events go unrecorded until one "
          "matches");
    }
    auvsim::TouchReadyFile(cli.ready_file);
    if (!cli.epoch_file.empty()) {
      if (!auvsim::WaitForEpochFile(cli.epoch_file, g_stop, cli.epoch_timeout_s, cli.epoch)) {
        if (g_stop.load()) return 0;
        log->error("no epoch in {}", cli.epoch_file);
        return kExitMiddleware;
      }
      clock.Reset(cli.epoch, cli.time_scale);
    }
    log->info("scenario '{}', domain {}, epoch {:.3f}, time scale {}, transport {}", scenario.name,
              cli.domain, cli.epoch, cli.time_scale, cli.transport);
    node.Run(g_stop);
    node.rejections().WriteJson(cli.stats_out);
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
