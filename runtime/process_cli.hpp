// The command line the launcher gives every run process (auv_agent, link_emulator,
// formation_monitor): DDS domain and transport, scenario, the sim clock, and the ready /
// epoch handshake files of runtime/startup.hpp. Each process adds its own options next to
// these. No DDS here: idl/bridge/participant.hpp turns these options into a participant.
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

namespace auvsim {

/// The largest participant id a run process takes (--participant-id, and an agent's rejoin
/// request: runtime/startup.hpp RejoinRequestPath).
inline constexpr int kMaxParticipantId = 1000;

struct ProcessCli {
  int domain = 0;
  double epoch = -1.0;  // UNIX time of sim time 0; < 0: now
  double time_scale = 1.0;
  std::string scenario_path;
  std::string transport = "profile";  // profile | shm | loopback | udp
  std::string participant_profile;    // a participant profile in FASTRTPS_DEFAULT_PROFILES_FILE
  std::string discovery_server;       // "IPv4:port" of the run's discovery server; empty: none
  std::vector<std::string> peers;     // udp: the run's hosts' IPv4 addresses (auvsim run --hosts)
  std::string ready_file;
  std::string epoch_file;
  std::string stats_out;           // write what was rejected from the wire here (JSON) at exit
  std::string security_dir;        // DDS-Security files of the run (runtime/security.hpp)
  double lease_s = 3.0;            // participant liveliness lease (announced every lease / 3)
  int participant_id = -1;         // RTPS participant id (fixes the ports); -1: Fast DDS picks one
  std::vector<int> announce_ids;   // secure shm: the ids it announces itself to; empty: all
  double epoch_timeout_s = 120.0;  // how long to wait for the epoch file once ready
};

/// "0,1" or "0-101" or "0,2-5" (participant ids 0..1000) -> the ids; throws
/// CLI::ValidationError naming the item that is not one.
inline std::vector<int> ParseIdList(const std::vector<std::string>& items) {
  std::vector<int> ids;
  const auto id = [](const std::string& text, const std::string& item) {
    std::size_t used = 0;
    int v = -1;
    try {
      v = std::stoi(text, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (text.empty() || used != text.size() || v < 0 || v > 1000) {
      throw CLI::ValidationError("--announce-to", "'" + item +
                                                      "' is not a participant id 0..1000 or "
                                                      "a range A-B of them");
    }
    return v;
  };
  for (const std::string& item : items) {
    const auto dash = item.find('-');
    if (dash == std::string::npos) {
      ids.push_back(id(item, item));
      continue;
    }
    const int a = id(item.substr(0, dash), item), b = id(item.substr(dash + 1), item);
    if (b < a) throw CLI::ValidationError("--announce-to", "'" + item + "' is an empty range");
    for (int k = a; k <= b; ++k) ids.push_back(k);
  }
  return ids;
}

inline void AddProcessOptions(CLI::App& app, ProcessCli& o) {
  app.add_option("--domain", o.domain, "DDS domain id of this run")
      ->required()
      ->check(CLI::Range(0, 232));
  app.add_option("--epoch", o.epoch, "UNIX time (s) of sim time 0 (default: now)");
  app.add_option("--time-scale", o.time_scale, "sim seconds per real second")
      ->check(CLI::PositiveNumber);
  app.add_option("--scenario", o.scenario_path, "scenario file")->required();
  app.add_option("--transport", o.transport, "profile | shm | loopback | udp")
      ->check(CLI::IsMember({"profile", "shm", "loopback", "udp"}));
  app.add_option("--participant-profile", o.participant_profile,
                 "participant profile name in FASTRTPS_DEFAULT_PROFILES_FILE");
  app.add_option("--discovery-server", o.discovery_server,
                 "discover through the Fast DDS discovery server at IPv4:port (default: simple "
                 "discovery)");
  app.add_option("--peers", o.peers,
                 "with --transport udp: the IPv4 addresses of the run's hosts, comma-separated; "
                 "discovery goes to their unicast ports only, no multicast")
      ->delimiter(',')
      ->check(CLI::ValidIPV4);
  app.add_option("--ready-file", o.ready_file, "create this file once the DDS entities exist");
  app.add_option("--epoch-file", o.epoch_file,
                 "wait for this file and read the epoch from it (the launcher's handshake)");
  app.add_option("--stats-out", o.stats_out,
                 "write the samples and commands rejected from the wire (JSON) here at exit");
  app.add_option("--security", o.security_dir,
                 "the run's DDS-Security directory (certificates, governance, permissions); "
                 "none: no security");
  app.add_option("--lease", o.lease_s,
                 "participant liveliness lease in seconds, announced every lease / 3 (a "
                 "crashed process is forgotten after it; the launcher lengthens it for large "
                 "runs)")
      ->check(CLI::Range(0.5, 600.0));
  app.add_option("--participant-id", o.participant_id,
                 "RTPS participant id, unique on this host within the run (fixes the UDP and "
                 "shared-memory ports); -1: Fast DDS picks a free one")
      ->check(CLI::Range(-1, kMaxParticipantId));
  app.add_option_function<std::vector<std::string>>(
         "--announce-to",
         [&o](const std::vector<std::string>& items) { o.announce_ids = ParseIdList(items); },
         "secure shared memory: the participant ids (e.g. 0,1 or 0-101) this process announces "
         "itself to, so that it discovers and authenticates only those and whoever announces "
         "itself to it (default: ids 0..119)")
      ->delimiter(',');
  app.add_option("--epoch-timeout", o.epoch_timeout_s,
                 "seconds to wait for the epoch file once ready (the launcher gives its "
                 "start-up timeout)")
      ->check(CLI::PositiveNumber);
}

/// Parses the command line. Returns the status to exit with (0 after --help, `bad_input` for
/// bad arguments, with CLI11's message printed), or nothing to go on.
inline std::optional<int> ParseProcessArgs(CLI::App& app, int argc, char** argv, int bad_input) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return bad_input;
  }
  return std::nullopt;
}

}  // namespace auvsim
