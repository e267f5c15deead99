// The DDS-Security material of one run, made by `auvsim run` in RUN_DIR/security with the
// openssl command-line tool (deploy/setup.sh installs it): a run CA (ECDSA P-256, its key
// 0600 next to it), one certificate and private key (0600) per role of
// runtime/security.hpp (link_emulator, formation_monitor, operator, observer) and per
// vehicle's agent (agent_<id>), the
// governance of the run's domain (authenticated participants only; discovery, liveliness and
// data encrypted; read and write access control on every topic) and each identity's
// permissions (what it may publish and subscribe on that domain, everything else denied), both
// signed by the CA. Every openssl command and its output are logged in openssl.log there.
#pragma once

#include <string>
#include <vector>

namespace auvsim::cli {

/// Creates the run's security directory `dir` for DDS domain `domain` and the agents of
/// `vehicles`. Returns an empty string, or what failed.
std::string CreateRunSecurity(const std::string& dir, int domain, const std::vector<int>& vehicles);

/// Issues identity `name` (letters, digits, '_' and '-') with the permissions of role `role`
/// (for an agent: of vehicle `vehicle`) on `domain`, signed by the CA in `dir`: <name>.key,
/// <name>.pem, permissions_<name>.p7s. Returns an empty string, or what failed.
std::string IssueIdentity(const std::string& dir, const std::string& name, const std::string& role,
                          int domain, int vehicle = 0);

/// The governance and permissions documents (XML) for `domain`.
std::string GovernanceXml(int domain);
std::string PermissionsXml(const std::string& name, const std::string& role, int domain,
                           int vehicle);

}  // namespace auvsim::cli
