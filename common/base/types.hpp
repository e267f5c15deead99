// Basic math types and small helpers shared by every pure part of the simulator.
// Frames: NED (N) earth-fixed, x north, y east, z down; body (B) x forward, y starboard, z down.
#pragma once

#include <Eigen/Dense>
#include <cstdint>

namespace auvsim {

using Vec3 = Eigen::Vector3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat3 = Eigen::Matrix3d;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Mat36 = Eigen::Matrix<double, 3, 6>;
using Mat63 = Eigen::Matrix<double, 6, 3>;
using Quat = Eigen::Quaterniond;

/// Skew-symmetric matrix S(a) with S(a) b = a x b (the paper's Definition 2).
inline Mat3 Skew(const Vec3& a) {
  Mat3 S;
  S << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return S;
}

/// A position sample of one vehicle, as it crosses a link: only the position, its sender,
/// a per-sender sequence number and the sim time at which the position was valid.
struct PositionSample {
  int src = 0;              // sender's vehicle id
  std::uint32_t seq = 0;    // per-sender sequence number, starts at 1
  double t_tx = 0.0;        // sim time at which p_N was valid (s)
  Vec3 p_N = Vec3::Zero();  // NED position (m)
};

}  // namespace auvsim
