// `auvsim run`: its command-line options, then the launcher (launcher/run_launcher.hpp).
#pragma once

#include <CLI/CLI.hpp>

#include "launcher/run_options.hpp"

namespace auvsim::cli {

void AddRunCommand(CLI::App& app, RunOptions& options);
int RunDistributed(const RunOptions& options);

}  // namespace auvsim::cli
