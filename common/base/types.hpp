// Basic math types and small helpers shared by every pure part of the simulator.
// Frames: NED (N) earth-fixed, x north, y east, z down; body (B) x forward, y starboard, z down.
#pragma once

#include <Eigen/Dense>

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

}  // namespace auvsim
