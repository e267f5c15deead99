// auv_agent --scenario FILE --id N --domain D [--epoch UNIX_S] [--time-scale X] [...]
// One AUV as one process: the options every run process takes (runtime/process_cli.hpp) and its
// own. Exit (runtime/exit_status.hpp): 0 done, 1 diverged, 2 bad input, 3 middleware error.
#include <spdlog/cfg/env.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <ctime>
#include <iostream>

#include "agents/agent_node.hpp"
#include "common/config.hpp"
#include "runtime/exit_status.hpp"
#include "runtime/process_cli.hpp"
#include "runtime/signals.hpp"

namespace {

/// The agent's options out of the common process options and its own.
auvsim::AgentOptions ToAgentOptions(const auvsim::ProcessCli& cli, auvsim::AgentOptions o) {
  o.scenario_path = cli.scenario_path;
  o.domain = cli.domain;
  o.epoch = cli.epoch >= 0.0 ? cli.epoch : static_cast<double>(std::time(nullptr));
  o.time_scale = cli.time_scale;
  o.transport = auvsim::dds::ParseTransport(cli.transport);
  o.participant_profile = cli.participant_profile;
  o.discovery_server = cli.discovery_server;
  o.stats_out = cli.stats_out;
  o.ready_file = cli.ready_file;
  o.epoch_file = cli.epoch_file;
  o.security_dir = cli.security_dir;
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"auv_agent: one AUV (6-DOF plant + controller) as a DDS process"};
  auvsim::ProcessCli cli;
  cli.transport = "shm";
  auvsim::AgentOptions own;
  auvsim::AddProcessOptions(app, cli);
  app.add_option("--id", own.id, "vehicle id in the scenario")->required();
  app.add_option("--duration", own.duration_s, "stop at this sim time (default: the scenario's)");
  app.add_option("--discovery-timeout", own.discovery_timeout_s,
                 "seconds to wait for the peers to match (default 30)")
      ->check(CLI::PositiveNumber);
  if (const auto rc = auvsim::ParseProcessArgs(app, argc, argv, auvsim::kExitBadInput)) return *rc;
  const auvsim::AgentOptions o = ToAgentOptions(cli, own);

  auto logger = spdlog::default_logger()->clone("auv_agent[" + std::to_string(o.id) + "]");
  spdlog::set_default_logger(logger);
  spdlog::cfg::load_env_levels();
  std::atomic<bool>& stop = auvsim::InstallStopSignals();

  std::unique_ptr<auvsim::AgentNode> node;
  try {
    node = std::make_unique<auvsim::AgentNode>(o, stop);
  } catch (const auvsim::ConfigError& e) {
    std::cerr << e.what() << '\n';
    return auvsim::kExitBadInput;
  } catch (const auvsim::dds::MiddlewareError& e) {
    spdlog::critical("middleware: {}", e.what());
    return auvsim::kExitMiddleware;
  } catch (const std::exception& e) {
    spdlog::critical("{}", e.what());
    return auvsim::kExitBadInput;
  }
  if (!node->WaitForPeers()) {
    if (stop.load()) return auvsim::kExitOk;
    spdlog::critical("discovery timed out: the link emulator or monitor is not there");
    return auvsim::kExitMiddleware;
  }
  if (!node->WaitForEpoch()) {
    if (stop.load()) return auvsim::kExitOk;
    spdlog::critical("no epoch received from {}", o.epoch_file);
    return auvsim::kExitMiddleware;
  }
  const int rc = node->Run();
  node.reset();
  return rc;
}
