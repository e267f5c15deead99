// Desired trajectories of the global leader (see trajectory.hpp).
//
// Every shape is evaluated analytically: p, v and a come from closed forms, never from
// finite differences. Finite paths (polyline, lawnmower) are precomputed in the constructor
// as a list of constant-speed segments (straight lines and circular arcs), so Eval only does a
// binary search and a few trigonometric calls: it allocates nothing and keeps no mutable state,
// which makes a const trajectory safe to share between threads.
#include "common/model/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace auvsim {
namespace {

// Consecutive waypoints closer than this are treated as repeated (m).
constexpr double kMinLegLength = 1e-9;
// Corners whose direction changes by less than this are treated as straight (rad).
constexpr double kMinTurnAngle = 1e-9;
// Relative slack when checking that two corner roundings fit on one leg: a leg that is used
// up exactly (tangent lengths summing to the leg length) is legal, rounding error aside.
constexpr double kLegFitSlack = 1e-9;

std::string Format(const Vec3& x) {
  std::ostringstream os;
  os << "[" << x.x() << ", " << x.y() << ", " << x.z() << "]";
  return os.str();
}

void Require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("trajectory: " + what);
}

bool Finite(const Vec3& x) { return x.allFinite(); }

void RequirePositive(double value, const char* name) {
  if (!(std::isfinite(value) && value > 0.0)) {
    std::ostringstream os;
    os << name << " must be a finite positive number (got " << value << ")";
    Require(false, os.str());
  }
}

// ---------------------------------------------------------------------------------------------
// kLine, eq. (36): p(t) = origin + velocity t.

class LineTrajectory final : public DesiredTrajectory {
 public:
  LineTrajectory(const Vec3& origin, const Vec3& velocity) : origin_(origin), velocity_(velocity) {}

  [[nodiscard]] TrajectoryPoint Eval(double t) const override {
    return {origin_ + velocity_ * t, velocity_, Vec3::Zero()};
  }

 private:
  Vec3 origin_;
  Vec3 velocity_;
};

// ---------------------------------------------------------------------------------------------
// kHelix: angle theta(t) = start_angle + direction * omega * t from north towards east, with
// omega = speed / radius; p = c + R [cos theta, sin theta, 0] + [0, 0, vz t].

class HelixTrajectory final : public DesiredTrajectory {
 public:
  explicit HelixTrajectory(const TrajectorySpec& s)
      : center_(s.center_m),
        radius_(s.radius_m),
        start_angle_(s.start_angle),
        omega_(static_cast<double>(s.direction) * s.speed_mps / s.radius_m),
        vertical_rate_(s.vertical_rate_mps) {}

  [[nodiscard]] TrajectoryPoint Eval(double t) const override {
    const double theta = start_angle_ + omega_ * t;
    const double c = std::cos(theta);
    const double s = std::sin(theta);
    TrajectoryPoint out;
    out.p = center_ + Vec3(radius_ * c, radius_ * s, vertical_rate_ * t);
    out.v = Vec3(-radius_ * omega_ * s, radius_ * omega_ * c, vertical_rate_);
    out.a = Vec3(-radius_ * omega_ * omega_ * c, -radius_ * omega_ * omega_ * s, 0.0);
    return out;
  }

 private:
  Vec3 center_;
  double radius_;
  double start_angle_;
  double omega_;  // signed angular rate (rad/s)
  double vertical_rate_;
};

// ---------------------------------------------------------------------------------------------
// Segmented constant-speed paths (kPolyline, kLawnmower).

struct Segment {
  enum class Kind { kStraight, kArc };
  Kind kind = Kind::kStraight;
  double t0 = 0.0;        // start time (s)
  double duration = 0.0;  // (s)
  // kStraight: p = origin + dir * speed * tau.
  // kArc: p = origin + radius (cos(omega tau) e1 + sin(omega tau) e2), with `origin` the centre,
  // e1 the unit vector from the centre to the start point, e2 the unit start tangent.
  Vec3 origin = Vec3::Zero();
  Vec3 e1 = Vec3::UnitX();
  Vec3 e2 = Vec3::UnitY();
  double speed = 0.0;   // (m/s)
  double radius = 0.0;  // (m), arcs only
  double omega = 0.0;   // speed / radius (rad/s), arcs only

  [[nodiscard]] TrajectoryPoint At(double tau) const {
    TrajectoryPoint out;
    if (kind == Kind::kStraight) {
      out.p = origin + e1 * (speed * tau);
      out.v = e1 * speed;
      out.a.setZero();
    } else {
      const double c = std::cos(omega * tau);
      const double s = std::sin(omega * tau);
      out.p = origin + radius * (c * e1 + s * e2);
      out.v = (radius * omega) * (-s * e1 + c * e2);
      out.a = (-radius * omega * omega) * (c * e1 + s * e2);
    }
    return out;
  }
};

/// Accumulates segments at one constant speed, keeping track of time.
class PathBuilder {
 public:
  explicit PathBuilder(double speed) : speed_(speed) {}

  void AddStraight(const Vec3& from, const Vec3& to) {
    const Vec3 d = to - from;
    const double length = d.norm();
    if (length <= kMinLegLength) return;  // a leg used up exactly by its two roundings
    Segment seg;
    seg.kind = Segment::Kind::kStraight;
    seg.t0 = t_;
    seg.duration = length / speed_;
    seg.origin = from;
    seg.e1 = d / length;
    seg.speed = speed_;
    Push(seg);
  }

  /// An arc of `angle` rad about `center`, starting at center + radius * e1 with tangent e2.
  void AddArc(const Vec3& center, const Vec3& e1, const Vec3& e2, double radius, double angle) {
    Segment seg;
    seg.kind = Segment::Kind::kArc;
    seg.t0 = t_;
    seg.duration = radius * angle / speed_;
    seg.origin = center;
    seg.e1 = e1;
    seg.e2 = e2;
    seg.speed = speed_;
    seg.radius = radius;
    seg.omega = speed_ / radius;
    Push(seg);
  }

  std::vector<Segment> Take() && { return std::move(segments_); }

 private:
  void Push(const Segment& seg) {
    segments_.push_back(seg);
    t_ += seg.duration;
  }

  double speed_;
  double t_ = 0.0;
  std::vector<Segment> segments_;
};

class SegmentedTrajectory final : public DesiredTrajectory {
 public:
  explicit SegmentedTrajectory(std::vector<Segment> segments) : segments_(std::move(segments)) {
    Require(!segments_.empty(), "internal error: path has no segments");
    const Segment& first = segments_.front();
    const Segment& last = segments_.back();
    start_ = first.At(0.0);
    end_ = last.At(last.duration);
    t_end_ = last.t0 + last.duration;
  }

  [[nodiscard]] TrajectoryPoint Eval(double t) const override {
    // Outside the path: continue straight at the start / end velocity.
    if (t <= 0.0) return {start_.p + start_.v * t, start_.v, Vec3::Zero()};
    if (t >= t_end_) return {end_.p + end_.v * (t - t_end_), end_.v, Vec3::Zero()};
    // The last segment whose start time is <= t.
    const auto it = std::ranges::upper_bound(segments_, t, {}, &Segment::t0);
    const Segment& seg = *std::prev(it);
    return seg.At(t - seg.t0);
  }

 private:
  std::vector<Segment> segments_;  // sorted by t0, contiguous in time
  TrajectoryPoint start_;
  TrajectoryPoint end_;
  double t_end_ = 0.0;
};

// kPolyline: straight legs between waypoints; every interior corner is replaced by the arc of
// radius R tangent to both legs. For a direction change phi the arc starts and ends at the
// tangent distance R tan(phi / 2) from the waypoint, lies in the plane of the two legs and
// sweeps phi.
std::vector<Segment> BuildPolyline(const TrajectorySpec& s) {
  const auto& w = s.waypoints_m;
  Require(w.size() >= 2,
          "polyline needs at least 2 waypoints (got " + std::to_string(w.size()) + ")");
  RequirePositive(s.speed_mps, "polyline speed_mps");
  RequirePositive(s.turn_radius_m, "polyline turn_radius_m");
  const double R = s.turn_radius_m;
  const std::size_t n = w.size();

  std::vector<Vec3> dir(n - 1);    // unit direction of leg i (w[i] -> w[i+1])
  std::vector<double> len(n - 1);  // length of leg i
  for (std::size_t i = 0; i < n; ++i) {
    Require(Finite(w[i]), "polyline waypoint " + std::to_string(i) + " is not finite");
  }
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const Vec3 d = w[i + 1] - w[i];
    len[i] = d.norm();
    Require(len[i] > kMinLegLength, "polyline waypoints " + std::to_string(i) + " and " +
                                        std::to_string(i + 1) + " coincide (" + Format(w[i]) +
                                        "): repeated waypoint");
    dir[i] = d / len[i];
  }

  // Corner k (at waypoint k, 1 <= k <= n-2): turn angle, tangent length, in-plane normal.
  std::vector<double> phi(n, 0.0);
  std::vector<double> tangent(n, 0.0);
  std::vector<Vec3> normal(n, Vec3::Zero());
  for (std::size_t k = 1; k + 1 < n; ++k) {
    const Vec3& u_in = dir[k - 1];
    const Vec3& u_out = dir[k];
    phi[k] = std::atan2(u_in.cross(u_out).norm(), u_in.dot(u_out));
    if (phi[k] < kMinTurnAngle) continue;  // straight through
    Require(phi[k] < std::numbers::pi - 1e-6,
            "polyline reverses direction at waypoint " + std::to_string(k) + " " + Format(w[k]) +
                ": a 180 deg turn cannot be rounded by a tangent arc");
    tangent[k] = R * std::tan(0.5 * phi[k]);
    normal[k] = (u_out - u_out.dot(u_in) * u_in).normalized();
  }
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double need = tangent[i] + tangent[i + 1];
    if (need > len[i] * (1.0 + kLegFitSlack)) {
      std::ostringstream os;
      os << "polyline turn_radius_m " << R << " is too large for leg " << i << " (waypoints " << i
         << " -> " << i + 1 << ", length " << len[i] << " m): the corner roundings need " << need
         << " m of it";
      Require(false, os.str());
    }
  }

  PathBuilder b(s.speed_mps);
  Vec3 cursor = w[0];
  for (std::size_t k = 1; k + 1 < n; ++k) {
    if (tangent[k] == 0.0) continue;
    const Vec3 arc_start = w[k] - tangent[k] * dir[k - 1];
    b.AddStraight(cursor, arc_start);
    b.AddArc(arc_start + R * normal[k], -normal[k], dir[k - 1], R, phi[k]);
    cursor = w[k] + tangent[k] * dir[k];
  }
  b.AddStraight(cursor, w[n - 1]);
  return std::move(b).Take();
}

// kLawnmower: leg k runs along +heading (k even) or -heading (k odd); after each leg but the
// last a semicircle of radius spacing/2 moves the path one spacing to starboard of `heading`.
std::vector<Segment> BuildLawnmower(const TrajectorySpec& s) {
  RequirePositive(s.speed_mps, "lawnmower speed_mps");
  RequirePositive(s.leg_length_m, "lawnmower leg_length_m");
  RequirePositive(s.spacing_m, "lawnmower spacing_m");
  Require(s.legs >= 1, "lawnmower legs must be >= 1 (got " + std::to_string(s.legs) + ")");
  Require(Finite(s.origin_m), "lawnmower origin_m is not finite");
  Require(std::isfinite(s.heading), "lawnmower heading is not finite");

  const Vec3 along(std::cos(s.heading), std::sin(s.heading), 0.0);
  const Vec3 starboard(-std::sin(s.heading), std::cos(s.heading), 0.0);  // heading + 90 deg
  const double r = 0.5 * s.spacing_m;

  PathBuilder b(s.speed_mps);
  Vec3 start = s.origin_m;
  for (int k = 0; k < s.legs; ++k) {
    const Vec3 dir = (k % 2 == 0) ? along : Vec3(-along);
    const Vec3 end = start + s.leg_length_m * dir;
    b.AddStraight(start, end);
    if (k + 1 < s.legs) {
      b.AddArc(end + r * starboard, -starboard, dir, r, std::numbers::pi);
      start = end + s.spacing_m * starboard;
    }
  }
  return std::move(b).Take();
}

}  // namespace

std::unique_ptr<DesiredTrajectory> MakeTrajectory(const TrajectorySpec& spec) {
  switch (spec.type) {
    case TrajectorySpec::Type::kLine:
      Require(Finite(spec.origin_m), "line origin_m is not finite");
      Require(Finite(spec.velocity_mps), "line velocity_mps is not finite");
      return std::make_unique<LineTrajectory>(spec.origin_m, spec.velocity_mps);
    case TrajectorySpec::Type::kPolyline:
      return std::make_unique<SegmentedTrajectory>(BuildPolyline(spec));
    case TrajectorySpec::Type::kHelix:
      RequirePositive(spec.radius_m, "helix radius_m");
      RequirePositive(spec.speed_mps, "helix speed_mps");
      Require(spec.direction == 1 || spec.direction == -1,
              "helix direction must be +1 or -1 (got " + std::to_string(spec.direction) + ")");
      Require(Finite(spec.center_m), "helix center_m is not finite");
      Require(std::isfinite(spec.start_angle), "helix start_angle is not finite");
      Require(std::isfinite(spec.vertical_rate_mps), "helix vertical_rate_mps is not finite");
      return std::make_unique<HelixTrajectory>(spec);
    case TrajectorySpec::Type::kLawnmower:
      return std::make_unique<SegmentedTrajectory>(BuildLawnmower(spec));
  }
  throw std::invalid_argument("trajectory: unknown trajectory type");
}

}  // namespace auvsim
