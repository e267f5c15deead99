// The hosts file of `auvsim run --hosts FILE`: the machines a run's processes live on, what
// each runs, and the command that starts a process there (docs/reference.md "Several hosts";
// deploy/hosts/example.yaml).
#pragma once

#include <string>
#include <vector>

namespace auvsim::cli {

struct RunHost {
  std::string name;                  // letters, digits, '_', '-', '.'
  std::string address;               // IPv4 on the network the hosts share
  std::vector<std::string> command;  // the prefix of every process's command line; empty: here
  bool link_emulator = false;
  bool formation_monitor = false;
  std::vector<int> vehicles;
};

/// Reads the hosts file `path` for a scenario whose vehicles are `vehicle_ids`: every vehicle
/// on exactly one host, the link emulator and the formation monitor each on exactly one, names
/// and addresses unique. Throws ConfigError (common/config/config.hpp) with every problem, each
/// with file, line and key.
std::vector<RunHost> LoadHosts(const std::string& path, const std::vector<int>& vehicle_ids);

}  // namespace auvsim::cli
