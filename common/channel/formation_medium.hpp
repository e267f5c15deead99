// The shared medium as it runs for one scenario: what a profile's `mac.transmitters`,
// `mac.schedule: formation` and `encoding:` blocks mean once the formation is known. Both
// engines reach it through ScenarioMedium (channel_link.hpp), so the in-process run and the link
// emulator run the same resolved profile.
//
// * Transmit set: `listened` leaves silent (no slot, no frame) every vehicle no follower
//   listens to.
// * Formation TDMA: slots only for the transmitters, leaders before their followers (the
//   formation's topological order), each airtime + guard, the guard the largest range
//   expected between a transmitter and any other vehicle (the formation's offsets, or the start
//   positions if further apart) plus mac.guard_margin_m, over the sound speed. A guard above
//   mac.max_guard_s is refused with the range that needs it.
// * Encoding: the box must contain the formation (its start, and its places along the leader's
//   desired path over the run), the stamps the run, and the id field every vehicle id.
#pragma once

#include <string>
#include <vector>

#include "common/base/run_record.hpp"
#include "common/channel/link_profile.hpp"
#include "common/model/scenario.hpp"

namespace auvsim {

/// The vehicles some follower listens to (leaders), in scenario order.
std::vector<int> ListenedVehicles(const Scenario& sc);

/// The largest range expected between a transmitter in `transmitters` and any other vehicle:
/// the formation's offsets or the start positions, whichever is further (m, no margin).
double LargestExpectedRangeM(const Scenario& sc, const std::vector<int>& transmitters);

/// The profile resolved for `sc` (unchanged without a medium block). Throws
/// channel::ProfileError (file, line, key, reason) when the schedule or the encoding cannot
/// serve this formation.
channel::LinkProfile ResolveFormationMedium(const channel::LinkProfile& profile,
                                            const Scenario& sc);

/// Fills the design fields of a medium record that lacks them (a distributed run's: the link
/// emulator's statistics carry counters only) from the scenario's profile, resolved: the
/// transmit set, silent nodes, schedule and payload. Nothing when the record has them, when the
/// profile does not load or resolve, or when the medium ended on another profile.
void CompleteMediumRecord(const Scenario& sc, MediumRecord& record);

/// One line describing the TDMA cycle of a resolved profile ("" for other MACs), e.g.
/// "TDMA cycle 1.23 s: 1 [0, 0.41) 2 [0.41, 0.82) ...".
std::string DescribeCycle(const channel::LinkProfile& resolved, const Scenario& sc);

}  // namespace auvsim
