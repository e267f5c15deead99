// What `auvsim run` and the distributed soak ask of the launcher (launcher/run_launcher.hpp):
// one run of a scenario, each vehicle a process, with the link emulator and the monitor.
#pragma once

#include <functional>
#include <string>

#include "common/model/scenario.hpp"
#include "launcher/run_domain.hpp"

namespace auvsim::cli {

struct RunOptions {
  std::string scenario;
  std::string out;
  double time_scale = 1.0;
  double duration = -1.0;  // < 0: the scenario's
  int domain = -1;         // < 0: allocate a free one
  std::string transport = "shm";
  std::string on_death = "continue";  // continue | stop | restart
  double startup_timeout_s = -1.0;    // < 0: StartupTimeoutS of the run's size and security
  std::string link_profile;           // overrides the scenario's communication.link_profile
  bool plot = false;
  bool event_log = false;  // the emulator's per-sample event log, recorded by the monitor
  bool quiet = false;
  // Deadline-miss rate (0..1) over all agents beyond which the run fails (exit 1); < 0: none.
  double max_miss_rate = -1.0;
  // Discovery: "simple" (every participant announces itself to every other), "server" (the
  // launcher starts fast-discovery-server for the run and every process is its client), or
  // "auto" (server from kDiscoveryServerFromVehicles vehicles on).
  std::string discovery = "auto";
  // No DDS-Security (launcher/run_security.hpp): any participant on the domain can read and write
  // every topic (a foreign tool such as a Cyclone DDS subscriber). Off unless --insecure.
  bool insecure = false;
  // Several hosts (launcher/run_hosts.hpp): each process runs through its host's command; empty:
  // every process on this machine.
  std::string hosts_file;
  // The live view (tools/view_command.hpp, docs/view/README.md), served by the monitor: its TCP
  // port (< 0: none, 0: any free port) and address.
  int view_port = -1;
  std::string view_address = "127.0.0.1";
  // Called about once a second while the run goes (sim time, planned duration).
  std::function<void(double t_sim, double duration)> on_progress;
  // If set, run this scenario instead of loading `scenario` (the soak adds its schedule).
  const Scenario* preloaded = nullptr;
};

inline constexpr int kDiscoveryServerFromVehicles = 16;

}  // namespace auvsim::cli
