// auv_agent --scenario FILE --id N --domain D [--epoch UNIX_S] [--time-scale X] [...]
// One AUV as one process: the options every run process takes (runtime/process_cli.hpp) and its
// own. Exit (runtime/exit_status.hpp): 0 done, 1 diverged, 2 bad input, 3 middleware error.
#include <spdlog/cfg/env.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <ctime>
#include <iostream>

#include "agents/agent_node.hpp"
#include "common/config/config.hpp"
#include "runtime/exit_status.hpp"
#include "runtime/process_cli.hpp"
#include "runtime/signals.hpp"

int main(int argc, char** argv) {
  CLI::App app{"auv_agent: one AUV (6-DOF plant + controller) as a DDS process"};
  auvsim::AgentOptions o;
  o.cli.transport = "shm";
  auvsim::AddProcessOptions(app, o.cli);
  app.add_option("--id", o.id, "vehicle id in the scenario")->required();
  app.add_option("--duration", o.duration_s, "stop at this sim time (default: the scenario's)");
  app.add_option("--discovery-timeout", o.discovery_timeout_s,
                 "seconds to wait for the peers to match (default 30)")
      ->check(CLI::PositiveNumber);
  if (const auto rc = auvsim::ParseProcessArgs(app, argc, argv, auvsim::kExitBadInput)) return *rc;
  if (o.cli.epoch < 0.0) o.cli.epoch = static_cast<double>(std::time(nullptr));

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
    spdlog::critical("no epoch received from {}", o.cli.epoch_file);
    return auvsim::kExitMiddleware;
  }
  const int rc = node->Run();
  node.reset();
  return rc;
}
