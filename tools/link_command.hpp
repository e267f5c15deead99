// `auvsim link set|clear|show`: live injection into a running distributed run. Finds the run
// by its directory (RUN_DIR/run.json, written by `auvsim run`, and RUN_DIR/scenario.yaml) or
// by --domain and --scenario, validates locally (exit 2 on bad input), publishes a
// link_command (reliable, transient local) and waits until the link emulator's link_stats show
// it applied (exit 3 when no emulator answers). `set --noise-offset-db X` is a shortcut for the
// scenario's medium profile (or --profile's) with medium.noise_offset_db = X.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

namespace auvsim::cli {

struct LinkOptions {
  std::string action;  // set | clear | show
  std::string run_dir;
  int domain = -1;
  std::string scenario;
  std::string transport = "shm";
  std::string links = "all";
  std::string profile;          // a name, a file or inline YAML
  double loss = -1.0;           // < 0: not given
  double delay_ms = -1.0;       // < 0: not given
  double jitter_ms = 0.0;       // uniform [0, J)
  std::string noise_offset_db;  // shared medium: the noise offset (dB, as typed); empty: not given
  double at = -1.0;             // sim s; < 0: now
  double duration = 0.0;        // sim s; 0: until cleared
  std::string security_dir;     // with --domain: the run's DDS-Security files
  double timeout_s = 10.0;      // real s to wait for the emulator's reader (secure: authentication)
};

void AddLinkCommand(CLI::App& app, LinkOptions& options);
int RunLinkCommand(const LinkOptions& options);

}  // namespace auvsim::cli
