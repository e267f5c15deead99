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
  int threads = 1;  // 2: split the RK4 stages over two threads (from 64 vehicles on)
};

void AddSimCommand(CLI::App& app, SimOptions& options);
int RunSim(const SimOptions& options);

}  // namespace auvsim::cli
