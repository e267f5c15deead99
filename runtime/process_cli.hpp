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

/// "0,1" or "0-101" or "0,2-5" (ids 0..`max`, participant ids by default) -> the ids; throws
/// CLI::ValidationError naming `option` and the item that is not one.
inline std::vector<int> ParseIdList(const std::vector<std::string>& items,
                                    const std::string& option = "--announce-to",
                                    int max = kMaxParticipantId,
                                    const char* what = "participant id") {
  std::vector<int> ids;
  const auto id = [&](const std::string& text, const std::string& item) {
    std::size_t used = 0;
    int v = -1;
    try {
      v = std::stoi(text, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (text.empty() || used != text.size() || v < 0 || v > max) {
      throw CLI::ValidationError(option, "'" + item + "' is not a " + what + " 0.." +
                                             std::to_string(max) + " or a range A-B of them");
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
    if (b < a) throw CLI::ValidationError(option, "'" + item + "' is an empty range");
    for (int k = a; k <= b; ++k) ids.push_back(k);
  }
  return ids;
}

/// The comma-separated items of `text` ("" -> none).
inline std::vector<std::string> SplitCommas(const std::string& text) {
  std::vector<std::string> items;
  std::size_t from = 0;
  while (from <= text.size() && !text.empty()) {
    const auto comma = text.find(',', from);
    items.push_back(
        text.substr(from, comma == std::string::npos ? std::string::npos : comma - from));
    if (comma == std::string::npos) break;
    from = comma + 1;
  }
  return items;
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

/// A participant of the link emulator that holds only the position_rx writers of some
/// destinations (link_emulator --rx-group): with DDS-Security, every participant an agent
/// discovers sends it the announcement of each of its writers, encrypted for it. With one
/// writer per destination on one participant, N agents got N announcements each (N^2 in all,
/// the larger part of a 250-agent start); with groups of G destinations on a participant of
/// their own that only their agents discover, G each (docs/design.md "DDS-Security").
struct RxGroup {
  int participant_id = -1;        // its RTPS participant id
  std::vector<int> vehicles;      // the destinations whose position_rx writers it holds
  std::vector<int> announce_ids;  // the participant ids it announces itself to (their agents')
};

/// "1,2,3,7" -> "1-3,7".
inline std::string FormatIdList(const std::vector<int>& ids) {
  std::string out;
  for (std::size_t i = 0; i < ids.size();) {
    std::size_t j = i;
    while (j + 1 < ids.size() && ids[j + 1] == ids[j] + 1) ++j;
    if (!out.empty()) out += ',';
    out += std::to_string(ids[i]);
    if (j > i) out += '-' + std::to_string(ids[j]);
    i = j + 1;
  }
  return out;
}

/// "ID/VEHICLES/PEERS" (e.g. "268/2-26/4-28,252-267"), the text of --rx-group.
inline std::string FormatRxGroup(const RxGroup& g) {
  return std::to_string(g.participant_id) + '/' + FormatIdList(g.vehicles) + '/' +
         FormatIdList(g.announce_ids);
}

/// FormatRxGroup's text -> the group; throws CLI::ValidationError naming what is wrong.
inline RxGroup ParseRxGroup(const std::string& text) {
  const auto a = text.find('/');
  const auto b = a == std::string::npos ? a : text.find('/', a + 1);
  if (b == std::string::npos || text.find('/', b + 1) != std::string::npos) {
    throw CLI::ValidationError("--rx-group", "'" + text +
                                                 "' is not PARTICIPANT_ID/VEHICLES/PEERS "
                                                 "(e.g. 268/2-26/4-28)");
  }
  RxGroup g;
  const std::vector<int> id = ParseIdList({text.substr(0, a)}, "--rx-group");
  if (id.size() != 1)
    throw CLI::ValidationError("--rx-group", "'" + text + "' names one participant id first");
  g.participant_id = id.front();
  g.vehicles =
      ParseIdList(SplitCommas(text.substr(a + 1, b - a - 1)), "--rx-group", 1000000, "vehicle id");
  g.announce_ids = ParseIdList(SplitCommas(text.substr(b + 1)), "--rx-group");
  if (g.vehicles.empty() || g.announce_ids.empty()) {
    throw CLI::ValidationError("--rx-group", "'" + text + "' names no vehicle or no peer");
  }
  return g;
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
