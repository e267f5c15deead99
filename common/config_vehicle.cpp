// Vehicle files (and the inline `vehicle:` of a scenario): the keys are listed at the top of
// config.cpp.
#include <string>
#include <vector>

#include "common/config_detail.hpp"

namespace auvsim::config_detail {
namespace {

std::vector<std::string> KeysOf(const std::vector<Coefficient>& table) {
  std::vector<std::string> keys;
  for (const auto& c : table) keys.emplace_back(c.key);
  return keys;
}

void ReadCoefficients(MapView& parent, const char* group, const std::vector<Coefficient>& table,
                      VehicleParams* p) {
  const auto node = parent.Require(group);
  if (!node) return;
  MapView m(parent.ctx(), *node, parent.Path(group), KeysOf(table));
  if (!m.valid()) return;
  for (const auto& c : table) {
    Field<double>(m, c.key, &(p->*c.member), true, c.diagonal ? kNonPositive : Check<double>{});
  }
  m.Finish();
}

// The vehicle file's optional `actuators:` block (actuators.hpp).
const Check<double> kNonZero = [](const double& v) -> std::optional<std::string> {
  if (v != 0.0) return std::nullopt;
  return "must not be 0 (the fin would have no authority)";
};

void ReadPropeller(MapView& parent, PropellerParams* p) {
  const auto node = parent.Require("propeller");
  if (!node) return;
  MapView m(parent.ctx(), *node, parent.Path("propeller"),
            {"max_thrust_n", "min_thrust_n", "time_constant_s", "roll_torque_per_thrust_m",
             "max_torque_nm"});
  if (!m.valid()) return;
  Field<double>(m, "max_thrust_n", &p->max_thrust_n, true, kPositive);
  Field<double>(m, "min_thrust_n", &p->min_thrust_n, true,
                [](const double& v) -> std::optional<std::string> {
                  if (v <= 0.0) return std::nullopt;
                  return "must be <= 0 (the reverse-thrust limit; 0: no reverse), got " + Num(v);
                });
  Field<double>(m, "time_constant_s", &p->time_constant_s, true, kNonNegative);
  Field<double>(m, "roll_torque_per_thrust_m", &p->roll_torque_per_thrust_m, true);
  Field<double>(m, "max_torque_nm", &p->max_torque_nm, true, kPositive);
  m.Finish();
}

void ReadFins(MapView& parent, FinParams* f) {
  const auto node = parent.Require("fins");
  if (!node) return;
  MapView m(parent.ctx(), *node, parent.Path("fins"),
            {"deflection_limit_deg", "rate_limit_dps", "Yuudr", "Zuuds", "Muuds", "Nuudr"});
  if (!m.valid()) return;
  double limit_deg = 0.0;
  if (Field<double>(m, "deflection_limit_deg", &limit_deg, true,
                    [](const double& v) -> std::optional<std::string> {
                      if (v > 0.0 && v < 90.0) return std::nullopt;
                      return "must be > 0 and < 90 deg, got " + Num(v);
                    })) {
    f->deflection_limit = limit_deg * kDegToRad;
  }
  double rate_dps = 0.0;
  if (Field<double>(m, "rate_limit_dps", &rate_dps, true, kPositive)) {
    f->rate_limit = rate_dps * kDegToRad;
  }
  Field<double>(m, "Yuudr", &f->Yuudr, true);
  Field<double>(m, "Zuuds", &f->Zuuds, true);
  Field<double>(m, "Muuds", &f->Muuds, true, kNonZero);
  Field<double>(m, "Nuudr", &f->Nuudr, true, kNonZero);
  m.Finish();
}

void ReadActuatorParams(MapView& parent, ActuatorParams* a) {
  const auto node = parent.Get("actuators");
  if (!node) return;
  MapView m(parent.ctx(), *node, parent.Path("actuators"), {"propeller", "fins", "axis_limits"});
  if (!m.valid()) return;
  a->present = true;
  ReadPropeller(m, &a->propeller);
  ReadFins(m, &a->fins);
  if (const auto lim = m.Require("axis_limits")) {
    MapView l(m.ctx(), *lim, m.Path("axis_limits"), {"tauX_n", "tauM_nm", "tauN_nm"});
    if (l.valid()) {
      Field<double>(l, "tauX_n", &a->axis_limits(0), true, kPositive);
      Field<double>(l, "tauM_nm", &a->axis_limits(1), true, kPositive);
      Field<double>(l, "tauN_nm", &a->axis_limits(2), true, kPositive);
      l.Finish();
    }
  }
  m.Finish();
}

}  // namespace

void ReadVehicle(Ctx& ctx, const YAML::Node& node, const std::string& path,
                 const std::string& default_name, VehicleParams* p) {
  MapView m(ctx, node, path,
            {"name", "weight_n", "buoyancy_n", "gravity_mps2", "r_g_m", "r_b_m", "inertia_kgm2",
             "added_mass", "drag", "lift", "actuators"});
  if (!m.valid()) return;
  p->name = default_name;
  Field<std::string>(m, "name", &p->name, false,
                     [](const std::string& s) -> std::optional<std::string> {
                       if (!s.empty()) return std::nullopt;
                       return "must not be empty";
                     });
  Field<double>(m, "weight_n", &p->weight_n, true, kPositive);
  Field<double>(m, "buoyancy_n", &p->buoyancy_n, true, kPositive);
  Field<double>(m, "gravity_mps2", &p->gravity_mps2, false, kPositive);
  Field<Vec3>(m, "r_g_m", &p->r_g_m, true);
  Field<Vec3>(m, "r_b_m", &p->r_b_m, false);
  Field<Vec3>(m, "inertia_kgm2", &p->inertia_kgm2, true, kAllPositive);
  ReadCoefficients(m, "added_mass", kAddedMass, p);
  ReadCoefficients(m, "drag", kDrag, p);
  ReadCoefficients(m, "lift", kLift, p);
  ReadActuatorParams(m, &p->actuators);
  m.Finish();
}

}  // namespace auvsim::config_detail
