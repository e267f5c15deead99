// formation_monitor: records the run durably and shows the formation error live.
//   formation_monitor --domain N --scenario FILE [--epoch UNIX_S] [--time-scale X]
//                     [--out DIR] [--duration S] [--transport profile|shm|loopback|udp]
//                     [--participant-profile NAME] [--linger S] [--view PORT [--view-address A]]
// Writes DIR/recording.sqlite while running (WAL, committed at least every second), then the
// run directory (trajectory.csv, summary.json, scenario.yaml) through WriteRunDirectory.
// Prints once per second: t=…s leader_err=…m worst_pair=…m (id) delivery=…% overruns=…
// misses=…% (slowest id: …%), the deadline-miss rate over all agents and the worst agent's.
// Events recorded (common/base/run_record.hpp RunEvent): every link_command seen (kind
// link_command: selector, profile name as the profile reader reads it, start, end, issuer;
// link_command_refused when the emulator will refuse it: dds::PlanLinkCommand, its own reading,
// says so and why) and every change of a link's reported profile (kind link_profile: link,
// from, to, at the report's time).
// With --view, serves the live view (view/live.hpp: the page and the Foxglove WebSocket protocol)
// on ADDRESS:PORT and writes its address to DIR/view.json; the view only reads what is recorded.
// The options every run process takes (runtime/process_cli.hpp) and its own; the node
// (monitor/monitor_node.hpp) does the rest.
// Exit status: 0 ok, 1 run directory not written, 2 configuration error (also: the view cannot
// listen), 3 middleware error.
#include <spdlog/cfg/env.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <memory>

#include "idl/bridge/participant.hpp"
#include "monitor/monitor_node.hpp"
#include "runtime/exit_status.hpp"
#include "runtime/process_cli.hpp"
#include "runtime/signals.hpp"

int main(int argc, char** argv) {
  auto log = spdlog::stderr_color_mt("formation_monitor");
  spdlog::set_default_logger(log);
  spdlog::cfg::load_env_levels();

  CLI::App app{"formation_monitor: records the run and shows the formation error"};
  auvsim::MonitorOptions o;
  auvsim::AddProcessOptions(app, o.cli);
  app.add_option("--out", o.out_dir, "run directory (default runs/<timestamp>-<scenario>)");
  app.add_option("--duration", o.duration,
                 "stop at this sim time (s); default the scenario's duration, 0 = never");
  app.add_option("--linger", o.linger_s,
                 "after the duration, keep recording until SIGTERM for at most this many wall "
                 "seconds (the launcher stops the emulator first, so its final counters and "
                 "event log are recorded)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--view", o.view_port,
                 "serve the live view (page and Foxglove WebSocket) on this TCP port (0: any "
                 "free port; the one taken is in DIR/view.json)")
      ->check(CLI::Range(0, 65535));
  app.add_option("--view-address", o.view_address,
                 "address the live view listens on (default 127.0.0.1: this machine only)");
  if (const auto rc = auvsim::ParseProcessArgs(app, argc, argv, auvsim::kExitBadInput)) {
    return *rc;
  }

  std::atomic<bool>& stop = auvsim::InstallStopSignals();

  std::unique_ptr<auvsim::MonitorNode> node;
  try {
    node = std::make_unique<auvsim::MonitorNode>(o, stop, log);
  } catch (const auvsim::MonitorSetupError& e) {
    log->error("{}", e.what());
    return auvsim::kExitBadInput;
  } catch (const auvsim::dds::MiddlewareError& e) {
    log->error("middleware: {}", e.what());
    return auvsim::kExitMiddleware;
  }
  // Stopped before the epoch: nothing was recorded, so no run directory either.
  if (!node->WaitForEpoch()) return stop.load() ? auvsim::kExitOk : auvsim::kExitMiddleware;
  return node->Run();
}
