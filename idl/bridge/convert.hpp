// Conversion between the generated messages (auvsim::msgs) and the plain types
// (common/base/types.hpp, common/base/messages.hpp). Vehicle ids travel as unsigned short: ids
// outside 0..65535 are clamped (the config loader keeps them small and positive).
#pragma once

#include "auvsim_msgs.h"
#include "common/base/messages.hpp"
#include "common/base/types.hpp"

namespace auvsim::dds {

/// position_tx: the sample and the sender's true position at t_tx (the shared medium ranges
/// with it; the emulator never relays it). Without `p_true`, the estimate stands for it.
msgs::PositionSample ToMsg(const PositionSample& s, const Vec3& p_true);
msgs::PositionSample ToMsg(const PositionSample& s);
PositionSample FromMsg(const msgs::PositionSample& m);
Vec3 TruePosition(const msgs::PositionSample& m);

msgs::PositionDelivery ToMsg(const PositionDelivery& d);
PositionDelivery FromMsg(const msgs::PositionDelivery& m);

msgs::VehicleTruth ToMsg(const VehicleTruth& v);
VehicleTruth FromMsg(const msgs::VehicleTruth& m);

msgs::LinkCommand ToMsg(const LinkCommand& c);
LinkCommand FromMsg(const msgs::LinkCommand& m);

msgs::LinkStats ToMsg(const LinkStatsSample& s);
LinkStatsSample FromMsg(const msgs::LinkStats& m);

/// One event of the per-sample log; the reason travels as 1 + its DropReason index (0: none,
/// 255: a name this build does not know, read back as "other").
msgs::LinkEvent ToMsg(const LinkEvent& e);
LinkEvent FromMsg(const msgs::LinkEvent& m);

/// The shared medium's counters (medium_stats); outcomes travel as arrays in the order of
/// outcome_names, and are read back by name.
msgs::MediumStats ToMsg(const MediumStatsSample& s);
MediumStatsSample FromMsg(const msgs::MediumStats& m);

msgs::RunControl ToMsg(const RunControl& r);
RunControl FromMsg(const msgs::RunControl& m);

/// The vehicle id as carried on the wire (clamped to 0..65535).
unsigned short WireId(int id);

}  // namespace auvsim::dds
