// The DDS-Security material of one run, made by `auvsim run` in RUN_DIR/security with the
// openssl command-line tool (deploy/setup.sh installs it): a run CA (ECDSA P-256, its key
// 0600 next to it), one certificate and private key (0600) per role of
// runtime/security.hpp (link_emulator, formation_monitor, operator, observer) and per
// vehicle's agent (agent_<id>), the
// governance of the run's domain (authenticated participants only; discovery, liveliness and
// data encrypted; read and write access control on every topic) and each identity's
// permissions (what it may publish and subscribe on that domain, everything else denied), both
// signed by the CA. Every openssl command and its output are logged in openssl.log there.
// The hubs (link_emulator, formation_monitor) get subjects whose participant keys are above
// every agent's, so every agent sends its handshake request to them and they only reply. In
// Fast DDS 2.9.1 a requester keeps its final handshake message for every peer it
// authenticated, in a history of at most 100 messages; a hub that requested more than about
// 100 handshakes could send no more messages, not even replies, and a participant that could
// not reply aborts on the next request (SecurityManager.cpp:1498). A replier keeps nothing
// once a handshake is done.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace auvsim::cli {

/// Creates the run's security directory `dir` for DDS domain `domain` and the agents of
/// `vehicles`. Returns an empty string, or what failed.
std::string CreateRunSecurity(const std::string& dir, int domain, const std::vector<int>& vehicles);

/// Issues identity `name` (letters, digits, '_' and '-') with the permissions of role `role`
/// (for an agent: of vehicle `vehicle`) on `domain`, signed by the CA in `dir`: <name>.key,
/// <name>.pem, permissions_<name>.p7s. Its certificate's subject is `subject_name` (RFC 2253,
/// one CN), or dds::SecuritySubject(name) when empty. Returns an empty string, or what failed.
std::string IssueIdentity(const std::string& dir, const std::string& name, const std::string& role,
                          int domain, int vehicle = 0, const std::string& subject_name = {});

/// The leading bytes of the participant key DDS-Security gives a participant with this
/// certificate (Fast DDS 2.9.1 PKI-DH: its GUID prefix starts with 47 bits of the SHA-256 of the
/// DER subject name). Of two participants the one with the smaller key sends the handshake
/// request, the other waits for it. Empty when the file cannot be read.
using ParticipantKeyBytes = std::array<unsigned char, 6>;
std::optional<ParticipantKeyBytes> CertificateKey(const std::string& pem_path);
/// The same for a subject of one CN, before a certificate has it.
std::optional<ParticipantKeyBytes> SubjectKey(const std::string& common_name);
/// A subject "CN=<name>-<n>" whose key is above `bound` (the first n from 0 that gives one).
std::string SubjectAbove(const std::string& name, const ParticipantKeyBytes& bound);

/// The governance and permissions documents (XML) for `domain`.
std::string GovernanceXml(int domain);
std::string PermissionsXml(const std::string& name, const std::string& role, int domain,
                           int vehicle, const std::string& subject_name = {});

}  // namespace auvsim::cli
