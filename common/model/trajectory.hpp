// Desired trajectories of the global leader: eta1_gld(t) and its first two derivatives.
// Every shape is at least C1 with bounded, piecewise-continuous acceleration, so the
// leader controller's feed-forward terms (eq. 9 and the exact nu_dot_d) stay finite.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "common/base/types.hpp"

namespace auvsim {

struct TrajectoryPoint {
  Vec3 p = Vec3::Zero();  // desired position, NED (m)
  Vec3 v = Vec3::Zero();  // its time derivative (m/s)
  Vec3 a = Vec3::Zero();  // its second time derivative (m/s^2)
};

/// The parameters of every supported shape; `type` selects which fields are used.
struct TrajectorySpec {
  enum class Type { kLine, kPolyline, kHelix, kLawnmower };
  Type type = Type::kLine;

  // kLine (the paper's eq. 36): p(t) = origin + velocity * t.
  Vec3 origin_m = Vec3(0.0, 0.0, 5.0);
  Vec3 velocity_mps = Vec3(1.0, 0.5, 0.0);

  // kPolyline: constant speed along straight legs between waypoints, each corner rounded by a
  // circular arc of radius `turn_radius_m` (tangent continuous, |a| = speed^2 / radius).
  // After the last waypoint it continues straight along the last leg.
  std::vector<Vec3> waypoints_m;
  double speed_mps = 1.0;
  double turn_radius_m = 5.0;

  // kHelix: centre of the circle at t = 0, radius, constant horizontal speed along the circle,
  // start angle (rad, from north towards east), direction (+1 clockwise seen from above in NED,
  // i.e. north -> east), and a constant vertical rate (m/s, positive down). climb 0 = circle.
  Vec3 center_m = Vec3(0.0, 0.0, 5.0);
  double radius_m = 20.0;
  double start_angle = 0.0;
  int direction = 1;
  double vertical_rate_mps = 0.0;

  // kLawnmower: a survey pattern starting at `origin_m`, legs of `leg_length_m` along
  // `heading` (rad), spaced `spacing_m` apart to starboard, `legs` legs, joined by
  // semicircular turns of radius spacing/2, at `speed_mps`, at the depth of origin_m.
  double leg_length_m = 100.0;
  double spacing_m = 20.0;
  double heading = 0.0;
  int legs = 4;
};

class DesiredTrajectory {
 public:
  virtual ~DesiredTrajectory() = default;
  /// Desired position, velocity and acceleration at sim time t >= 0.
  [[nodiscard]] virtual TrajectoryPoint Eval(double t) const = 0;
};

/// Builds the trajectory described by `spec`. Throws std::invalid_argument for a spec that
/// cannot be built (fewer than 2 waypoints, zero-length leg, non-positive speed or radius...).
std::unique_ptr<DesiredTrajectory> MakeTrajectory(const TrajectorySpec& spec);

}  // namespace auvsim
