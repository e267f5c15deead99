// The compact position message of the shared medium (medium_spec.hpp EncodingSpec): bits per
// field from its bounds and resolution, the payload of a frame, and the quantisation a
// receiver sees. The field rule is DCCL's (Goby's Dynamic Compact Control Language: a bounded
// numeric field of [min, max] at resolution r takes ceil(log2((max - min) / r + 1)) bits); the
// message is rounded up to whole bytes. The sequence number is not a field: the stamp orders
// the frames of one sender, and the simulator keeps the sequence number for its own counters.
#pragma once

#include "common/base/messages.hpp"
#include "common/base/types.hpp"
#include "common/channel/medium_spec.hpp"

namespace auvsim::channel {

/// Bits of a bounded field: ceil(log2(number of values)), values = floor((max - min) / r) + 1
/// (within rounding); 0 for a single value. Requires r > 0 and max >= min.
int FieldBits(double min, double max, double resolution);

struct EncodingBits {
  int id = 0, time = 0, north = 0, east = 0, down = 0;
  [[nodiscard]] int total() const { return id + time + north + east + down; }
  [[nodiscard]] int bytes() const { return (total() + 7) / 8; }
};
EncodingBits EncodedBits(const EncodingSpec& e);

/// The sample as the receiver decodes it: position on the grid min + k r of each axis (the
/// nearest point, clamped to the box), stamp on the grid k r_t (nearest, within [0, max]).
/// Inside the box every axis is within r / 2 of the original.
PositionSample Quantise(const EncodingSpec& e, const PositionSample& s);

}  // namespace auvsim::channel
