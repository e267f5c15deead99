#include "common/channel/encoding.hpp"

#include <algorithm>
#include <cmath>

namespace auvsim::channel {
namespace {

double OnGrid(double x, double min, double max, double r) {
  const double k = std::round((std::clamp(x, min, max) - min) / r);
  return std::min(min + k * r, max);
}

}  // namespace

int FieldBits(double min, double max, double resolution) {
  // 1e-9: a span that is a whole number of steps in decimal (e.g. 200 m at 0.1 m) stays whole.
  const double steps = std::floor((max - min) / resolution + 1e-9);
  const double values = steps + 1.0;
  int bits = 0;
  while (std::ldexp(1.0, bits) < values) ++bits;
  return bits;
}

EncodingBits EncodedBits(const EncodingSpec& e) {
  EncodingBits b;
  b.id = FieldBits(0.0, e.id_max, 1.0);
  b.time = FieldBits(0.0, e.time_max_s, e.time_resolution_s);
  b.north = FieldBits(e.north_min_m, e.north_max_m, e.position_resolution_m);
  b.east = FieldBits(e.east_min_m, e.east_max_m, e.position_resolution_m);
  b.down = FieldBits(e.down_min_m, e.down_max_m, e.position_resolution_m);
  return b;
}

PositionSample Quantise(const EncodingSpec& e, const PositionSample& s) {
  PositionSample q = s;
  const double r = e.position_resolution_m;
  q.p_N.x() = OnGrid(s.p_N.x(), e.north_min_m, e.north_max_m, r);
  q.p_N.y() = OnGrid(s.p_N.y(), e.east_min_m, e.east_max_m, r);
  q.p_N.z() = OnGrid(s.p_N.z(), e.down_min_m, e.down_max_m, r);
  q.t_tx = OnGrid(s.t_tx, 0.0, e.time_max_s, e.time_resolution_s);
  return q;
}

}  // namespace auvsim::channel
