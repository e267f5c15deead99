#pragma once

#include <CLI/CLI.hpp>
#include <string>

namespace auvsim::cli {

struct SimOptions {
  std::string scenario;
  std::string out;
  bool plot = false;
  bool validate_only = false;
  bool dump = false;
  bool quiet = false;
};

void AddSimCommand(CLI::App& app, SimOptions& options);
int RunSim(const SimOptions& options);

}  // namespace auvsim::cli
