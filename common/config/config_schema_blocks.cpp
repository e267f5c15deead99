// The scenario schema, part 1: the blocks of settings (controller, leader_trajectory,
// communication, metrics, actuators, current, navigation). Part 2 (config_schema.cpp) has the
// lists and the top level. Blocks are functions returning a static table, so a table is built on
// first use, after the name tables and checks it copies.
#include <algorithm>
#include <string>
#include <vector>

#include "common/config/config_schema.hpp"

namespace auvsim::config_detail {
namespace {

// ---------------------------------------------------------------------------------------------
// controller (the top level's, and each vehicle's own).

const Check<double> kRhoNonZero = [](const double& v) -> std::optional<std::string> {
  if (v != 0.0) return std::nullopt;
  return "must not be 0 (the tracked point rho = [rho_x, 0, 0] must be off the body origin, "
         "eq. 6)";
};

const Block<AutopilotGains>& AutopilotBlock() {
  using A = AutopilotGains;
  static const Block<A> b{
      .keys = {
          Value<A, double>("closing_time_s", M(&A::closing_time_s), Within(0.0, 600.0),
                           "T_c: a position error is closed at \\|e\\| / T_c (s)"),
          Value<A, double>("catch_up_mps", M(&A::catch_up_mps), Within(0.0, 10.0),
                           "the most the correction adds to the desired speed"),
          Value<A, double>("speed_margin", M(&A::speed_margin), {yaml::kUnitOpen, "[0, 1)"},
                           "fraction of the top speed kept in reserve"),
          Value<A, double>("min_speed_mps", M(&A::min_speed_mps), Within(0.0, 10.0),
                           "never commanded slower (the fins need flow)"),
          Value<A, double>("max_pitch_deg", M(&A::max_pitch), Within(0.0, 60.0),
                           "\\|theta_d\\| limit", kDegrees),
          Value<A, double>("drift_ki", M(&A::drift_ki), NonNegative(),
                           "integral of the horizontal position error into the guidance's velocity "
                           "(m/s per m s; 0: none)"),
          Value<A, double>("speed_kp", M(&A::speed_kp), NonNegative(),
                           "thrust per speed error (N per m/s)"),
          Value<A, double>("speed_ki", M(&A::speed_ki), NonNegative(),
                           "thrust per integrated speed error (N per m)"),
          Value<A, double>("heading_kp", M(&A::heading_kp), Positive(), "rudder per heading error"),
          Value<A, double>("heading_kd", M(&A::heading_kd), NonNegative(), "rudder per yaw rate"),
          Value<A, double>("heading_ki", M(&A::heading_ki), NonNegative(),
                           "rudder per integrated heading error"),
          Value<A, double>("pitch_kp", M(&A::pitch_kp), Positive(), "stern plane per pitch error"),
          Value<A, double>("pitch_kd", M(&A::pitch_kd), NonNegative(),
                           "stern plane per pitch rate"),
          Value<A, double>("depth_ki", M(&A::depth_ki), NonNegative(),
                           "pitch per integrated depth error (rad per m s)"),
          Value<A, double>("velocity_filter_s", M(&A::velocity_filter_s), NonNegative(),
                           "time constant of the fed-forward desired velocity (0: unfiltered)")}};
  return b;
}

}  // namespace

const Block<VehicleSpec>& ControllerBlock() {
  using V = VehicleSpec;
  using T = TrackingGains;
  using G = VirtualTrajectoryGains;
  static const Block<V> b{
      .keys = {
          Value<V, double>("rho_x_m", M(&V::tracking, &T::rho_x_m), {kRhoNonZero, "!= 0"},
                           "rho = [rho_x, 0, 0] (6); negative: a look-ahead point"),
          Value<V, double>("k", M(&V::tracking, &T::k), Positive(), "K = k I (10)"),
          Value<V, Mat36>("h", M(&V::tracking, &T::h), Any<Mat36>(), "H (13)"),
          Value<V, double>("xi", M(&V::tracking, &T::xi), Positive(), "reaching-law gain (17)"),
          Value<V, double>("kappa", M(&V::tracking, &T::kappa), Positive(),
                           "reaching-law boundary layer (17)"),
          Choice<V, NuDotDMode>("nu_dot_d", M(&V::tracking, &T::nu_dot_d), kNuDotDNames,
                                "how nu_dot_d in (18)/(31) is obtained (docs/paper.md 6)"),
          Value<V, Vec3>("lambda", M(&V::virtual_gains, &G::lambda), EachPositive(), "(21)"),
          Value<V, Vec3>("mu", M(&V::virtual_gains, &G::mu), EachPositive(), "(22)"),
          Value<V, Vec3>("K", M(&V::virtual_gains, &G::K), EachPositive(), "diag K (21)"),
          Choice<V, ControlLaw>("law", M(&V::law), kControlLawNames,
                                "the paper's tracker, or the autopilot within the actuators"),
          Sub<V, AutopilotGains>(
              "autopilot", M(&V::autopilot), AutopilotBlock,
              "gains and limits of law `autopilot` (common/model/autopilot.hpp)")}};
  return b;
}

namespace {

// ---------------------------------------------------------------------------------------------
// leader_trajectory: the keys of each type.

enum Variant : unsigned { kLineV = 1, kPolylineV = 2, kHelixV = 4, kCircleV = 8, kLawnmowerV = 16 };
const NameTable<TrajectorySpec::Type> kTrajectoryTypeNames = {
    {"line", TrajectorySpec::Type::kLine},
    {"polyline", TrajectorySpec::Type::kPolyline},
    {"helix", TrajectorySpec::Type::kHelix},
    {"lawnmower", TrajectorySpec::Type::kLawnmower}};
// As read: a circle is a helix without vertical_rate_mps.
const std::vector<std::string> kTrajectoryVariants = {"line", "polyline", "helix", "circle",
                                                      "lawnmower"};

unsigned VariantOf(const TrajectorySpec& t) {
  switch (t.type) {
    case TrajectorySpec::Type::kLine:
      return kLineV;
    case TrajectorySpec::Type::kPolyline:
      return kPolylineV;
    case TrajectorySpec::Type::kHelix:
      return kHelixV;
    case TrajectorySpec::Type::kLawnmower:
      break;
  }
  return kLawnmowerV;
}

bool ReadWaypoints(MapView& m, const Key<TrajectorySpec>& k, bool required, TrajectorySpec& t,
                   ReadEnv&) {
  const auto node = required ? m.Require(k.name) : m.Get(k.name);
  if (!node) return false;
  const YAML::Node& wp = *node;
  const std::string path = m.Path(k.name);
  if (!wp.IsSequence()) {
    m.ctx().Add(wp.Mark(), path, "expected a list of [x, y, z] points, got " + KindOf(wp));
    return false;
  }
  if (wp.size() < 2) {
    m.ctx().Add(wp.Mark(), path,
                "a polyline needs at least 2 waypoints, got " + std::to_string(wp.size()));
    return false;
  }
  t.waypoints_m.clear();
  for (std::size_t i = 0; i < wp.size(); ++i) {
    Vec3 p = Vec3::Zero();
    const std::string pi = Index(path, i);
    m.ctx().marks.emplace(pi, wp[i].Mark());
    if (!ReadVector<3>(m.ctx(), wp[i], pi, &p)) continue;
    if (!t.waypoints_m.empty() && (p - t.waypoints_m.back()).norm() == 0.0) {
      m.ctx().Add(wp[i].Mark(), pi, "repeats the previous waypoint (a leg of zero length)");
    }
    t.waypoints_m.push_back(p);
  }
  return true;
}

Key<TrajectorySpec> Waypoints() {
  auto k = Custom<TrajectorySpec>("waypoints_m", "list of [x, y, z], >= 2, no repeats",
                                  "the corners, in order");
  k.read = ReadWaypoints;
  k.write = [](YAML::Emitter& out, const TrajectorySpec& t) {
    out << YAML::BeginSeq;
    for (const auto& p : t.waypoints_m) EmitList(out, p);
    out << YAML::EndSeq;
  };
  k.show = [](const TrajectorySpec& t) {
    std::string s = "[";
    for (const auto& p : t.waypoints_m) s += (s.size() > 1 ? ", " : "") + NumList(p);
    return s + "]";
  };
  k.diff = [show = k.show](const TrajectorySpec& a, const TrajectorySpec& b,
                           const std::string& path, Differences& out) {
    if (a.waypoints_m != b.waypoints_m) out.push_back({path, show(a), show(b)});
  };
  return k;
}

const Check<int> kDirection = [](const int& d) -> std::optional<std::string> {
  if (d == 1 || d == -1) return std::nullopt;
  return "must be 1 (clockwise seen from above, north -> east) or -1, got " + std::to_string(d);
};

}  // namespace

const Block<TrajectorySpec>& TrajectoryBlock() {
  using T = TrajectorySpec;
  constexpr unsigned kTurning = kHelixV | kCircleV;
  constexpr unsigned kSpeed = kPolylineV | kTurning | kLawnmowerV;
  // The order is each type's order in the dump.
  static const Block<T> b{
      .keys =
          {// Read before the block (it chooses the variant); written and compared here.
           Choice<T, T::Type>("type", M(&T::type), kTrajectoryTypeNames, "the leader's mission")
               .Reads([](MapView&, const Key<T>&, bool, T&, ReadEnv&) { return true; })
               .Required()
               .TypeText("`line`, `polyline`, `helix`, `circle` (a helix without "
                         "vertical_rate_mps), `lawnmower`"),
           Value<T, Vec3>("origin_m", M(&T::origin_m), Any<Vec3>(), "the start, NED")
               .For(kLineV | kLawnmowerV)
               .Required(kLineV | kLawnmowerV),
           Value<T, Vec3>("velocity_mps", M(&T::velocity_mps), Any<Vec3>(),
                          "p(t) = origin + velocity t (36)")
               .For(kLineV)
               .Required(kLineV),
           Waypoints().For(kPolylineV).Required(kPolylineV),
           Value<T, Vec3>("center_m", M(&T::center_m), Any<Vec3>(), "the circle's centre at t = 0")
               .For(kTurning)
               .Required(kTurning),
           Value<T, double>("radius_m", M(&T::radius_m), Positive(), "the circle's radius")
               .For(kTurning)
               .Required(kTurning),
           Value<T, double>("leg_length_m", M(&T::leg_length_m), Positive(), "length of a leg")
               .For(kLawnmowerV)
               .Required(kLawnmowerV),
           Value<T, double>("spacing_m", M(&T::spacing_m), Positive(), "legs apart, to starboard")
               .For(kLawnmowerV)
               .Required(kLawnmowerV),
           Value<T, int>("legs", M(&T::legs), {IntRange(1), ">= 1"}, "number of legs")
               .For(kLawnmowerV)
               .Required(kLawnmowerV),
           Value<T, double>("speed_mps", M(&T::speed_mps), Positive(),
                            "constant (horizontal) speed")
               .For(kSpeed)
               .Required(kSpeed),
           Value<T, double>("turn_radius_m", M(&T::turn_radius_m), Positive(),
                            "each corner rounded by an arc of this radius")
               .For(kPolylineV),
           Value<T, double>("start_angle_deg", M(&T::start_angle), Any<double>(),
                            "the start, from north towards east", kDegrees)
               .For(kTurning),
           Value<T, int>("direction", M(&T::direction), {kDirection, "1 or -1"},
                         "1: clockwise seen from above (north -> east)")
               .For(kTurning),
           Value<T, double>("vertical_rate_mps", M(&T::vertical_rate_mps), Any<double>(),
                            "positive down")
               .For(kHelixV),
           Value<T, double>("heading_deg", M(&T::heading), Any<double>(), "the legs' heading",
                            kDegrees)
               .For(kLawnmowerV)},
      .variants = kTrajectoryVariants,
      .variant_of = VariantOf};
  return b;
}

/// The leader_trajectory mapping: its type chooses the keys that apply.
bool ReadTrajectory(MapView& parent, const Key<Scenario>& k, bool, Scenario& s, ReadEnv& env) {
  const auto node = parent.Require(k.name);
  if (!node) return false;
  MapView m(parent.ctx(), *node, parent.Path(k.name), {"type"});
  if (!m.valid()) return false;
  std::string type;
  const auto type_node = m.Require("type");
  if (!type_node || !ReadString(m.ctx(), *type_node, m.Path("type"), &type)) return false;
  const auto it = std::find(kTrajectoryVariants.begin(), kTrajectoryVariants.end(), type);
  if (it == kTrajectoryVariants.end()) {
    m.ctx().Add(
        type_node->Mark(), m.Path("type"),
        "unknown value '" + type + "'; expected one of: " + yaml::CommaList(kTrajectoryVariants));
    return false;  // the other keys cannot be judged without a type
  }
  const unsigned bit = 1U << static_cast<unsigned>(it - kTrajectoryVariants.begin());
  TrajectorySpec& t = s.leader_trajectory;
  t.type = TrajectorySpec::Type::kHelix;  // a circle
  for (const auto& [name, value] : kTrajectoryTypeNames) {
    if (name == type) t.type = value;
  }
  m.SetKnown(TrajectoryBlock().Names(bit));
  ReadKeys(m, TrajectoryBlock(), t, env, bit, "type '" + type + "'");
  m.Finish();
  return true;
}

// ---------------------------------------------------------------------------------------------
// communication, metrics, and beyond the paper: actuators, current, navigation (all optional;
// absent = the paper's idealisation).

const Block<CommunicationSpec>& CommunicationBlock() {
  using C = CommunicationSpec;
  static const Block<C> b{
      .keys = {
          Choice<C, C::Mode>("mode", M(&C::mode), kModeNames,
                             "continuous: the leader's position at every stage (in-process only); "
                             "sampled: at rate_hz, through the link"),
          Value<C, double>("rate_hz", M(&C::rate_hz), Positive(),
                           "leader samples per second, at most one per step"),
          Value<C, double>("first_send_s", M(&C::first_send_s), NonNegative(),
                           "sim time of the first sample (sampled); before it the followers "
                           "hold their virtual point; before duration_s"),
          Value<C, std::string>("link_profile", M(&C::link_profile),
                                {[](const std::string& s) -> std::optional<std::string> {
                                   if (!s.empty()) return std::nullopt;
                                   return "must not be empty (use 'ideal' for a perfect link)";
                                 },
                                 "not empty"},
                                "a name in deploy/profiles/ or a path to a profile file")}};
  return b;
}

const Block<MetricsSpec>& MetricsBlock() {
  using S = MetricsSpec;
  static const Block<S> b{
      .keys = {
          Value<S, double>("transient_s", M(&S::transient_s), NonNegative(),
                           "summaries exclude t < transient_s; shorter than duration_s"),
          Value<S, double>("settle_threshold_m", M(&S::settle_threshold_m), Positive(),
                           "for the settle time of each error norm"),
          Value<S, double>("tolerance_m", M(&S::tolerance_m), Positive(),
                           "for the fraction of time within tolerance"),
          Value<S, double>("hold_limit_m", M(&S::hold_limit_m), Positive(),
                           "the formation holds: worst pair error max after the transient below "
                           "this")}};
  return b;
}

namespace {

/// A model that needs parameters needs the vehicle file's actuators block. Judged only when the
/// vehicle was read (weight_n > 0): otherwise its own errors say why.
void CheckActuatorsHaveParams(MapView& m, const std::vector<std::string>& got,
                              const ActuatorSpec& a, ReadEnv& env) {
  const VehicleParams& vehicle = env.scenario->vehicle;
  const bool needs_params =
      a.model == ActuatorSpec::Model::kSaturation || a.model == ActuatorSpec::Model::kPropellerFins;
  const bool ok = std::find(got.begin(), got.end(), "model") != got.end();
  if (ok && needs_params && !vehicle.actuators.present && vehicle.weight_n > 0.0) {
    m.ctx().AddAt(m.Path("model"), "model '" + NameOf(kActuatorModelNames, a.model) +
                                       "' needs the vehicle's 'actuators' block (propeller, "
                                       "fins, axis_limits), which it does not have");
  }
}

}  // namespace

const Block<ActuatorSpec>& ActuatorsBlock() {
  using A = ActuatorSpec;
  static const Block<A> b{
      .keys = {Choice<A, A::Model>("model", M(&A::model), kActuatorModelNames,
                                   "saturation and propeller_fins need the vehicle file's "
                                   "actuators block")
                   .Required()},
      .checks = {CheckActuatorsHaveParams}};
  return b;
}

const Block<CurrentSpec>& CurrentBlock() {
  using C = CurrentSpec;
  static const Block<C> b{
      .keys = {
          Value<C, Vec3>("velocity_mps", M(&C::velocity_mps), Any<Vec3>(), "constant part, NED"),
          Value<C, double>("gm_sigma_mps", M(&C::gm_sigma_mps), NonNegative(),
                           "Gauss-Markov standard deviation per horizontal axis"),
          Value<C, double>("gm_time_constant_s", M(&C::gm_time_constant_s), Positive(),
                           "its correlation time")}};
  return b;
}

const Block<NavigationSpec>& NavigationBlock() {
  using N = NavigationSpec;
  static const Block<N> b{
      .keys = {Choice<N, N::Model>("model", M(&N::model), kNavigationModelNames,
                                   "what a vehicle believes its position is")
                   .Required(),
               Value<N, double>("bias_sigma_mps", M(&N::bias_sigma_mps), NonNegative(),
                                "sd of each horizontal body component of the velocity bias"),
               Value<N, double>("noise_mps_rthz", M(&N::noise_mps_rthz), NonNegative(),
                                "random-walk density (m/s/sqrt(Hz))"),
               Value<N, double>("fix_period_s", M(&N::fix_period_s), Positive(),
                                "a position fix this often")
                   .Fallback("absent: no fixes")
                   .OmitDefault(),
               Value<N, double>("fix_sigma_m", M(&N::fix_sigma_m), NonNegative(),
                                "sd of a fix per horizontal axis"),
               Value<N, double>("fix_blend_s", M(&N::fix_blend_s), NonNegative(),
                                "time constant a fix is blended in over (0: a jump)")
                   .OmitDefault()}};
  return b;
}

}  // namespace auvsim::config_detail
