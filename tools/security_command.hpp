// `auvsim security observer --run RUN_DIR [--name NAME]`: issues a read-only identity for a
// foreign tool on a secure run: a certificate signed by the run's CA and permissions that let it
// subscribe to every topic and publish none, plus a Fast DDS XML profile that turns security on
// with them (FASTRTPS_DEFAULT_PROFILES_FILE=RUN_DIR/security/NAME_profile.xml).
// `auvsim security init --dir DIR --domain N --vehicles 1,2,...`: the material `auvsim run` makes
// for a run, for processes started by hand (their --security DIR) or a benchmark.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <utility>
#include <vector>

namespace auvsim::cli {

struct SecurityOptions {
  std::string run_dir;  // observer
  std::string name = "observer_tool";
  std::string dir;  // init
  int domain = -1;
  std::vector<int> vehicles;
};

void AddSecurityCommand(CLI::App& app, SecurityOptions& options);
int RunSecurityCommand(const SecurityOptions& options);

/// The Fast DDS XML profile (default participant profile) with `properties`.
std::string SecurityProfileXml(const std::vector<std::pair<std::string, std::string>>& properties);

}  // namespace auvsim::cli
