// The scenario schema, part 3: the vehicle (a vehicle file, or the inline `vehicle:` of a
// scenario, with the same keys). Each key is declared once here, as the scenario's are
// (config_schema.hpp): the tables below drive reading, the dump's inline vehicle, comparing and
// the `vehicle.*` rows of the key table.
#include <string>
#include <vector>

#include "common/config/config_detail.hpp"
#include "common/config/config_schema.hpp"

namespace auvsim::config_detail {
namespace {

using VP = VehicleParams;

/// The coefficients of one group of a vehicle file, in file order.
struct Coefficient {
  const char* key;
  double VehicleParams::*member;
  bool diagonal;     // must be <= 0 (a positive M_A diagonal / dissipative drag)
  const char* unit;  // SI unit, for the docs
};

const std::vector<Coefficient> kAddedMass = {
    {"Xudot", &VP::Xudot, true, "kg"},        {"Yvdot", &VP::Yvdot, true, "kg"},
    {"Yrdot", &VP::Yrdot, false, "kg m/rad"}, {"Zwdot", &VP::Zwdot, true, "kg"},
    {"Zqdot", &VP::Zqdot, false, "kg m/rad"}, {"Kpdot", &VP::Kpdot, true, "kg m^2/rad"},
    {"Mwdot", &VP::Mwdot, false, "kg m"},     {"Mqdot", &VP::Mqdot, true, "kg m^2/rad"},
    {"Nvdot", &VP::Nvdot, false, "kg m"},     {"Nrdot", &VP::Nrdot, true, "kg m^2/rad"}};
const std::vector<Coefficient> kDrag = {
    {"Xuu", &VP::Xuu, true, "kg/m"},        {"Yvv", &VP::Yvv, true, "kg/m"},
    {"Yrr", &VP::Yrr, false, "kg m/rad^2"}, {"Zww", &VP::Zww, true, "kg/m"},
    {"Zqq", &VP::Zqq, false, "kg m/rad^2"}, {"Kpp", &VP::Kpp, true, "kg m^2/rad^2"},
    {"Mww", &VP::Mww, false, "kg"},         {"Mqq", &VP::Mqq, true, "kg m^2/rad^2"},
    {"Nvv", &VP::Nvv, false, "kg"},         {"Nrr", &VP::Nrr, true, "kg m^2/rad^2"}};
const std::vector<Coefficient> kLift = {
    {"Yuv", &VP::Yuv, false, "kg/m"}, {"Yur", &VP::Yur, false, "kg/rad"},
    {"Zuw", &VP::Zuw, false, "kg/m"}, {"Zuq", &VP::Zuq, false, "kg/rad"},
    {"Muw", &VP::Muw, false, "kg"},   {"Muq", &VP::Muq, false, "kg m/rad"},
    {"Nuv", &VP::Nuv, false, "kg"},   {"Nur", &VP::Nur, false, "kg m/rad"}};

/// The keys of one coefficient group: each required, the diagonal ones <= 0.
Block<VP> CoefficientBlock(const std::vector<Coefficient>& table, const char* what) {
  Block<VP> b;
  for (const auto& c : table) {
    const Bound<double> bound = c.diagonal ? Bound<double>{kNonPositive, "<= 0"} : Any<double>();
    b.keys.push_back(Value<VP, double>(c.key, M(c.member), bound,
                                       std::string(what) + " " + c.key + " (" + c.unit + ")")
                         .Required());
  }
  return b;
}
const Block<VP>& AddedMassBlock() {
  static const Block<VP> b = CoefficientBlock(kAddedMass, "added mass");
  return b;
}
const Block<VP>& DragBlock() {
  static const Block<VP> b = CoefficientBlock(kDrag, "quadratic drag");
  return b;
}
const Block<VP>& LiftBlock() {
  static const Block<VP> b = CoefficientBlock(kLift, "speed-linear lift");
  return b;
}

/// The vehicle itself: a coefficient group is a mapping over the same struct.
Lens<VP, VP> Self() {
  return [](VP& p) -> VP& { return p; };
}

// ---------------------------------------------------------------------------------------------
// The optional `actuators:` block (actuators.hpp).

const Check<double> kNonZero = [](const double& v) -> std::optional<std::string> {
  if (v != 0.0) return std::nullopt;
  return "must not be 0 (the fin would have no authority)";
};

const Block<PropellerParams>& PropellerBlock() {
  using P = PropellerParams;
  static const Block<P> b{
      .keys = {
          Value<P, double>("max_thrust_n", M(&P::max_thrust_n), Positive(),
                           "forward thrust limit (N)")
              .Required(),
          Value<P, double>("min_thrust_n", M(&P::min_thrust_n),
                           {[](const double& v) -> std::optional<std::string> {
                              if (v <= 0.0) return std::nullopt;
                              return "must be <= 0 (the reverse-thrust limit; 0: no reverse), "
                                     "got " +
                                     Num(v);
                            },
                            "<= 0"},
                           "reverse thrust limit (N; 0: no reverse)")
              .Required(),
          Value<P, double>("time_constant_s", M(&P::time_constant_s), NonNegative(),
                           "first-order thrust response (s; 0: instant)")
              .Required(),
          Value<P, double>("roll_torque_per_thrust_m", M(&P::roll_torque_per_thrust_m),
                           Any<double>(), "the propeller's roll reaction torque per thrust (N m/N)")
              .Required(),
          Value<P, double>("max_torque_nm", M(&P::max_torque_nm), Positive(),
                           "\\|roll reaction torque\\| limit (N m): bounds the thrust too")
              .Required()}};
  return b;
}

const Block<FinParams>& FinsBlock() {
  using F = FinParams;
  static const Block<F> b{
      .keys = {Value<F, double>("deflection_limit_deg", M(&F::deflection_limit),
                                {[](const double& v) -> std::optional<std::string> {
                                   if (v > 0.0 && v < 90.0) return std::nullopt;
                                   return "must be > 0 and < 90 deg, got " + Num(v);
                                 },
                                 "(0, 90)"},
                                "\\|fin angle\\| limit (deg)", kDegrees)
                   .Required(),
               Value<F, double>("rate_limit_dps", M(&F::rate_limit), Positive(),
                                "\\|fin rate\\| limit (deg/s)", kDegrees)
                   .Required(),
               Value<F, double>("Yuudr", M(&F::Yuudr), Any<double>(),
                                "rudder lift: Y = Yuudr u\\|u\\| delta_r (kg/(m rad))")
                   .Required(),
               Value<F, double>("Zuuds", M(&F::Zuuds), Any<double>(),
                                "stern-plane lift: Z = Zuuds u\\|u\\| delta_s (kg/(m rad))")
                   .Required(),
               Value<F, double>("Muuds", M(&F::Muuds), {kNonZero, "!= 0"},
                                "stern-plane pitch moment: M = Muuds u\\|u\\| delta_s (kg/rad)")
                   .Required(),
               Value<F, double>("Nuudr", M(&F::Nuudr), {kNonZero, "!= 0"},
                                "rudder yaw moment: N = Nuudr u\\|u\\| delta_r (kg/rad)")
                   .Required()}};
  return b;
}

/// Element i of a vector.
Lens<Vec3, double> Element(Eigen::Index i) {
  return [i](Vec3& v) -> double& { return v(i); };
}

const Block<Vec3>& AxisLimitsBlock() {
  static const Block<Vec3> b{
      .keys = {
          Value<Vec3, double>("tauX_n", Element(0), Positive(), "\\|tauX\\| limit (N)").Required(),
          Value<Vec3, double>("tauM_nm", Element(1), Positive(), "\\|tauM\\| limit (N m)")
              .Required(),
          Value<Vec3, double>("tauN_nm", Element(2), Positive(), "\\|tauN\\| limit (N m)")
              .Required()}};
  return b;
}

const Block<ActuatorParams>& ActuatorParamsBlock() {
  using A = ActuatorParams;
  static const Block<A> b{
      .keys = {Sub<A, PropellerParams>("propeller", M(&A::propeller), PropellerBlock,
                                       "the propeller (model `propeller_fins`)")
                   .Required(),
               Sub<A, FinParams>("fins", M(&A::fins), FinsBlock,
                                 "stern planes and rudder (model `propeller_fins`)")
                   .Required(),
               Sub<A, Vec3>("axis_limits", M(&A::axis_limits), AxisLimitsBlock,
                            "per-axis limits (model `saturation`)")
                   .Required()}};
  return b;
}

/// `actuators:` is optional; when present, all of it is required, and the dump writes it.
Key<VP> ActuatorsKey() {
  auto k = Sub<VP, ActuatorParams>("actuators", M(&VP::actuators), ActuatorParamsBlock,
                                   "what the actuator models other than `ideal` need");
  k.fallback = "absent: only `actuators.model: ideal` or `off`";
  k.read = [](MapView& m, const Key<VP>& key, bool, VP& p, ReadEnv& env) {
    if (ReadBlock(m, key.name, ActuatorParamsBlock(), p.actuators, env, false)) {
      p.actuators.present = true;
    }
    return p.actuators.present;
  };
  k.when = [](const VP& p) { return p.actuators.present; };
  k.diff = [](const VP& a, const VP& b, const std::string& path, Differences& out) {
    if (a.actuators.present != b.actuators.present) {
      out.push_back({path, a.actuators.present ? "present" : "absent",
                     b.actuators.present ? "present" : "absent"});
      return;
    }
    DiffKeys(ActuatorParamsBlock(), a.actuators, b.actuators, path, out);
  };
  k.off_default = [](const VP& p, const std::string& path, Differences& out) {
    if (p.actuators.present) OffDefaultKeys(ActuatorParamsBlock(), p.actuators, path, out);
  };
  return k;
}

}  // namespace

const Block<VehicleParams>& VehicleBlock() {
  static const Block<VP> b{
      .keys = {Value<VP, std::string>("name", M(&VP::name), {kNotEmpty, "not empty"},
                                      "the vehicle's name")
                   .Fallback("the file's stem (inline: `inline`)"),
               Value<VP, double>("weight_n", M(&VP::weight_n), Positive(), "W (N): mass = W / g")
                   .Required(),
               Value<VP, double>("buoyancy_n", M(&VP::buoyancy_n), Positive(), "B (N)").Required(),
               Value<VP, double>("gravity_mps2", M(&VP::gravity_mps2), Positive(), "g (m/s^2)"),
               Value<VP, Vec3>("r_g_m", M(&VP::r_g_m), Any<Vec3>(),
                               "centre of gravity w.r.t. the body origin (m)")
                   .Required(),
               Value<VP, Vec3>("r_b_m", M(&VP::r_b_m), Any<Vec3>(),
                               "centre of buoyancy w.r.t. the body origin (m)"),
               Value<VP, Vec3>("inertia_kgm2", M(&VP::inertia_kgm2), EachPositive(),
                               "Ixx, Iyy, Izz about the body origin (kg m^2)")
                   .Required(),
               Sub<VP, VP>("added_mass", Self(), AddedMassBlock,
                           "added mass, M_A = -[these] (Prestero Table C.5)")
                   .Required(),
               Sub<VP, VP>("drag", Self(), DragBlock,
                           "quadratic drag: X = Xuu u\\|u\\| + ... (Prestero Tables C.1-C.3)")
                   .Required(),
               Sub<VP, VP>("lift", Self(), LiftBlock,
                           "speed-linear lift: Prestero's totals less what the added-mass Coriolis "
                           "matrix already gives")
                   .Required(),
               ActuatorsKey()}};
  return b;
}

void ReadVehicle(Ctx& ctx, const YAML::Node& node, const std::string& path,
                 const std::string& default_name, VehicleParams* p) {
  MapView m(ctx, node, path, VehicleBlock().Names());
  if (!m.valid()) return;
  p->name = default_name;
  ReadEnv env;
  ReadKeys(m, VehicleBlock(), *p, env);
  m.Finish();
}

}  // namespace auvsim::config_detail
