// `auvsim view RUN_DIR [--speed X] [--port P] [--address A]`: serves a finished run's
// recording.sqlite over the view's page and the Foxglove WebSocket protocol (view/replay.hpp),
// each client with its own play / pause / seek, until Ctrl-C. The same server and channels as
// `auvsim run --view` (docs/view/README.md).
#pragma once

#include <string>

namespace CLI {
class App;
class Validator;
}  // namespace CLI

namespace auvsim::cli {

struct ViewOptions {
  std::string run_dir;
  double speed = 1.0;
  int port = 8765;
  std::string address = "127.0.0.1";
};

inline constexpr int kDefaultViewPort = 8765;  // Foxglove's default WebSocket port

/// The check of a view port option: 0..65535 (0: any free port), with a message that says so.
CLI::Validator ViewPortCheck();

void AddViewCommand(CLI::App& app, ViewOptions& options);

/// Serves until SIGINT or SIGTERM; 0 after a stop, 2 for a bad RUN_DIR, port or address.
int RunViewCommand(const ViewOptions& options);

}  // namespace auvsim::cli
