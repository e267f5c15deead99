// Vehicle files (and the inline `vehicle:` of a scenario): reading (the keys are listed at the
// top of config.cpp), writing (the dump's inline vehicle) and comparing.
#include <string>
#include <vector>

#include "common/config/config_detail.hpp"
#include "common/config/config_schema.hpp"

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
  Field<std::string>(m, "name", &p->name, false, kNotEmpty);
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

// ---------------------------------------------------------------------------------------------
// Writing and comparing.

namespace {

/// A member of a vehicle block, its key and its file unit.
template <class S>
struct Member {
  const char* key;
  double S::*member;
  Unit unit = kAsIs;
};

template <class S, std::size_t N>
void DiffMembers(const Member<S> (&table)[N], const S& a, const S& b, const std::string& path,
                 Differences& out) {
  for (const auto& m : table) {
    if (a.*m.member != b.*m.member) {
      out.push_back(
          {Join(path, m.key), Num(ToFile(a.*m.member, m.unit)), Num(ToFile(b.*m.member, m.unit))});
    }
  }
}

const Member<PropellerParams> kPropellerMembers[] = {
    {"max_thrust_n", &PropellerParams::max_thrust_n},
    {"min_thrust_n", &PropellerParams::min_thrust_n},
    {"time_constant_s", &PropellerParams::time_constant_s},
    {"roll_torque_per_thrust_m", &PropellerParams::roll_torque_per_thrust_m},
    {"max_torque_nm", &PropellerParams::max_torque_nm}};
const Member<FinParams> kFinMembers[] = {
    {"deflection_limit_deg", &FinParams::deflection_limit, kDegrees},
    {"rate_limit_dps", &FinParams::rate_limit, kDegrees},
    {"Yuudr", &FinParams::Yuudr},
    {"Zuuds", &FinParams::Zuuds},
    {"Muuds", &FinParams::Muuds},
    {"Nuudr", &FinParams::Nuudr}};

template <class S, std::size_t N>
void WriteMembers(YAML::Emitter& out, const char* key, const Member<S> (&table)[N], const S& s) {
  out << YAML::Key << key << YAML::Value << YAML::BeginMap;
  for (const auto& m : table) EmitKeyNum(out, m.key, ToFile(s.*m.member, m.unit));
  out << YAML::EndMap;
}

void WriteActuatorParams(YAML::Emitter& out, const ActuatorParams& a) {
  out << YAML::Key << "actuators" << YAML::Value << YAML::BeginMap;
  WriteMembers(out, "propeller", kPropellerMembers, a.propeller);
  WriteMembers(out, "fins", kFinMembers, a.fins);
  out << YAML::Key << "axis_limits" << YAML::Value << YAML::BeginMap;
  EmitKeyNum(out, "tauX_n", a.axis_limits(0));
  EmitKeyNum(out, "tauM_nm", a.axis_limits(1));
  EmitKeyNum(out, "tauN_nm", a.axis_limits(2));
  out << YAML::EndMap;
  out << YAML::EndMap;
}

template <class T>
void DiffValue(const T& a, const T& b, const std::string& path, Differences& out) {
  if (!(a == b)) out.push_back({path, Show(a), Show(b)});
}

void DiffActuatorParams(const ActuatorParams& a, const ActuatorParams& b, const std::string& path,
                        Differences& out) {
  if (a.present != b.present) {
    out.push_back({path, a.present ? "present" : "absent", b.present ? "present" : "absent"});
    return;
  }
  DiffMembers(kPropellerMembers, a.propeller, b.propeller, Join(path, "propeller"), out);
  DiffMembers(kFinMembers, a.fins, b.fins, Join(path, "fins"), out);
  DiffValue(a.axis_limits, b.axis_limits, Join(path, "axis_limits"), out);
}

}  // namespace

void WriteVehicle(YAML::Emitter& out, const VehicleParams& p) {
  out << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << p.name;
  EmitKeyNum(out, "weight_n", p.weight_n);
  EmitKeyNum(out, "buoyancy_n", p.buoyancy_n);
  EmitKeyNum(out, "gravity_mps2", p.gravity_mps2);
  EmitKeyList(out, "r_g_m", p.r_g_m);
  EmitKeyList(out, "r_b_m", p.r_b_m);
  EmitKeyList(out, "inertia_kgm2", p.inertia_kgm2);
  for (const auto& [group, table] : kCoefficientGroups) {
    out << YAML::Key << group << YAML::Value << YAML::BeginMap;
    for (const auto& c : *table) EmitKeyNum(out, c.key, p.*c.member);
    out << YAML::EndMap;
  }
  if (p.actuators.present) WriteActuatorParams(out, p.actuators);
  out << YAML::EndMap;
}

void DiffVehicle(const VehicleParams& a, const VehicleParams& b, const std::string& path,
                 Differences& out) {
  DiffValue(a.name, b.name, Join(path, "name"), out);
  DiffValue(a.weight_n, b.weight_n, Join(path, "weight_n"), out);
  DiffValue(a.buoyancy_n, b.buoyancy_n, Join(path, "buoyancy_n"), out);
  DiffValue(a.gravity_mps2, b.gravity_mps2, Join(path, "gravity_mps2"), out);
  DiffValue(a.r_g_m, b.r_g_m, Join(path, "r_g_m"), out);
  DiffValue(a.r_b_m, b.r_b_m, Join(path, "r_b_m"), out);
  DiffValue(a.inertia_kgm2, b.inertia_kgm2, Join(path, "inertia_kgm2"), out);
  for (const auto& [group, table] : kCoefficientGroups) {
    for (const auto& c : *table) {
      DiffValue(a.*c.member, b.*c.member, Join(path, std::string(group) + "." + c.key), out);
    }
  }
  DiffActuatorParams(a.actuators, b.actuators, Join(path, "actuators"), out);
}

}  // namespace auvsim::config_detail
