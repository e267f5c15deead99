// The sweep's effect axes (sweep.hpp): current, navigation drift, actuator limits and the
// mission's turn rate, applied to a run's scenario.
#include <cmath>
#include <numbers>
#include <string>

#include "common/experiments/sweep.hpp"

namespace auvsim::sweep {

namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

void Require(bool ok, Axis axis, const std::string& message) {
  if (!ok) throw SweepError(std::string(AxisOption(axis)), message);
}

}  // namespace

void CheckEffectValue(Axis axis, double v, const Scenario& sc) {
  const std::string sv = FormatValue(v);
  switch (axis) {
    case Axis::kCurrentMps:
      Require(v >= 0.0, axis, "current speed " + sv + " m/s is negative");
      break;
    case Axis::kNavDriftMps:
      Require(v >= 0.0, axis, "navigation drift " + sv + " m/s is negative");
      break;
    case Axis::kActuatorScale:
      Require(v > 0.0, axis, "actuator scale " + sv + " must be > 0");
      Require(sc.vehicle.actuators.present, axis,
              "the vehicle '" + sc.vehicle.name + "' has no actuators block to scale");
      break;
    case Axis::kTurnRateDps: {
      Require(v > 0.0, axis, "turn rate " + sv + " deg/s must be > 0");
      const auto type = sc.leader_trajectory.type;
      Require(type != TrajectorySpec::Type::kLine, axis,
              "the scenario's mission is a straight line: it has no turns (use a circle, "
              "helix, lawnmower or polyline mission)");
      break;
    }
    default:
      break;
  }
}

void ApplyEffects(const PointParams& p, Scenario& sc) {
  if (p.current_mps) {
    sc.current.velocity_mps = Vec3(0.0, *p.current_mps, 0.0);  // towards east
  }
  if (p.nav_drift_mps) {
    sc.navigation.model = NavigationSpec::Model::kDeadReckoning;
    sc.navigation.bias_sigma_mps = *p.nav_drift_mps;
  }
  if (p.actuator_scale) {
    const double k = *p.actuator_scale;
    ActuatorParams& a = sc.vehicle.actuators;
    sc.actuators.model = ActuatorSpec::Model::kPropellerFins;
    a.propeller.max_thrust_n *= k;
    a.propeller.min_thrust_n *= k;
    a.propeller.max_torque_nm *= k;
    a.fins.Yuudr *= k;  // fin lift ~ fin area
    a.fins.Zuuds *= k;
    a.fins.Muuds *= k;
    a.fins.Nuudr *= k;
    a.axis_limits *= k;
  }
  if (p.turn_rate_dps) {
    TrajectorySpec& t = sc.leader_trajectory;
    const double radius = t.speed_mps / (*p.turn_rate_dps * kDegToRad);
    switch (t.type) {
      case TrajectorySpec::Type::kHelix:
        // Keep the start point: the centre moves along the start radius.
        t.center_m +=
            (t.radius_m - radius) * Vec3(std::cos(t.start_angle), std::sin(t.start_angle), 0.0);
        t.radius_m = radius;
        break;
      case TrajectorySpec::Type::kLawnmower:
        t.spacing_m = 2.0 * radius;
        break;
      case TrajectorySpec::Type::kPolyline:
        t.turn_radius_m = radius;
        break;
      case TrajectorySpec::Type::kLine:
        break;
    }
  }
}

}  // namespace auvsim::sweep
