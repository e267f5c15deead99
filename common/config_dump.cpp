// The resolved scenario as YAML that LoadScenario reads back to the same Scenario.
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <string>

#include "common/config_detail.hpp"

namespace auvsim {
using namespace config_detail;  // NOLINT(google-build-using-namespace): internal names

// -------------------------------------------------------------------------------------------------
// Dump.

namespace {

/// The value to write for `si` in a file unit (si = file * factor) that reads back exactly.
double ToFileUnit(double si, double factor) {
  double file = si / factor;
  if (!std::isfinite(file)) return file;
  // The division may land a few ulps away from a value that multiplies back to `si`.
  double up = file;
  double down = file;
  for (int i = 0; i < 64; ++i) {
    if (up * factor == si) return up;
    if (down * factor == si) return down;
    up = std::nextafter(up, HUGE_VAL);
    down = std::nextafter(down, -HUGE_VAL);
  }
  return file;
}

/// step_ms is divided (ms / 1000) when read, not multiplied.
double StepToMs(double step_s) {
  double ms = step_s * 1000.0;
  double up = ms;
  double down = ms;
  for (int i = 0; i < 64; ++i) {
    if (up / 1000.0 == step_s) return up;
    if (down / 1000.0 == step_s) return down;
    up = std::nextafter(up, HUGE_VAL);
    down = std::nextafter(down, -HUGE_VAL);
  }
  return ms;
}

void EmitActuatorParams(YAML::Emitter& out, const ActuatorParams& a) {
  out << YAML::Key << "actuators" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "propeller" << YAML::Value << YAML::BeginMap;
  EmitKeyNum(out, "max_thrust_n", a.propeller.max_thrust_n);
  EmitKeyNum(out, "min_thrust_n", a.propeller.min_thrust_n);
  EmitKeyNum(out, "time_constant_s", a.propeller.time_constant_s);
  EmitKeyNum(out, "roll_torque_per_thrust_m", a.propeller.roll_torque_per_thrust_m);
  EmitKeyNum(out, "max_torque_nm", a.propeller.max_torque_nm);
  out << YAML::EndMap;
  out << YAML::Key << "fins" << YAML::Value << YAML::BeginMap;
  EmitKeyNum(out, "deflection_limit_deg", ToFileUnit(a.fins.deflection_limit, kDegToRad));
  EmitKeyNum(out, "rate_limit_dps", ToFileUnit(a.fins.rate_limit, kDegToRad));
  EmitKeyNum(out, "Yuudr", a.fins.Yuudr);
  EmitKeyNum(out, "Zuuds", a.fins.Zuuds);
  EmitKeyNum(out, "Muuds", a.fins.Muuds);
  EmitKeyNum(out, "Nuudr", a.fins.Nuudr);
  out << YAML::EndMap;
  out << YAML::Key << "axis_limits" << YAML::Value << YAML::BeginMap;
  EmitKeyNum(out, "tauX_n", a.axis_limits(0));
  EmitKeyNum(out, "tauM_nm", a.axis_limits(1));
  EmitKeyNum(out, "tauN_nm", a.axis_limits(2));
  out << YAML::EndMap;
  out << YAML::EndMap;
}

/// The scenario's actuators, current and navigation blocks, each only when it is not the
/// paper's idealisation (so the paper scenarios dump as before).
void EmitEffects(YAML::Emitter& out, const Scenario& s) {
  if (s.actuators.model != ActuatorSpec::Model::kIdeal) {
    out << YAML::Key << "actuators" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "model" << YAML::Value << NameOf(kActuatorModelNames, s.actuators.model);
    out << YAML::EndMap;
  }
  const CurrentSpec c0;
  if (s.current.velocity_mps != c0.velocity_mps || s.current.gm_sigma_mps != c0.gm_sigma_mps ||
      s.current.gm_time_constant_s != c0.gm_time_constant_s) {
    out << YAML::Key << "current" << YAML::Value << YAML::BeginMap;
    EmitKeyList(out, "velocity_mps", s.current.velocity_mps);
    EmitKeyNum(out, "gm_sigma_mps", s.current.gm_sigma_mps);
    EmitKeyNum(out, "gm_time_constant_s", s.current.gm_time_constant_s);
    out << YAML::EndMap;
  }
  const NavigationSpec& n = s.navigation;
  if (n.model != NavigationSpec::Model::kTruth || n.bias_sigma_mps != 0.0 ||
      n.noise_mps_rthz != 0.0 || n.fix_period_s != 0.0 || n.fix_sigma_m != 0.0 ||
      n.fix_blend_s != 0.0) {
    out << YAML::Key << "navigation" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "model" << YAML::Value << NameOf(kNavigationModelNames, n.model);
    EmitKeyNum(out, "bias_sigma_mps", n.bias_sigma_mps);
    EmitKeyNum(out, "noise_mps_rthz", n.noise_mps_rthz);
    if (n.fix_period_s > 0.0) EmitKeyNum(out, "fix_period_s", n.fix_period_s);
    EmitKeyNum(out, "fix_sigma_m", n.fix_sigma_m);
    if (n.fix_blend_s > 0.0) EmitKeyNum(out, "fix_blend_s", n.fix_blend_s);
    out << YAML::EndMap;
  }
}

void EmitVehicle(YAML::Emitter& out, const VehicleParams& p) {
  out << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << p.name;
  EmitKeyNum(out, "weight_n", p.weight_n);
  EmitKeyNum(out, "buoyancy_n", p.buoyancy_n);
  EmitKeyNum(out, "gravity_mps2", p.gravity_mps2);
  EmitKeyList(out, "r_g_m", p.r_g_m);
  EmitKeyList(out, "r_b_m", p.r_b_m);
  EmitKeyList(out, "inertia_kgm2", p.inertia_kgm2);
  const std::pair<const char*, const std::vector<Coefficient>*> groups[] = {
      {"added_mass", &kAddedMass}, {"drag", &kDrag}, {"lift", &kLift}};
  for (const auto& [group, table] : groups) {
    out << YAML::Key << group << YAML::Value << YAML::BeginMap;
    for (const auto& c : *table) EmitKeyNum(out, c.key, p.*c.member);
    out << YAML::EndMap;
  }
  if (p.actuators.present) EmitActuatorParams(out, p.actuators);
  out << YAML::EndMap;
}

/// Writes the controller keys of `g` that differ from `base` (all of them when base is null).
void EmitController(YAML::Emitter& out, const VehicleSpec& g, const VehicleSpec* base) {
  const auto differs = [&](auto get) { return base == nullptr || !(get(g) == get(*base)); };
  out << YAML::BeginMap;
  if (differs([](const VehicleSpec& v) { return v.tracking.rho_x_m; })) {
    EmitKeyNum(out, "rho_x_m", g.tracking.rho_x_m);
  }
  if (differs([](const VehicleSpec& v) { return v.tracking.k; })) {
    EmitKeyNum(out, "k", g.tracking.k);
  }
  if (base == nullptr || g.tracking.h != base->tracking.h) {
    out << YAML::Key << "h" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (Eigen::Index r = 0; r < 3; ++r) EmitList(out, g.tracking.h.row(r));
    out << YAML::EndSeq;
  }
  if (differs([](const VehicleSpec& v) { return v.tracking.xi; })) {
    EmitKeyNum(out, "xi", g.tracking.xi);
  }
  if (differs([](const VehicleSpec& v) { return v.tracking.kappa; })) {
    EmitKeyNum(out, "kappa", g.tracking.kappa);
  }
  if (differs([](const VehicleSpec& v) { return v.tracking.nu_dot_d; })) {
    out << YAML::Key << "nu_dot_d" << YAML::Value << NameOf(kNuDotDNames, g.tracking.nu_dot_d);
  }
  if (base == nullptr || g.virtual_gains.lambda != base->virtual_gains.lambda) {
    EmitKeyList(out, "lambda", g.virtual_gains.lambda);
  }
  if (base == nullptr || g.virtual_gains.mu != base->virtual_gains.mu) {
    EmitKeyList(out, "mu", g.virtual_gains.mu);
  }
  if (base == nullptr || g.virtual_gains.K != base->virtual_gains.K) {
    EmitKeyList(out, "K", g.virtual_gains.K);
  }
  if (differs([](const VehicleSpec& v) { return v.law; })) {
    out << YAML::Key << "law" << YAML::Value << NameOf(kControlLawNames, g.law);
  }
  if (base == nullptr || !(g.autopilot == base->autopilot)) {
    out << YAML::Key << "autopilot" << YAML::Value << YAML::BeginMap;
    for (const auto& k : kAutopilotKeys)
      EmitKeyNum(out, k.key, ToFileUnit(g.autopilot.*k.member, k.unit));
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
}

bool SameController(const VehicleSpec& a, const VehicleSpec& b) {
  return a.tracking.rho_x_m == b.tracking.rho_x_m && a.tracking.k == b.tracking.k &&
         a.tracking.h == b.tracking.h && a.tracking.xi == b.tracking.xi &&
         a.tracking.kappa == b.tracking.kappa && a.tracking.nu_dot_d == b.tracking.nu_dot_d &&
         a.virtual_gains.lambda == b.virtual_gains.lambda &&
         a.virtual_gains.mu == b.virtual_gains.mu && a.virtual_gains.K == b.virtual_gains.K &&
         a.law == b.law && a.autopilot == b.autopilot;
}

void EmitTrajectory(YAML::Emitter& out, const TrajectorySpec& t) {
  out << YAML::BeginMap;
  switch (t.type) {
    case TrajectorySpec::Type::kLine:
      out << YAML::Key << "type" << YAML::Value << "line";
      EmitKeyList(out, "origin_m", t.origin_m);
      EmitKeyList(out, "velocity_mps", t.velocity_mps);
      break;
    case TrajectorySpec::Type::kPolyline:
      out << YAML::Key << "type" << YAML::Value << "polyline";
      out << YAML::Key << "waypoints_m" << YAML::Value << YAML::BeginSeq;
      for (const auto& p : t.waypoints_m) EmitList(out, p);
      out << YAML::EndSeq;
      EmitKeyNum(out, "speed_mps", t.speed_mps);
      EmitKeyNum(out, "turn_radius_m", t.turn_radius_m);
      break;
    case TrajectorySpec::Type::kHelix:
      out << YAML::Key << "type" << YAML::Value << "helix";
      EmitKeyList(out, "center_m", t.center_m);
      EmitKeyNum(out, "radius_m", t.radius_m);
      EmitKeyNum(out, "speed_mps", t.speed_mps);
      EmitKeyNum(out, "start_angle_deg", ToFileUnit(t.start_angle, kDegToRad));
      out << YAML::Key << "direction" << YAML::Value << t.direction;
      EmitKeyNum(out, "vertical_rate_mps", t.vertical_rate_mps);
      break;
    case TrajectorySpec::Type::kLawnmower:
      out << YAML::Key << "type" << YAML::Value << "lawnmower";
      EmitKeyList(out, "origin_m", t.origin_m);
      EmitKeyNum(out, "leg_length_m", t.leg_length_m);
      EmitKeyNum(out, "spacing_m", t.spacing_m);
      out << YAML::Key << "legs" << YAML::Value << t.legs;
      EmitKeyNum(out, "speed_mps", t.speed_mps);
      EmitKeyNum(out, "heading_deg", ToFileUnit(t.heading, kDegToRad));
      break;
  }
  out << YAML::EndMap;
}

void EmitLinkSchedule(YAML::Emitter& out, const Scenario& s) {
  if (!s.link_schedule.empty()) {
    out << YAML::Key << "link_schedule" << YAML::Value << YAML::BeginSeq;
    for (const auto& e : s.link_schedule) {
      out << YAML::BeginMap;
      EmitKeyNum(out, "at_s", e.at_s);
      if (e.duration_s) EmitKeyNum(out, "duration_s", *e.duration_s);
      out << YAML::Key << "links" << YAML::Value << e.links;
      // Inline, as resolved: the dump runs the same profile wherever it is read.
      out << YAML::Key << "profile" << YAML::Value << YAML::Load(e.profile_yaml);
      out << YAML::EndMap;
    }
    out << YAML::EndSeq;
  }
}

/// Each vehicle; its controller only where it differs from `defaults_holder`'s.
void EmitVehicles(YAML::Emitter& out, const Scenario& s, const VehicleSpec& defaults_holder) {
  out << YAML::Key << "vehicles" << YAML::Value << YAML::BeginSeq;
  for (const auto& v : s.vehicles) {
    out << YAML::BeginMap;
    out << YAML::Key << "id" << YAML::Value << v.id;
    if (v.leader) {
      out << YAML::Key << "leader" << YAML::Value << *v.leader;
      EmitKeyList(out, "offset_m", v.offset_m);
    }
    out << YAML::Key << "leader_input" << YAML::Value << NameOf(kLeaderInputNames, v.leader_input);
    out << YAML::Key << "virtual_init" << YAML::Value << NameOf(kVirtualInitNames, v.virtual_init);
    out << YAML::Key << "initial" << YAML::Value << YAML::BeginMap;
    EmitKeyList(out, "position_m", v.initial.position_m);
    Vec3 euler_deg;
    for (Eigen::Index i = 0; i < 3; ++i)
      euler_deg(i) = ToFileUnit(v.initial.euler_rad(i), kDegToRad);
    EmitKeyList(out, "euler_deg", euler_deg);
    EmitKeyList(out, "nu", v.initial.nu);
    out << YAML::EndMap;
    if (!SameController(v, defaults_holder)) {
      out << YAML::Key << "controller" << YAML::Value;
      EmitController(out, v, &defaults_holder);
    }
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
}

}  // namespace

std::string DumpScenario(const Scenario& s) {
  YAML::Emitter out;
  out << YAML::Comment("Resolved scenario (every default filled in; vehicle inline).");
  out << YAML::Newline;
  if (!s.source_file.empty())
    out << YAML::Comment("source_file: " + s.source_file) << YAML::Newline;
  if (!s.vehicle_file.empty()) {
    out << YAML::Comment("vehicle_file: " + s.vehicle_file) << YAML::Newline;
  }
  out << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << s.name;
  out << YAML::Key << "seed" << YAML::Value << std::to_string(s.seed);
  EmitKeyNum(out, "duration_s", s.duration_s);
  EmitKeyNum(out, "step_ms", StepToMs(s.step_s));
  EmitKeyNum(out, "record_hz", s.record_hz);
  EmitKeyNum(out, "monitor_hz", s.monitor_hz);
  out << YAML::Key << "vehicle" << YAML::Value;
  EmitVehicle(out, s.vehicle);

  // The top-level controller holds the first vehicle's gains (or the defaults); each vehicle
  // writes only the keys where it differs.
  const VehicleSpec defaults_holder = s.vehicles.empty() ? VehicleSpec{} : s.vehicles.front();
  out << YAML::Key << "controller" << YAML::Value;
  EmitController(out, defaults_holder, nullptr);

  out << YAML::Key << "leader_trajectory" << YAML::Value;
  EmitTrajectory(out, s.leader_trajectory);

  out << YAML::Key << "communication" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "mode" << YAML::Value << NameOf(kModeNames, s.communication.mode);
  EmitKeyNum(out, "rate_hz", s.communication.rate_hz);
  out << YAML::Key << "link_profile" << YAML::Value << s.communication.link_profile;
  out << YAML::EndMap;

  out << YAML::Key << "metrics" << YAML::Value << YAML::BeginMap;
  EmitKeyNum(out, "transient_s", s.metrics.transient_s);
  EmitKeyNum(out, "settle_threshold_m", s.metrics.settle_threshold_m);
  EmitKeyNum(out, "tolerance_m", s.metrics.tolerance_m);
  EmitKeyNum(out, "hold_limit_m", s.metrics.hold_limit_m);
  out << YAML::EndMap;
  EmitEffects(out, s);

  EmitLinkSchedule(out, s);
  EmitVehicles(out, s, defaults_holder);
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace auvsim
