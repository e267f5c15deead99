// auv_agent --scenario FILE --id N --domain D --epoch UNIX_S [--time-scale X]
// One AUV as one process. Exit: 0 done, 1 diverged, 2 bad input, 3 middleware error.
#include <spdlog/cfg/env.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <ctime>
#include <iostream>

#include "agents/agent_node.hpp"
#include "common/config.hpp"

namespace {
std::atomic<bool> g_stop{false};
void OnSignal(int /*sig*/) { g_stop.store(true); }
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"auv_agent: one AUV (6-DOF plant + controller) as a DDS process"};
  auvsim::AgentOptions o;
  std::string transport = "shm";
  o.epoch = static_cast<double>(std::time(nullptr));
  app.add_option("--scenario", o.scenario_path, "scenario file")->required();
  app.add_option("--id", o.id, "vehicle id in the scenario")->required();
  app.add_option("--domain", o.domain, "DDS domain id of this run")
      ->required()
      ->check(CLI::Range(0, 232));
  app.add_option("--epoch", o.epoch, "UNIX time (s) of sim time 0 (default: now)");
  app.add_option("--time-scale", o.time_scale, "sim seconds per real second")
      ->check(CLI::PositiveNumber);
  app.add_option("--duration", o.duration_s, "stop at this sim time (default: the scenario's)");
  app.add_option("--transport", transport, "profile | shm | loopback | udp");
  app.add_option("--stats-out", o.stats_out, "write loop statistics (JSON) here at exit");
  app.add_option("--discovery-timeout", o.discovery_timeout_s,
                 "seconds to wait for the peers to match (default 30)")
      ->check(CLI::PositiveNumber);
  app.add_option("--discovery-server", o.discovery_server,
                 "discover through the Fast DDS discovery server at IPv4:port");
  app.add_option("--ready-file", o.ready_file, "create this file once DDS peers have matched");
  app.add_option("--epoch-file", o.epoch_file,
                 "wait for this file and read the epoch from it (instead of --epoch)");
  app.add_option("--security", o.security_dir,
                 "the run's DDS-Security directory (certificates, governance, permissions)");
  try {
    app.parse(argc, argv);
    o.transport = auvsim::dds::ParseTransport(transport);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  } catch (const std::exception& e) {
    std::cerr << "auv_agent: " << e.what() << '\n';
    return 2;
  }
  auto logger = spdlog::default_logger()->clone("auv_agent[" + std::to_string(o.id) + "]");
  spdlog::set_default_logger(logger);
  spdlog::cfg::load_env_levels();
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);

  std::unique_ptr<auvsim::AgentNode> node;
  try {
    node = std::make_unique<auvsim::AgentNode>(o, g_stop);
  } catch (const auvsim::ConfigError& e) {
    std::cerr << e.what() << '\n';
    return 2;
  } catch (const auvsim::dds::MiddlewareError& e) {
    spdlog::critical("middleware: {}", e.what());
    return 3;
  } catch (const std::exception& e) {
    spdlog::critical("{}", e.what());
    return 2;
  }
  if (!node->WaitForPeers()) {
    if (g_stop.load()) return 0;
    spdlog::critical("discovery timed out: the link emulator or monitor is not there");
    return 3;
  }
  if (!node->WaitForEpoch()) {
    if (g_stop.load()) return 0;
    spdlog::critical("no epoch received from {}", o.epoch_file);
    return 3;
  }
  const int rc = node->Run();
  node.reset();
  return rc;
}
