// Tests of the desired trajectories (common/model/trajectory.cpp): analytic derivatives against
// finite differences, constant speed, C1 continuity across segment boundaries, the paper's
// eq. (36), and rejection of unbuildable specs.
#include "common/model/trajectory.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

namespace auvsim {
namespace {

using Type = TrajectorySpec::Type;
constexpr double kPi = std::numbers::pi;

// Finite-difference step (s) and tolerance (m/s, m/s^2). The differences are second order
// (central, or the one-sided three-point formulas next to a segment boundary, where a jumps):
// truncation <= h^2/3 max|d^3 f| ~ 1e-8 * (v^3/R^2 <= 0.1) = 1e-9, and roundoff
// <= 4 eps max|p| / h ~ 4 * 2.2e-16 * 1e3 / 1e-4 ~ 1e-8 for paths within 1 km. A wrong
// derivative (missing factor, wrong sign, wrong segment) is off by at least ~1e-3.
constexpr double kFdStep = 1e-4;
constexpr double kFdTol = 1e-6;

// Finite-difference derivative of one Vec3 function of t. Returns the smallest error against
// `expected` among the central and the two one-sided second-order formulas: at a boundary
// between segments the derivative of the quantity being differenced is discontinuous, and
// only a stencil lying on one side of it is accurate.
template <typename F>
double FdError(F f, double t, const Vec3& expected) {
  const double h = kFdStep;
  const Vec3 central = (f(t + h) - f(t - h)) / (2.0 * h);
  const Vec3 forward = (-3.0 * f(t) + 4.0 * f(t + h) - f(t + 2.0 * h)) / (2.0 * h);
  const Vec3 backward = (3.0 * f(t) - 4.0 * f(t - h) + f(t - 2.0 * h)) / (2.0 * h);
  return std::min(
      {(central - expected).norm(), (forward - expected).norm(), (backward - expected).norm()});
}

// v = dp/dt and a = dv/dt at n times spread over [t0, t1] (deliberately not on a round grid).
void ExpectAnalyticDerivatives(const DesiredTrajectory& traj, double t0, double t1, int n) {
  auto p = [&](double t) { return traj.Eval(t).p; };
  auto v = [&](double t) { return traj.Eval(t).v; };
  for (int i = 0; i < n; ++i) {
    const double t = t0 + (t1 - t0) * (static_cast<double>(i) + 0.37) / static_cast<double>(n);
    const TrajectoryPoint x = traj.Eval(t);
    ASSERT_LT(FdError(p, t, x.v), kFdTol) << "v != dp/dt at t = " << t;
    ASSERT_LT(FdError(v, t, x.a), kFdTol) << "a != dv/dt at t = " << t;
  }
}

// Times in (t0, t1) at which the acceleration jumps by more than `jump` (the boundaries
// between straight and curved segments), located by bisection to ~1e-12 s.
std::vector<double> FindAccelerationJumps(const DesiredTrajectory& traj, double t0, double t1,
                                          double jump) {
  std::vector<double> out;
  const double dt = 1e-2;  // |a| changes by at most |a| omega dt ~ 1e-3 * |a| within an arc
  for (double t = t0; t + dt <= t1; t += dt) {
    double lo = t;
    double hi = t + dt;
    if ((traj.Eval(hi).a - traj.Eval(lo).a).norm() < jump) continue;
    for (int k = 0; k < 60 && hi - lo > 1e-12; ++k) {
      const double mid = 0.5 * (lo + hi);
      if ((traj.Eval(mid).a - traj.Eval(lo).a).norm() >= jump) {
        hi = mid;
      } else {
        lo = mid;
      }
    }
    out.push_back(0.5 * (lo + hi));
  }
  return out;
}

// C1: p and v have no jump across t_b (a may jump).
void ExpectC1At(const DesiredTrajectory& traj, double t_b, double speed) {
  const double eps = 1e-9;
  const TrajectoryPoint before = traj.Eval(t_b - eps);
  const TrajectoryPoint after = traj.Eval(t_b + eps);
  // Position moves by 2 eps speed; 1e-10 m of slack for rounding of |p| ~ 1e2..1e3 m.
  EXPECT_LT((after.p - before.p).norm(), 2.0 * eps * speed + 1e-10) << "p jumps at " << t_b;
  // Velocity changes by at most 2 eps |a|; rounding in cos/sin of the arc angle ~ 1e-13.
  EXPECT_LT((after.v - before.v).norm(), 1e-9) << "v jumps at " << t_b;
}

// |v| == speed and |a| is either 0 (straight) or speed^2 / radius (arc) at n times.
void ExpectConstantSpeed(const DesiredTrajectory& traj, double t0, double t1, int n, double speed,
                         double radius) {
  for (int i = 0; i <= n; ++i) {
    const double t = t0 + (t1 - t0) * static_cast<double>(i) / static_cast<double>(n);
    const TrajectoryPoint x = traj.Eval(t);
    // Unit vectors are normalised once at build time: |v| is exact to a few ulps.
    EXPECT_NEAR(x.v.norm(), speed, 1e-12) << "at t = " << t;
    const double a = x.a.norm();
    EXPECT_TRUE(a < 1e-12 || std::abs(a - speed * speed / radius) < 1e-12)
        << "|a| = " << a << " at t = " << t;
    // Tangential acceleration is zero: a is perpendicular to v.
    EXPECT_NEAR(x.a.dot(x.v), 0.0, 1e-12) << "at t = " << t;
  }
}

TrajectorySpec SquarePolyline() {
  TrajectorySpec s;
  s.type = Type::kPolyline;
  s.waypoints_m = {Vec3(0, 0, 5), Vec3(100, 0, 5), Vec3(100, 100, 5), Vec3(0, 100, 5)};
  s.speed_mps = 1.5;
  s.turn_radius_m = 10.0;
  return s;
}

TrajectorySpec ClimbingPolyline() {
  TrajectorySpec s;
  s.type = Type::kPolyline;
  s.waypoints_m = {Vec3(0, 0, 5), Vec3(50, 0, 5), Vec3(80, 30, 15), Vec3(80, 80, 10),
                   Vec3(20, 90, 2)};
  s.speed_mps = 1.2;
  s.turn_radius_m = 8.0;
  return s;
}

TrajectorySpec Lawnmower() {
  TrajectorySpec s;
  s.type = Type::kLawnmower;
  s.origin_m = Vec3(10, -5, 7);
  s.leg_length_m = 100.0;
  s.spacing_m = 20.0;
  s.heading = 0.0;
  s.legs = 4;
  s.speed_mps = 1.5;
  return s;
}

TrajectorySpec Helix(int direction, double vertical_rate) {
  TrajectorySpec s;
  s.type = Type::kHelix;
  s.center_m = Vec3(3, -4, 5);
  s.radius_m = 20.0;
  s.speed_mps = 1.5;
  s.start_angle = 0.0;
  s.direction = direction;
  s.vertical_rate_mps = vertical_rate;
  return s;
}

// ---------------------------------------------------------------------------------------------
// Line, eq. (36).

TEST(LineTrajectory, MatchesPaperEq36) {
  const auto traj = MakeTrajectory(TrajectorySpec{});  // the defaults are the paper's line
  for (double t = 0.0; t <= 200.0; t += 0.25) {
    const TrajectoryPoint x = traj->Eval(t);
    // Exact arithmetic on small multiples of 0.25: only last-ulp rounding of 0.5 t.
    EXPECT_NEAR(x.p.x(), t, 1e-12);
    EXPECT_NEAR(x.p.y(), 0.5 * t, 1e-12);
    EXPECT_NEAR(x.p.z(), 5.0, 1e-12);
    EXPECT_EQ(x.v, Vec3(1.0, 0.5, 0.0));
    EXPECT_EQ(x.a, Vec3::Zero());
  }
  ExpectAnalyticDerivatives(*traj, 0.0, 200.0, 200);
}

TEST(LineTrajectory, ArbitraryOriginAndVelocity) {
  TrajectorySpec s;
  s.origin_m = Vec3(-3, 2, 10);
  s.velocity_mps = Vec3(0.2, -1.0, 0.1);
  const auto traj = MakeTrajectory(s);
  EXPECT_LT((traj->Eval(10.0).p - Vec3(-1, -8, 11)).norm(), 1e-12);
  ExpectAnalyticDerivatives(*traj, 0.0, 100.0, 50);
}

// ---------------------------------------------------------------------------------------------
// Helix and circle.

TEST(HelixTrajectory, CircleGeometryAndDirection) {
  for (int direction : {1, -1}) {
    const TrajectorySpec s = Helix(direction, 0.0);
    const auto traj = MakeTrajectory(s);
    const TrajectoryPoint x0 = traj->Eval(0.0);
    // start_angle 0 = due north of the centre; +1 heads east (clockwise from above), -1 west.
    EXPECT_LT((x0.p - (s.center_m + Vec3(s.radius_m, 0, 0))).norm(), 1e-12);
    EXPECT_LT((x0.v - Vec3(0, direction * s.speed_mps, 0)).norm(), 1e-12);
    const double period = 2.0 * kPi * s.radius_m / s.speed_mps;
    // One full turn later it is back where it started (angle rounding ~ 1e-15 rad * 20 m).
    EXPECT_LT((traj->Eval(period).p - x0.p).norm(), 1e-10);
    for (double t = 0.0; t < 2.0 * period; t += 0.7) {
      const TrajectoryPoint x = traj->Eval(t);
      EXPECT_NEAR((x.p - s.center_m).norm(), s.radius_m, 1e-10);
      // The acceleration points at the centre.
      EXPECT_LT((x.a - (s.center_m - x.p) * (s.speed_mps * s.speed_mps / (s.radius_m * s.radius_m)))
                    .norm(),
                1e-12);
    }
    ExpectConstantSpeed(*traj, 0.0, 2.0 * period, 400, s.speed_mps, s.radius_m);
    ExpectAnalyticDerivatives(*traj, 0.0, 2.0 * period, 500);
  }
}

TEST(HelixTrajectory, ClimbsAtConstantRate) {
  const TrajectorySpec s = Helix(-1, -0.1);  // -0.1 m/s: rising
  const auto traj = MakeTrajectory(s);
  for (double t = 0.0; t < 300.0; t += 1.3) {
    const TrajectoryPoint x = traj->Eval(t);
    EXPECT_NEAR(x.p.z(), s.center_m.z() - 0.1 * t, 1e-12);
    EXPECT_NEAR(x.v.z(), -0.1, 1e-15);
    EXPECT_NEAR(x.v.head<2>().norm(), s.speed_mps, 1e-12);
    EXPECT_NEAR(x.v.norm(), std::hypot(s.speed_mps, 0.1), 1e-12);
    EXPECT_NEAR((x.p - s.center_m).head<2>().norm(), s.radius_m, 1e-10);
  }
  ExpectAnalyticDerivatives(*traj, 0.0, 300.0, 500);
}

// ---------------------------------------------------------------------------------------------
// Polyline.

TEST(PolylineTrajectory, SquareCornersTimingAndC1) {
  const TrajectorySpec s = SquarePolyline();
  const auto traj = MakeTrajectory(s);
  const double v = s.speed_mps;
  // Two 90 deg corners with R = 10: tangent length 10, legs of 90, 80 and 90 m straight,
  // each corner a quarter circle of 5 pi m.
  const double arc = 0.5 * kPi * s.turn_radius_m;
  const std::vector<double> expected = {90.0 / v, (90.0 + arc) / v, (170.0 + arc) / v,
                                        (170.0 + 2 * arc) / v};
  const double t_end = (260.0 + 2.0 * arc) / v;
  const std::vector<double> found =
      FindAccelerationJumps(*traj, 0.0, t_end + 10.0, 0.5 * v * v / s.turn_radius_m);
  ASSERT_EQ(found.size(), expected.size());
  for (std::size_t i = 0; i < found.size(); ++i) {
    EXPECT_NEAR(found[i], expected[i], 1e-9);
    ExpectC1At(*traj, found[i], v);
  }
  // Tangent points and the corner arc's midpoint, R (sqrt 2 - 1) from the rounded corner.
  EXPECT_LT((traj->Eval(expected[0]).p - Vec3(90, 0, 5)).norm(), 1e-10);
  EXPECT_LT((traj->Eval(expected[1]).p - Vec3(100, 10, 5)).norm(), 1e-10);
  const Vec3 mid = traj->Eval(0.5 * (expected[0] + expected[1])).p;
  EXPECT_NEAR((mid - Vec3(100, 0, 5)).norm(), s.turn_radius_m * (std::sqrt(2.0) - 1.0), 1e-10);
  // Ends on the last waypoint heading west, then continues straight along the last leg.
  const TrajectoryPoint end = traj->Eval(t_end);
  EXPECT_LT((end.p - Vec3(0, 100, 5)).norm(), 1e-9);
  EXPECT_LT((end.v - Vec3(-v, 0, 0)).norm(), 1e-12);
  const TrajectoryPoint beyond = traj->Eval(t_end + 20.0);
  EXPECT_LT((beyond.p - Vec3(-20.0 * v, 100, 5)).norm(), 1e-9);
  EXPECT_LT((beyond.v - end.v).norm(), 1e-15);
  EXPECT_EQ(beyond.a, Vec3::Zero());
  ExpectConstantSpeed(*traj, 0.0, t_end + 30.0, 1000, v, s.turn_radius_m);
  ExpectAnalyticDerivatives(*traj, 0.0, t_end + 30.0, 2000);
}

TEST(PolylineTrajectory, ClimbingLegsAreTangentAtEveryBoundary) {
  const TrajectorySpec s = ClimbingPolyline();
  const auto traj = MakeTrajectory(s);
  const auto& w = s.waypoints_m;
  double length = 0.0;
  for (std::size_t i = 0; i + 1 < w.size(); ++i) length += (w[i + 1] - w[i]).norm();
  const double t_far = length / s.speed_mps + 20.0;  // path length <= sum of legs
  const std::vector<double> found =
      FindAccelerationJumps(*traj, 0.0, t_far, 0.5 * s.speed_mps * s.speed_mps / s.turn_radius_m);
  ASSERT_EQ(found.size(), 2 * (w.size() - 2));  // every interior corner turns: two boundaries
  for (std::size_t i = 0; i < found.size(); ++i) {
    ExpectC1At(*traj, found[i], s.speed_mps);
    // Boundary 2k is where corner k+1 starts (tangent to leg k), 2k+1 where it ends (leg k+1).
    const std::size_t leg = i / 2 + i % 2;
    const Vec3 leg_dir = (w[leg + 1] - w[leg]).normalized();
    EXPECT_LT((traj->Eval(found[i]).v - s.speed_mps * leg_dir).norm(), 1e-9) << "boundary " << i;
  }
  // Within each corner the path stays in the plane of its two legs.
  for (std::size_t k = 1; k + 1 < w.size(); ++k) {
    const Vec3 n = (w[k] - w[k - 1]).cross(w[k + 1] - w[k]).normalized();
    const double t_a = found[2 * (k - 1)];
    const double t_b = found[2 * (k - 1) + 1];
    for (int j = 0; j <= 20; ++j) {
      const double t = t_a + (t_b - t_a) * j / 20.0;
      EXPECT_NEAR((traj->Eval(t).p - w[k]).dot(n), 0.0, 1e-9) << "corner " << k;
    }
  }
  const TrajectoryPoint end = traj->Eval(t_far);
  EXPECT_LT((end.v - s.speed_mps * (w[4] - w[3]).normalized()).norm(), 1e-12);
  ExpectConstantSpeed(*traj, 0.0, t_far, 1000, s.speed_mps, s.turn_radius_m);
  ExpectAnalyticDerivatives(*traj, 0.0, t_far, 2000);
}

TEST(PolylineTrajectory, TwoWaypointsAndStraightThroughCorner) {
  TrajectorySpec s;
  s.type = Type::kPolyline;
  s.speed_mps = 2.0;
  s.waypoints_m = {Vec3(0, 0, 5), Vec3(30, 40, 5), Vec3(60, 80, 5)};  // collinear
  const auto traj = MakeTrajectory(s);
  for (double t = 0.0; t < 80.0; t += 0.5) {
    const TrajectoryPoint x = traj->Eval(t);
    EXPECT_LT((x.p - Vec3(1.2 * t, 1.6 * t, 5)).norm(), 1e-10);
    EXPECT_LT((x.v - Vec3(1.2, 1.6, 0)).norm(), 1e-12);
    EXPECT_EQ(x.a, Vec3::Zero());
  }
  s.waypoints_m = {Vec3(0, 0, 5), Vec3(0, 0, 25)};  // a pure dive
  const auto dive = MakeTrajectory(s);
  EXPECT_LT((dive->Eval(5.0).p - Vec3(0, 0, 15)).norm(), 1e-12);
  EXPECT_LT((dive->Eval(50.0).p - Vec3(0, 0, 105)).norm(), 1e-12);
}

TEST(PolylineTrajectory, LegExactlyUsedUpByTwoCorners) {
  // Leg 1 is 20 m and both of its corners are 90 deg with R = 10: the arcs meet head to tail.
  TrajectorySpec s;
  s.type = Type::kPolyline;
  s.turn_radius_m = 10.0;
  s.waypoints_m = {Vec3(0, 0, 5), Vec3(50, 0, 5), Vec3(50, 20, 5), Vec3(0, 20, 5)};
  const auto traj = MakeTrajectory(s);
  const double t_end = 40.0 + 2.0 * 5.0 * kPi + 40.0;  // 40 m, two quarter circles, 40 m at 1 m/s
  ExpectConstantSpeed(*traj, 0.0, t_end + 5.0, 500, 1.0, 10.0);
  ExpectAnalyticDerivatives(*traj, 0.0, t_end + 5.0, 1000);
  // A semicircle in total: it ends heading west, 20 m to starboard.
  EXPECT_LT((traj->Eval(t_end).p - Vec3(0, 20, 5)).norm(), 1e-9);
  EXPECT_LT((traj->Eval(t_end).v - Vec3(-1, 0, 0)).norm(), 1e-12);
}

TEST(PolylineTrajectory, ManyWaypointsBinarySearch) {
  // A 400-corner zig-zag: every segment must be found by the search.
  TrajectorySpec s;
  s.type = Type::kPolyline;
  s.speed_mps = 1.0;
  s.turn_radius_m = 3.0;
  for (int i = 0; i <= 400; ++i) {
    s.waypoints_m.emplace_back(10.0 * i, (i % 2 == 0) ? 0.0 : 10.0, 5.0 + 0.01 * i);
  }
  const auto traj = MakeTrajectory(s);
  const double t_far = 400.0 * std::sqrt(200.0) + 10.0;
  const std::vector<double> found = FindAccelerationJumps(*traj, 0.0, t_far, 0.5 / 3.0);
  EXPECT_EQ(found.size(), 2u * 399u);
  for (double t_b : found) ExpectC1At(*traj, t_b, 1.0);
  ExpectConstantSpeed(*traj, 0.0, t_far, 3000, 1.0, 3.0);
  ExpectAnalyticDerivatives(*traj, 0.0, t_far, 5000);
}

// ---------------------------------------------------------------------------------------------
// Lawnmower.

TEST(LawnmowerTrajectory, LegsTurnsAndEnd) {
  const TrajectorySpec s = Lawnmower();
  const auto traj = MakeTrajectory(s);
  const double v = s.speed_mps;
  const double r = 0.5 * s.spacing_m;
  const double turn = kPi * r / v;
  const double leg = s.leg_length_m / v;
  const double t_end = 4.0 * leg + 3.0 * turn;
  const std::vector<double> found =
      FindAccelerationJumps(*traj, 0.0, t_end + 10.0, 0.5 * v * v / r);
  ASSERT_EQ(found.size(), 6u);
  for (std::size_t i = 0; i < found.size(); ++i) {
    const double k = static_cast<double>(i / 2);
    const double expected = (k + 1.0) * leg + k * turn + ((i % 2 == 1) ? turn : 0.0);
    EXPECT_NEAR(found[i], expected, 1e-9);
    ExpectC1At(*traj, found[i], v);
  }
  // Leg 1 heads north, turns to starboard (east) and comes back south 20 m further east.
  EXPECT_LT((traj->Eval(0.5 * leg).v - Vec3(v, 0, 0)).norm(), 1e-12);
  EXPECT_LT((traj->Eval(leg + 0.5 * turn).p - (s.origin_m + Vec3(110, 10, 0))).norm(), 1e-10);
  EXPECT_LT((traj->Eval(1.5 * leg + turn).v - Vec3(-v, 0, 0)).norm(), 1e-12);
  const TrajectoryPoint end = traj->Eval(t_end);
  EXPECT_LT((end.p - (s.origin_m + Vec3(0, 60, 0))).norm(), 1e-9);
  EXPECT_LT((end.v - Vec3(-v, 0, 0)).norm(), 1e-12);
  EXPECT_LT((traj->Eval(t_end + 10.0).p - (s.origin_m + Vec3(-10.0 * v, 60, 0))).norm(), 1e-9);
  for (double t = 0.0; t < t_end + 20.0; t += 0.9) {
    EXPECT_NEAR(traj->Eval(t).p.z(), s.origin_m.z(), 1e-12);  // constant depth
  }
  ExpectConstantSpeed(*traj, 0.0, t_end + 20.0, 1000, v, r);
  ExpectAnalyticDerivatives(*traj, 0.0, t_end + 20.0, 2000);
}

TEST(LawnmowerTrajectory, RotatedHeadingOffsetsToStarboard) {
  TrajectorySpec s = Lawnmower();
  s.heading = kPi / 2.0;  // legs east-west; starboard of east is south
  s.legs = 3;
  const auto traj = MakeTrajectory(s);
  const double t_end = (3.0 * s.leg_length_m + 2.0 * kPi * 0.5 * s.spacing_m) / s.speed_mps;
  EXPECT_LT((traj->Eval(t_end).p - (s.origin_m + Vec3(-40, 100, 0))).norm(), 1e-9);
  EXPECT_LT((traj->Eval(t_end).v - Vec3(0, s.speed_mps, 0)).norm(), 1e-12);
  ExpectAnalyticDerivatives(*traj, 0.0, t_end + 5.0, 1000);
}

TEST(LawnmowerTrajectory, SingleLegIsAStraightLine) {
  TrajectorySpec s = Lawnmower();
  s.legs = 1;
  const auto traj = MakeTrajectory(s);
  EXPECT_LT((traj->Eval(200.0).p - (s.origin_m + Vec3(300, 0, 0))).norm(), 1e-9);
}

TEST(SegmentedTrajectory, BeforeStartExtrapolatesStraight) {
  const auto traj = MakeTrajectory(SquarePolyline());
  const TrajectoryPoint x = traj->Eval(-2.0);
  EXPECT_LT((x.p - Vec3(-3.0, 0, 5)).norm(), 1e-12);
  EXPECT_LT((x.v - Vec3(1.5, 0, 0)).norm(), 1e-12);
}

// ---------------------------------------------------------------------------------------------
// Unbuildable specs.

void ExpectInvalid(const TrajectorySpec& s, const std::string& fragment) {
  try {
    (void)MakeTrajectory(s);
    ADD_FAILURE() << "expected std::invalid_argument mentioning '" << fragment << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos)
        << "message '" << e.what() << "' does not mention '" << fragment << "'";
  }
}

TEST(TrajectorySpecValidation, PolylineRejects) {
  TrajectorySpec s = SquarePolyline();
  s.waypoints_m = {};
  ExpectInvalid(s, "at least 2 waypoints");
  s.waypoints_m = {Vec3(0, 0, 5)};
  ExpectInvalid(s, "at least 2 waypoints");
  s.waypoints_m = {Vec3(0, 0, 5), Vec3(10, 0, 5), Vec3(10, 0, 5), Vec3(10, 10, 5)};
  ExpectInvalid(s, "repeated waypoint");
  s.waypoints_m = {Vec3(0, 0, 5), Vec3(15, 0, 5), Vec3(15, 100, 5)};  // needs 10 m, has 15: ok
  EXPECT_NO_THROW((void)MakeTrajectory(s));
  s.waypoints_m = {Vec3(0, 0, 5), Vec3(100, 0, 5), Vec3(100, 15, 5), Vec3(0, 15, 5)};
  ExpectInvalid(s, "too large for leg 1");  // two 10 m roundings on a 15 m leg
  s.waypoints_m = {Vec3(0, 0, 5), Vec3(100, 0, 5), Vec3(50, 0, 5)};
  ExpectInvalid(s, "reverses direction");
  s.waypoints_m = {Vec3(0, 0, 5), Vec3(NAN, 0, 5)};
  ExpectInvalid(s, "not finite");
  s = SquarePolyline();
  s.speed_mps = 0.0;
  ExpectInvalid(s, "speed_mps");
  s.speed_mps = -1.0;
  ExpectInvalid(s, "speed_mps");
  s = SquarePolyline();
  s.turn_radius_m = 0.0;
  ExpectInvalid(s, "turn_radius_m");
}

TEST(TrajectorySpecValidation, HelixRejects) {
  TrajectorySpec s = Helix(1, 0.0);
  s.radius_m = 0.0;
  ExpectInvalid(s, "radius_m");
  s = Helix(1, 0.0);
  s.speed_mps = -0.5;
  ExpectInvalid(s, "speed_mps");
  for (int bad : {0, 2, -3}) {
    s = Helix(bad, 0.0);
    ExpectInvalid(s, "direction");
  }
}

TEST(TrajectorySpecValidation, LawnmowerRejects) {
  TrajectorySpec s = Lawnmower();
  s.spacing_m = 0.0;
  ExpectInvalid(s, "spacing_m");
  s = Lawnmower();
  s.legs = 0;
  ExpectInvalid(s, "legs");
  s = Lawnmower();
  s.leg_length_m = -10.0;
  ExpectInvalid(s, "leg_length_m");
  s = Lawnmower();
  s.speed_mps = 0.0;
  ExpectInvalid(s, "speed_mps");
}

TEST(TrajectorySpecValidation, LineRejectsNonFinite) {
  TrajectorySpec s;
  s.velocity_mps = Vec3(INFINITY, 0, 0);
  ExpectInvalid(s, "velocity_mps");
}

}  // namespace
}  // namespace auvsim
