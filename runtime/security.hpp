// DDS-Security for a participant (Fast DDS built-in plugins: PKI-DH authentication,
// Access-Permissions access control, AES-GCM-GMAC crypto), from the files `auvsim run` makes in
// a run's security directory (launcher/run_security.hpp):
//   ca.pem                         the run's CA (identity and permissions CA)
//   <identity>.pem, <identity>.key an identity's certificate and private key (0600): one per
//                                  role of SecurityRoles, the agents' one per vehicle
//   governance.p7s                 the domain's rules, signed by the CA
//   permissions_<identity>.p7s     what it may publish and subscribe, signed by the CA
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace auvsim::dds {

/// The roles of a run and what each may do (the permissions the launcher signs): topic
/// expressions (fnmatch patterns) a participant of the role may publish and subscribe in the
/// default partition, and the position_rx partitions (topics.hpp) it may publish or subscribe
/// in; everything else is denied. Participants take them on through ParticipantOptions
/// (idl/bridge/participant.hpp).
struct SecurityRole {
  const char* name;
  std::vector<const char*> publish;
  std::vector<const char*> subscribe;
  const char* rx_publish = nullptr;  // a partition pattern, or nullptr: none
  // A partition pattern; kOwnPartition: its vehicle's only (PositionRxPartition(id)); nullptr.
  const char* rx_subscribe = nullptr;
};
inline constexpr char kOwnPartition[] = "<own>";

inline const std::vector<SecurityRole>& SecurityRoles() {
  // An agent (one identity per vehicle, AgentIdentity) writes its own position and truth and
  // reads only the deliveries to its vehicle. The operator (`auvsim link`) alone steers the
  // run. An observer (a foreign read-only tool) reads all.
  static const std::vector<SecurityRole> roles = {
      {"agent", {"position_tx", "truth"}, {}, nullptr, kOwnPartition},
      {"link_emulator",
       {"link_stats", "link_events", "medium_stats"},
       {"position_tx", "truth", "link_command", "run_control"},
       "dst_*",
       nullptr},
      {"formation_monitor",
       {},
       {"truth", "link_stats", "link_command", "link_events", "run_control", "medium_stats"},
       nullptr,
       nullptr},
      {"operator",
       {"link_command", "run_control"},
       {"link_stats", "medium_stats"},
       nullptr,
       nullptr},
      {"observer", {}, {"*"}, nullptr, "dst_*"},
  };
  return roles;
}

/// Participants per domain that a secure shared-memory participant announces itself to when it
/// is not told which (its discovery goes over its unicast port only, participant.cpp): every
/// id of the domain's block of 250 ports.
inline constexpr int kShmSecureMaxParticipants = 120;

/// The participant ids of a one-host run's link emulator and monitor (the launcher starts them
/// first): a secure shared-memory agent announces itself to these only.
inline constexpr int kInfrastructureIds[2] = {0, 1};

/// The identities of the two hubs every agent exchanges data with (their roles' names).
inline constexpr char kEmulatorIdentity[] = "link_emulator";
inline constexpr char kMonitorIdentity[] = "formation_monitor";

/// The security identity of vehicle `id`'s agent.
inline std::string AgentIdentity(int id) { return "agent_" + std::to_string(id); }

/// The role of `name`, or nullptr.
inline const SecurityRole* FindSecurityRole(const std::string& name) {
  for (const SecurityRole& r : SecurityRoles()) {
    if (name == r.name) return &r;
  }
  return nullptr;
}

/// The subject name of a certificate (and of its permissions grant): "CN=<name>" (RFC 2253).
inline std::string SecuritySubject(const std::string& name) { return "CN=" + name; }

/// The participant properties that turn DDS-Security on with identity `identity` (files
/// <identity>.pem, <identity>.key, permissions_<identity>.p7s and the run's ca.pem and
/// governance.p7s) in `dir`: Fast DDS 2.9 property names (its documentation, "Security":
/// authentication, access control and cryptographic plugins). Throws std::runtime_error naming
/// the first file that is missing.
inline std::vector<std::pair<std::string, std::string>> SecurityProperties(
    const std::string& dir, const std::string& identity) {
  namespace fs = std::filesystem;
  const auto file = [&](const std::string& name) {
    std::error_code ec;
    const fs::path p = fs::absolute(fs::path(dir) / name, ec);
    if (ec || !fs::is_regular_file(p, ec)) {
      throw std::runtime_error("security: " + (fs::path(dir) / name).string() +
                               " is missing (identity '" + identity + "')");
    }
    return "file://" + p.string();
  };
  const std::string ca = file("ca.pem");
  return {
      {"dds.sec.auth.plugin", "builtin.PKI-DH"},
      {"dds.sec.auth.builtin.PKI-DH.identity_ca", ca},
      {"dds.sec.auth.builtin.PKI-DH.identity_certificate", file(identity + ".pem")},
      {"dds.sec.auth.builtin.PKI-DH.private_key", file(identity + ".key")},
      {"dds.sec.access.plugin", "builtin.Access-Permissions"},
      {"dds.sec.access.builtin.Access-Permissions.permissions_ca", ca},
      {"dds.sec.access.builtin.Access-Permissions.governance", file("governance.p7s")},
      {"dds.sec.access.builtin.Access-Permissions.permissions",
       file("permissions_" + identity + ".p7s")},
      {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"},
  };
}

}  // namespace auvsim::dds
