// The view's channels: topic, schema name and JSON Schema of each (docs/view/README.md has the
// table). Where a Foxglove message type fits, the channel carries it under its foxglove.* name
// with Foxglove's field names, so that Foxglove's 3-D, Log and plot panels show it without
// set-up; the others are auvsim.* types described here.
#pragma once

#include <cstdint>
#include <vector>

#include "view/protocol.hpp"

namespace auvsim::view {

/// Channel ids (ChannelInfo::id). The order is the table's in docs/view/README.md.
enum Channel : std::uint32_t {
  kStatus = 0,         // /status            auvsim.RunStatus (1 Hz sim)
  kVehicles = 1,       // /vehicles          auvsim.VehicleStates (every truth tick)
  kPosesTrue = 2,      // /poses/true        foxglove.PosesInFrame
  kPosesEstimate = 3,  // /poses/estimate    foxglove.PosesInFrame
  kPosesDesired = 4,   // /poses/desired     foxglove.PosesInFrame
  kScene = 5,          // /scene             foxglove.SceneUpdate (at most 5 Hz sim)
  kTf = 6,             // /tf                foxglove.FrameTransforms (1 Hz sim)
  kPairs = 7,          // /formation/pairs   auvsim.PairStates (every truth tick)
  kLinks = 8,          // /links             auvsim.LinkStats (each link report)
  kFrames = 9,         // /medium/frames     auvsim.MediumFrame (shared medium, --event-log)
  kMediumStats = 10,   // /medium/stats      auvsim.MediumStats (live: each report)
  kEvents = 11,        // /events            foxglove.Log
  kPlayback = 12,      // /playback          auvsim.PlaybackState (replay only)
};

/// The channels of a live run (everything but /playback) or of a replay (all).
std::vector<ChannelInfo> ViewChannels(bool replay);

}  // namespace auvsim::view
