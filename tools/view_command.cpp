#include "tools/view_command.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <thread>

#include "launcher/programs.hpp"
#include "runtime/signals.hpp"
#include "view/channels.hpp"
#include "view/live.hpp"
#include "view/replay.hpp"
#include "view/server.hpp"

namespace auvsim::cli {

CLI::Validator ViewPortCheck() {
  return CLI::Validator(
      [](std::string& value) -> std::string {
        int port = -1;
        std::size_t used = 0;
        try {
          port = std::stoi(value, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used == 0 || used != value.size() || port < 0 || port > 65535) {
          return "the view's port is a number 0..65535 (0: any free port), not '" + value + "'";
        }
        return {};
      },
      "PORT");
}

void AddViewCommand(CLI::App& app, ViewOptions& o) {
  CLI::App* view = app.add_subcommand(
      "view",
      "Replay a finished run (RUN_DIR/recording.sqlite) on the live view's page and over the "
      "Foxglove WebSocket protocol, each client with its own play / pause / seek; Ctrl-C stops");
  view->add_option("run_dir", o.run_dir, "Run directory of a distributed run")->required();
  view->add_option("--speed", o.speed, "Sim seconds per wall second to start with (default 1)")
      ->check(CLI::Range(view::ReplaySource::kMinSpeed, view::ReplaySource::kMaxSpeed));
  view->add_option("--port", o.port, "TCP port (default 8765; 0: any free port)")
      ->check(ViewPortCheck());
  view->add_option("--address", o.address,
                   "Address to listen on (default 127.0.0.1: this machine only)");
}

int RunViewCommand(const ViewOptions& o) {
  auto log = spdlog::stderr_color_mt("auvsim view");
  std::shared_ptr<const view::ReplayData> data;
  try {
    data = view::LoadReplay(o.run_dir);
  } catch (const view::ViewError& e) {
    std::cerr << "auvsim view: " << e.what() << '\n';
    return kExitBadInput;
  }
  view::ServerOptions so;
  so.address = o.address;
  so.port = o.port;
  so.name = "auvsim replay: " + data->config.scenario;
  so.metadata = {{"mode", "replay"},
                 {"scenario", data->config.scenario},
                 {"run_dir", o.run_dir},
                 {"complete", data->complete ? "1" : "0"},
                 {"t_start", std::to_string(data->t_start)},
                 {"t_end", std::to_string(data->t_end)}};
  so.channels = view::ViewChannels(true);
  const double speed = o.speed;
  so.per_client = [data, speed] { return std::make_unique<view::ReplaySource>(data, speed); };
  std::unique_ptr<view::ViewServer> server;
  try {
    so.files = view::LoadPage(view::FindPageDir());
    server = std::make_unique<view::ViewServer>(std::move(so), log);
  } catch (const view::ViewError& e) {
    std::cerr << "auvsim view: " << e.what() << '\n';
    return kExitBadInput;
  }
  std::printf("replay of %s (%s, t = %.1f .. %.1f s%s); Ctrl-C stops\n", o.run_dir.c_str(),
              data->config.scenario.c_str(), data->t_start, data->t_end,
              data->complete ? "" : ", INCOMPLETE recording");
  PrintViewAddress(o.address, server->port(), o.run_dir, "replay");
  std::atomic<bool>& stop = InstallStopSignals();
  while (!stop.load()) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  server->Stop();
  return kExitOk;
}

}  // namespace auvsim::cli
