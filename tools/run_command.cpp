// `auvsim run SCENARIO`: its command line (the DDS domain a run takes is launcher/run_domain.cpp);
// the launcher itself
// (validate, spawn, wait for ready, supervise, stop, summary) is launcher/run_launcher.cpp.
#include "tools/run_command.hpp"

#include <string>

#include "launcher/run_launcher.hpp"
#include "tools/view_command.hpp"

namespace auvsim::cli {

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
                  "Seconds to wait for every process to discover its peers (default: 30, and "
                  "more for a large or secure run: docs/design.md \"DDS-Security\")")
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
  run->add_option("--hosts", o.hosts_file,
                  "Hosts file (YAML, deploy/hosts/example.yaml): the machines the processes run "
                  "on and the command that starts one there; needs --transport udp");
  run->add_flag("--insecure,!--secure", o.insecure,
                "No DDS-Security: every participant on the domain may read and write every "
                "topic (a foreign DDS tool). Default --secure: a run CA, certificates and "
                "permissions per role in RUN_DIR/security");
  run->add_option("--view", o.view_port,
                  "Serve the live view on this port (default " + std::to_string(kDefaultViewPort) +
                      "; 0: any free port, in RUN_DIR/view.json): a page at http://ADDRESS:PORT/ "
                      "and the Foxglove WebSocket protocol, read-only")
      ->expected(0, 1)
      ->default_str(std::to_string(kDefaultViewPort))
      ->check(ViewPortCheck());
  run->add_option("--view-address", o.view_address,
                  "Address the live view listens on (default 127.0.0.1: this machine only)");
}

int RunDistributed(const RunOptions& o) { return RunLauncher(o).Run(); }

}  // namespace auvsim::cli
