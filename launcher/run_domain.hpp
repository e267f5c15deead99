// The DDS domain a distributed run takes on this machine, and the discovery settings that
// depend on the run's size (docs/design.md "Discovery"). No DDS here: plain POSIX locks.
#pragma once

#include <cstddef>

namespace auvsim::cli {

/// The participants' liveliness lease for a run of `vehicles` agents: 3 s (a crashed process
/// is forgotten soon), and 1 s more per 10 vehicles beyond 30. While a large run starts, its
/// processes keep both cores busy; with a 3 s lease, Fast DDS 2.9.1's discovery server drops
/// clients whose announcements come late, then skips their endpoints ("has no associated
/// participant") and they never match: 2 and 27 of 102 processes of a 100-agent run; with
/// 10 s, all 103 ready after 27 s (docs/design.md "Discovery").
inline double LeaseS(std::size_t vehicles) {
  return vehicles <= 30 ? 3.0 : 3.0 + static_cast<double>(vehicles - 30) / 10.0;
}

/// How long a secure start of `vehicles` agents takes on an idle 2-core machine with the
/// default options (s): 2 s, 0.05 s per agent and N^3 / 90 000 s. Measured (deploy/bench.sh
/// startup, docs/benchmarks.md): 1.4 / 2.8 / 8.3 / 23.3-30.0 / 152-201 s at 6 / 24 / 48 / 100 / 250
/// agents; this gives 2.3 / 3.4 / 5.6 / 18.1 / 188.1 s. The k-th agent's start costs more the
/// more agents started before it (the hubs, busy with the others, and the cores shared with
/// every agent waiting), so the total grows about as N^2: from 100 to 250 agents 5.1-8.6
/// times. (Before the emulator's position_rx writers were split into groups, each agent was
/// sent the discovery data of every destination's writer: 35.8 and 503-675 s at 100 and 250.)
inline constexpr double kSecureStartupCubicDivisor = 90000.0;
inline double SecureStartupEstimateS(std::size_t vehicles) {
  const double n = static_cast<double>(vehicles);
  return 2.0 + 0.05 * n + n * n * n / kSecureStartupCubicDivisor;
}

/// The default start-up timeout of a run of `vehicles` agents (s): 30 s, and beyond 24 agents
/// kStartupPerAgentS more per agent without DDS-Security. With it, kSecureStartupPerAgentS per
/// agent beyond 24 and N^2 / kSecureStartupQuadratic more (each agent's two authentications
/// share the cores with every other start; a wave of 12 took 15 s at agent 100 and 30 s at
/// agent 200 of a 250-agent start), or kSecureStartupMargin times SecureStartupEstimateS where
/// that is more: 69.4 s at 48 agents, 172.7 s at 100, 672.7 s at 250 (a 250-agent start at a
/// load average of 71 was ready after 200.6 s).
inline constexpr double kSecureStartupPerAgentS = 1.0;
inline constexpr double kSecureStartupQuadratic = 150.0;
inline constexpr double kSecureStartupMargin = 1.5;
inline constexpr double kStartupPerAgentS = 0.5;
inline double StartupTimeoutS(std::size_t vehicles, bool secure) {
  const double n = static_cast<double>(vehicles);
  const double beyond = vehicles > 24 ? n - 24.0 : 0.0;
  if (!secure) return 30.0 + beyond * kStartupPerAgentS;
  if (vehicles <= 24) return 30.0;
  const double linear = 30.0 + beyond * kSecureStartupPerAgentS + n * n / kSecureStartupQuadratic;
  const double measured = kSecureStartupMargin * SecureStartupEstimateS(vehicles);
  return linear > measured ? linear : measured;
}

/// Takes a DDS domain for this run: `requested` if >= 0, else the first free one in a
/// pid-dependent order over 1..199, those whose ports lie below the kernel's ephemeral range
/// first. With `span` > 1 (more than 120 participants on a host: their ports run into the
/// next domains' blocks) it takes `span` consecutive domains and returns the first. Held by
/// advisory lock files under $TMPDIR (or /tmp) until `ReleaseDomain`. Returns -1 if none is
/// free.
int AcquireDomain(int requested, int& lock_fd, int span = 1);
/// How many consecutive domains' port blocks the participant ids 0..participants-1 use.
int DomainSpan(std::size_t participants_per_host);
void ReleaseDomain(int lock_fd);

}  // namespace auvsim::cli
