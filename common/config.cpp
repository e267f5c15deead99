// Strict YAML loading of scenarios and vehicles. Accepted keys (units in the key names):
//
// Scenario file (required keys marked *):
//   name (default: file stem), seed (uint64, default 1), duration_s*, step_ms* (0 < x <= 15),
//   record_hz (10), monitor_hz (10)               -- rates in (0, 1/step]
//   vehicle_file | vehicle  (exactly one: a path relative to the scenario, or an inline
//                            mapping with the keys of a vehicle file)
//   controller: {rho_x_m, k, h (3x6), xi, kappa, nu_dot_d: exact|backward_difference|zero,
//                lambda, mu, K,                -- defaults for every vehicle (Section IV)
//                law: paper|autopilot (paper), autopilot: {the keys of kAutopilotKeys}}
//   leader_trajectory*: {type*: line|polyline|helix|circle|lawnmower, ...}
//       line:      origin_m*, velocity_mps*
//       polyline:  waypoints_m* (>= 2), speed_mps*, turn_radius_m (5)
//       helix:     center_m*, radius_m*, speed_mps*, start_angle_deg (0), direction (+1|-1),
//                  vertical_rate_mps (0)
//       circle:    as helix without vertical_rate_mps (loaded as a helix with rate 0)
//       lawnmower: origin_m*, leg_length_m*, spacing_m*, legs*, speed_mps*, heading_deg (0)
//   communication: {mode: continuous|sampled, rate_hz, link_profile}
//   metrics: {transient_s, settle_threshold_m, tolerance_m, hold_limit_m}
//   actuators: {model*: ideal|saturation|propeller_fins|off}  (default ideal; the last three
//              but off need the vehicle file's actuators block)
//   current: {velocity_mps ([0,0,0], NED), gm_sigma_mps (0), gm_time_constant_s (60, > 0)}
//   navigation: {model*: truth|dead_reckoning, bias_sigma_mps (0), noise_mps_rthz (0),
//                fix_period_s (> 0; absent: no fixes), fix_sigma_m (0), fix_blend_s (0: jump)}
//   link_schedule: list of {at_s* (>= 0), duration_s (> 0; absent: until the end),
//                  links* (all | S-D | vehicle:N, naming links of the formation),
//                  profile* (a profile name or path, or an inline profile mapping)}
//   vehicles*: list of {id*, leader (absent: the global leader), offset_m (* for followers),
//               leader_input: hold|predict|alpha_beta|turn_rate,
//               virtual_init: follower_position|zero, initial: {position_m, euler_deg, nu (6)},
//               controller: {any controller key}}
//
// Vehicle file: name (default: file stem), weight_n*, buoyancy_n*, gravity_mps2 (9.81), r_g_m*,
//   r_b_m ([0,0,0]), inertia_kgm2*, added_mass* {Xudot Yvdot Yrdot Zwdot Zqdot Kpdot Mwdot Mqdot
//   Nvdot Nrdot}, drag* {Xuu Yvv Yrr Zww Zqq Kpp Mww Mqq Nvv Nrr}, lift* {Yuv Yur Zuw Zuq Muw Muq
//   Nuv Nur}; every coefficient is required. Optional actuators {propeller* {max_thrust_n* (> 0),
//   min_thrust_n* (<= 0), time_constant_s* (>= 0), roll_torque_per_thrust_m*, max_torque_nm*
//   (> 0)}, fins* {deflection_limit_deg* (0, 90), rate_limit_dps* (> 0), Yuudr*, Zuuds*, Muuds*
//   (!= 0), Nuudr* (!= 0)}, axis_limits* {tauX_n*, tauM_nm*, tauN_nm* (> 0)}}.
#include "common/config.hpp"

#include <yaml-cpp/yaml.h>

#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <numbers>
#include <optional>
#include <sstream>
#include <string_view>
#include <utility>

#include "common/autopilot.hpp"
#include "common/channel/link_profile.hpp"
#include "common/config_detail.hpp"
#include "common/formation.hpp"
#include "common/link_schedule.hpp"
#include "common/yaml_reader.hpp"

namespace auvsim {
namespace {

using namespace config_detail;  // NOLINT(google-build-using-namespace): internal names

constexpr double kMaxStepMs = 15.0;  // RK4 with the Section IV gains diverges at 20 ms

// ---------------------------------------------------------------------------------------------
// Scenario parts.

struct ControllerGains {
  TrackingGains tracking;
  VirtualTrajectoryGains virtual_gains;
  ControlLaw law = ControlLaw::kPaper;
  AutopilotGains autopilot;
};

const std::vector<std::string> kControllerKeys = {
    "law", "rho_x_m", "k", "h", "xi", "kappa", "nu_dot_d", "lambda", "mu", "K", "autopilot"};

/// Reads a `controller.autopilot:` block over `a` (only the keys present change).
void ReadAutopilot(MapView& parent, AutopilotGains* a) {
  const auto node = parent.Get("autopilot");
  if (!node) return;
  std::vector<std::string> keys;
  for (const auto& k : kAutopilotKeys) keys.emplace_back(k.key);
  MapView m(parent.ctx(), *node, parent.Path("autopilot"), keys);
  if (!m.valid()) return;
  for (const auto& k : kAutopilotKeys) {
    double file = 0.0;
    if (Field<double>(m, k.key, &file, false, k.check)) {
      a->*k.member = file * k.unit;
    }
  }
  m.Finish();
}

/// Reads a `controller:` block over `g` (only the keys present change).
void ReadController(MapView& parent, ControllerGains* g) {
  const auto node = parent.Get("controller");
  if (!node) return;
  MapView m(parent.ctx(), *node, parent.Path("controller"), kControllerKeys);
  if (!m.valid()) return;
  Field<double>(m, "rho_x_m", &g->tracking.rho_x_m, false,
                [](const double& v) -> std::optional<std::string> {
                  if (v != 0.0) return std::nullopt;
                  return "must not be 0 (the tracked point rho = [rho_x, 0, 0] must be off the "
                         "body origin, eq. 6)";
                });
  Field<double>(m, "k", &g->tracking.k, false, kPositive);
  Field<Mat36>(m, "h", &g->tracking.h, false);
  Field<double>(m, "xi", &g->tracking.xi, false, kPositive);
  Field<double>(m, "kappa", &g->tracking.kappa, false, kPositive);
  EnumField(m, "nu_dot_d", &g->tracking.nu_dot_d, false, kNuDotDNames);
  Field<Vec3>(m, "lambda", &g->virtual_gains.lambda, false, kAllPositive);
  Field<Vec3>(m, "mu", &g->virtual_gains.mu, false, kAllPositive);
  Field<Vec3>(m, "K", &g->virtual_gains.K, false, kAllPositive);
  EnumField(m, "law", &g->law, false, kControlLawNames);
  ReadAutopilot(m, &g->autopilot);
  m.Finish();
}

/// Every key of every trajectory type (a key of another type does not apply to this one).
const std::vector<std::string> kTrajectoryKeys = {
    "origin_m",      "velocity_mps",      "waypoints_m", "speed_mps",
    "turn_radius_m", "center_m",          "radius_m",    "start_angle_deg",
    "direction",     "vertical_rate_mps", "spacing_m",   "leg_length_m",
    "legs",          "heading_deg"};

void ReadSpeed(MapView& m, TrajectorySpec* t) {
  Field<double>(m, "speed_mps", &t->speed_mps, true, kPositive);
}

void ReadPolyline(MapView& m, TrajectorySpec* t) {
  m.SetKnown({"type", "waypoints_m", "speed_mps", "turn_radius_m"});
  t->type = TrajectorySpec::Type::kPolyline;
  if (const auto wp_node = m.Require("waypoints_m")) {
    const YAML::Node& wp = *wp_node;
    const std::string path = m.Path("waypoints_m");
    if (!wp.IsSequence()) {
      m.ctx().Add(wp.Mark(), path, "expected a list of [x, y, z] points, got " + KindOf(wp));
    } else if (wp.size() < 2) {
      m.ctx().Add(wp.Mark(), path,
                  "a polyline needs at least 2 waypoints, got " + std::to_string(wp.size()));
    } else {
      t->waypoints_m.clear();
      for (std::size_t i = 0; i < wp.size(); ++i) {
        Vec3 p = Vec3::Zero();
        const std::string pi = Index(path, i);
        m.ctx().marks.emplace(pi, wp[i].Mark());
        if (!ReadVector<3>(m.ctx(), wp[i], pi, &p)) continue;
        if (!t->waypoints_m.empty() && (p - t->waypoints_m.back()).norm() == 0.0) {
          m.ctx().Add(wp[i].Mark(), pi, "repeats the previous waypoint (a leg of zero length)");
        }
        t->waypoints_m.push_back(p);
      }
    }
  }
  ReadSpeed(m, t);
  Field<double>(m, "turn_radius_m", &t->turn_radius_m, false, kPositive);
}

/// A helix, or a circle (a helix without vertical_rate_mps).
void ReadHelix(MapView& m, TrajectorySpec* t, const std::string& type) {
  if (type == "helix") {
    m.SetKnown({"type", "center_m", "radius_m", "speed_mps", "start_angle_deg", "direction",
                "vertical_rate_mps"});
  } else {
    m.SetKnown({"type", "center_m", "radius_m", "speed_mps", "start_angle_deg", "direction"});
  }
  t->type = TrajectorySpec::Type::kHelix;
  Field<Vec3>(m, "center_m", &t->center_m, true);
  Field<double>(m, "radius_m", &t->radius_m, true, kPositive);
  ReadSpeed(m, t);
  double start_deg = 0.0;
  if (Field<double>(m, "start_angle_deg", &start_deg, false)) {
    t->start_angle = start_deg * kDegToRad;
  }
  Field<int>(m, "direction", &t->direction, false, [](const int& d) -> std::optional<std::string> {
    if (d == 1 || d == -1) return std::nullopt;
    return "must be 1 (clockwise seen from above, north -> east) or -1, got " + std::to_string(d);
  });
  t->vertical_rate_mps = 0.0;
  if (type == "helix") Field<double>(m, "vertical_rate_mps", &t->vertical_rate_mps, false);
}

void ReadLawnmower(MapView& m, TrajectorySpec* t) {
  m.SetKnown({"type", "origin_m", "leg_length_m", "spacing_m", "legs", "speed_mps", "heading_deg"});
  t->type = TrajectorySpec::Type::kLawnmower;
  Field<Vec3>(m, "origin_m", &t->origin_m, true);
  Field<double>(m, "leg_length_m", &t->leg_length_m, true, kPositive);
  Field<double>(m, "spacing_m", &t->spacing_m, true, kPositive);
  Field<int>(m, "legs", &t->legs, true, IntRange(1));
  ReadSpeed(m, t);
  double heading_deg = 0.0;
  if (Field<double>(m, "heading_deg", &heading_deg, false)) t->heading = heading_deg * kDegToRad;
}

void ReadTrajectory(MapView& parent, TrajectorySpec* t) {
  const auto node = parent.Require("leader_trajectory");
  if (!node) return;
  MapView m(parent.ctx(), *node, parent.Path("leader_trajectory"), {"type"});
  if (!m.valid()) return;
  std::string type;
  const auto type_node = m.Require("type");
  if (!type_node || !ReadString(m.ctx(), *type_node, m.Path("type"), &type)) return;
  if (type == "line") {
    m.SetKnown({"type", "origin_m", "velocity_mps"});
    t->type = TrajectorySpec::Type::kLine;
    Field<Vec3>(m, "origin_m", &t->origin_m, true);
    Field<Vec3>(m, "velocity_mps", &t->velocity_mps, true);
  } else if (type == "polyline") {
    ReadPolyline(m, t);
  } else if (type == "helix" || type == "circle") {
    ReadHelix(m, t, type);
  } else if (type == "lawnmower") {
    ReadLawnmower(m, t);
  } else {
    m.ctx().Add(
        type_node->Mark(), m.Path("type"),
        "unknown value '" + type + "'; expected one of: line, polyline, helix, circle, lawnmower");
    return;  // the other keys cannot be judged without a type
  }
  m.NotApplicable(kTrajectoryKeys, "type '" + type + "'");  // keys of another type
  m.Finish();
}

void ReadCommunication(MapView& parent, CommunicationSpec* c) {
  const auto node = parent.Get("communication");
  if (!node) return;
  MapView m(parent.ctx(), *node, parent.Path("communication"), {"mode", "rate_hz", "link_profile"});
  if (!m.valid()) return;
  EnumField(m, "mode", &c->mode, false, kModeNames);
  Field<double>(m, "rate_hz", &c->rate_hz, false, kPositive);
  Field<std::string>(m, "link_profile", &c->link_profile, false,
                     [](const std::string& s) -> std::optional<std::string> {
                       if (!s.empty()) return std::nullopt;
                       return "must not be empty (use 'ideal' for a perfect link)";
                     });
  m.Finish();
}

void ReadMetrics(MapView& parent, MetricsSpec* s) {
  const auto node = parent.Get("metrics");
  if (!node) return;
  MapView m(parent.ctx(), *node, parent.Path("metrics"),
            {"transient_s", "settle_threshold_m", "tolerance_m", "hold_limit_m"});
  if (!m.valid()) return;
  Field<double>(m, "transient_s", &s->transient_s, false, kNonNegative);
  Field<double>(m, "settle_threshold_m", &s->settle_threshold_m, false, kPositive);
  Field<double>(m, "tolerance_m", &s->tolerance_m, false, kPositive);
  Field<double>(m, "hold_limit_m", &s->hold_limit_m, false, kPositive);
  m.Finish();
}

// ---------------------------------------------------------------------------------------------
// Beyond the paper: actuators, current, navigation (actuators.hpp, ocean_current.hpp,
// navigation.hpp). All optional; absent = the paper's idealisation.

void ReadActuatorSpec(MapView& parent, const VehicleParams& vehicle, ActuatorSpec* a) {
  const auto node = parent.Get("actuators");
  if (!node) return;
  MapView m(parent.ctx(), *node, parent.Path("actuators"), {"model"});
  if (!m.valid()) return;
  const bool ok = EnumField(m, "model", &a->model, true, kActuatorModelNames);
  m.Finish();
  const bool needs_params = a->model == ActuatorSpec::Model::kSaturation ||
                            a->model == ActuatorSpec::Model::kPropellerFins;
  // Judged only when the vehicle was read (weight_n > 0): otherwise its own errors say why.
  if (ok && needs_params && !vehicle.actuators.present && vehicle.weight_n > 0.0) {
    parent.ctx().AddAt(m.Path("model"), "model '" + NameOf(kActuatorModelNames, a->model) +
                                            "' needs the vehicle's 'actuators' block (propeller, "
                                            "fins, axis_limits), which it does not have");
  }
}

void ReadCurrent(MapView& parent, CurrentSpec* c) {
  const auto node = parent.Get("current");
  if (!node) return;
  MapView m(parent.ctx(), *node, parent.Path("current"),
            {"velocity_mps", "gm_sigma_mps", "gm_time_constant_s"});
  if (!m.valid()) return;
  Field<Vec3>(m, "velocity_mps", &c->velocity_mps, false);
  Field<double>(m, "gm_sigma_mps", &c->gm_sigma_mps, false, kNonNegative);
  Field<double>(m, "gm_time_constant_s", &c->gm_time_constant_s, false, kPositive);
  m.Finish();
}

void ReadNavigation(MapView& parent, NavigationSpec* n) {
  const auto node = parent.Get("navigation");
  if (!node) return;
  MapView m(
      parent.ctx(), *node, parent.Path("navigation"),
      {"model", "bias_sigma_mps", "noise_mps_rthz", "fix_period_s", "fix_sigma_m", "fix_blend_s"});
  if (!m.valid()) return;
  EnumField(m, "model", &n->model, true, kNavigationModelNames);
  Field<double>(m, "bias_sigma_mps", &n->bias_sigma_mps, false, kNonNegative);
  Field<double>(m, "noise_mps_rthz", &n->noise_mps_rthz, false, kNonNegative);
  Field<double>(m, "fix_period_s", &n->fix_period_s, false, kPositive);
  Field<double>(m, "fix_sigma_m", &n->fix_sigma_m, false, kNonNegative);
  Field<double>(m, "fix_blend_s", &n->fix_blend_s, false, kNonNegative);
  m.Finish();
}

void ReadInitial(MapView& parent, InitialState* init) {
  const auto node = parent.Get("initial");
  if (!node) return;
  MapView m(parent.ctx(), *node, parent.Path("initial"), {"position_m", "euler_deg", "nu"});
  if (!m.valid()) return;
  Field<Vec3>(m, "position_m", &init->position_m, false);
  Vec3 euler_deg = Vec3::Zero();
  if (Field<Vec3>(m, "euler_deg", &euler_deg, false,
                  [](const Vec3& e) -> std::optional<std::string> {
                    if (std::abs(e.y()) < 90.0) return std::nullopt;
                    return "pitch (the second angle) must be strictly between -90 and 90 deg "
                           "(Euler angles are singular there), got " +
                           Num(e.y());
                  })) {
    init->euler_rad = euler_deg * kDegToRad;
  }
  Field<Vec6>(m, "nu", &init->nu, false);
  m.Finish();
}

/// Reads one vehicle entry. `*refs_ok`: its id and leader could be read (the formation check
/// needs every vehicle's references).
void ReadVehicleSpec(Ctx& ctx, const YAML::Node& node, const std::string& path,
                     const ControllerGains& defaults, VehicleSpec* v, bool* refs_ok) {
  MapView m(ctx, node, path,
            {"id", "leader", "offset_m", "leader_input", "virtual_init", "initial", "controller"});
  *refs_ok = false;
  if (!m.valid()) return;
  const bool id_ok = Field<int>(m, "id", &v->id, true);
  bool leader_ok = true;
  if (m.Has("leader")) {
    int leader = 0;
    leader_ok = Field<int>(m, "leader", &leader, false);
    if (leader_ok) v->leader = leader;
  }
  *refs_ok = id_ok && leader_ok;
  if (m.Has("leader")) {
    Field<Vec3>(m, "offset_m", &v->offset_m, true);
  } else if (const auto off = m.Get("offset_m")) {
    ctx.Add(off->Mark(), m.Path("offset_m"),
            "the global leader (no `leader`) has no offset; remove offset_m or give a leader");
  }
  EnumField(m, "leader_input", &v->leader_input, false, kLeaderInputNames);
  EnumField(m, "virtual_init", &v->virtual_init, false, kVirtualInitNames);
  ReadInitial(m, &v->initial);
  ControllerGains g = defaults;
  ReadController(m, &g);
  v->tracking = g.tracking;
  v->virtual_gains = g.virtual_gains;
  v->law = g.law;
  v->autopilot = g.autopilot;
  m.Finish();
}

/// Adds a profile's issues to the scenario's (they keep their own file, key path, line).
void AddProfileIssues(Ctx& ctx, const channel::ProfileError& e) {
  ctx.issues->insert(ctx.issues->end(), e.issues().begin(), e.issues().end());
}

void ReadLinkSchedule(MapView& parent, const std::string& base_dir, bool links_known, Scenario* s) {
  const auto node = yaml::ListField(parent, "link_schedule", "{at_s, duration_s, links, profile}");
  if (!node) return;
  Ctx& ctx = parent.ctx();
  const YAML::Node& list = *node;
  const std::vector<LinkKey> links = ScenarioLinks(*s);
  const auto dirs = ProfileSearchDirs((std::filesystem::path(base_dir) / "scenario").string());
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string path = Index("link_schedule", i);
    MapView m(ctx, list[i], path, {"at_s", "duration_s", "links", "profile"});
    if (!m.valid()) continue;
    LinkScheduleEntry e;
    e.line = LineOf(list[i].Mark());
    Field<double>(m, "at_s", &e.at_s, true, kNonNegative);
    double duration = 0.0;
    if (Field<double>(m, "duration_s", &duration, false, kPositive)) e.duration_s = duration;
    if (const auto sel = m.Require("links");
        sel && ReadString(ctx, *sel, m.Path("links"), &e.links) && links_known) {
      const LinkSelection chosen = SelectLinks(e.links, links);
      if (!chosen.ok()) ctx.Add(sel->Mark(), m.Path("links"), chosen.error);
    }
    if (const auto prof = m.Require("profile")) {
      const std::string ppath = m.Path("profile");
      if (prof->IsMap()) {
        try {
          channel::LinkProfile p = channel::ParseLinkProfileNode(*prof, ctx.file, ppath);
          if (!(*prof)["name"]) p.name = path;
          e.profile_yaml = channel::LinkProfileToYaml(p);
        } catch (const channel::ProfileError& err) {
          AddProfileIssues(ctx, err);
        }
      } else if (prof->IsScalar()) {
        ReadString(ctx, *prof, ppath, &e.profile_ref);
        try {
          e.profile_yaml =
              channel::LinkProfileToYaml(LoadProfileRef(e.profile_ref, dirs, base_dir));
        } catch (const channel::ProfileError& err) {
          const bool not_found = err.issues().size() == 1 && err.issues()[0].line == 0;
          if (not_found) {
            ctx.Add(prof->Mark(), ppath, err.issues()[0].message);
          } else {
            ctx.Add(prof->Mark(), ppath,
                    "profile '" + e.profile_ref + "' is not valid (" +
                        std::to_string(err.issues().size()) + " issue(s), listed with its file)");
            AddProfileIssues(ctx, err);
          }
        }
      } else {
        ctx.Add(
            prof->Mark(), ppath,
            "expected a profile name or path, or an inline profile mapping, got " + KindOf(*prof));
      }
    }
    m.Finish();
    s->link_schedule.push_back(std::move(e));
  }
}

/// A rate in Hz must be at most one per step. `given`: written in the file (else the default).
void CheckRate(const Ctx& ctx, const std::string& path, double rate_hz, double step_s, bool given) {
  if (!(rate_hz > 0.0)) return;  // positivity is checked where the value is read
  if (rate_hz * step_s > 1.0 + 1e-9) {
    ctx.AddAt(path, "must be at most one per step: " + Num(rate_hz) +
                        " Hz > 1/step = " + Num(1.0 / step_s) + " Hz" +
                        (given ? "" : " (this is the default; set it explicitly)"));
  }
}

/// The vehicle: a file (relative to the scenario) or an inline mapping, exactly one.
void ReadVehicleSource(MapView& m, const std::string& base_dir, Scenario* s) {
  Ctx& ctx = m.ctx();
  const bool has_file = m.Has("vehicle_file");
  const bool has_inline = m.Has("vehicle");
  if (has_file && has_inline) {
    m.Get("vehicle");
    m.Get("vehicle_file");
    ctx.AddAt("vehicle_file", "give either vehicle_file or an inline vehicle mapping, not both");
    return;
  }
  if (!has_file && !has_inline) {
    ctx.Add(m.mark(), "vehicle_file",
            "missing required key 'vehicle_file' (or an inline 'vehicle' mapping)");
    return;
  }
  if (has_inline) {
    if (const auto node = m.Get("vehicle"))
      ReadVehicle(ctx, *node, "vehicle", "inline", &s->vehicle);
    return;
  }
  const auto node = m.Get("vehicle_file");
  if (!node || !ReadString(ctx, *node, "vehicle_file", &s->vehicle_file)) return;
  const std::filesystem::path resolved =
      (std::filesystem::path(base_dir) / s->vehicle_file).lexically_normal();
  const auto text = ReadFile(resolved.string());
  if (s->vehicle_file.empty()) {
    ctx.Add(node->Mark(), "vehicle_file", "must not be empty");
  } else if (!text) {
    ctx.Add(node->Mark(), "vehicle_file",
            "cannot read vehicle file '" + s->vehicle_file + "' (looked for '" + resolved.string() +
                "')");
  } else {
    Ctx vctx{resolved.string(), ctx.issues, {}};
    if (const auto vroot = LoadDocument(vctx, *text)) {
      ReadVehicle(vctx, *vroot, "", Stem(s->vehicle_file), &s->vehicle);
    }
  }
}

/// The `vehicles:` list. Returns whether it was a list and whether every vehicle's id and
/// leader could be read (`checkable`: those vehicles, `checkable_index`: their places).
struct VehicleList {
  bool is_list = false;
  std::vector<VehicleSpec> checkable;
  std::vector<std::size_t> checkable_index;
};

VehicleList ReadVehicleList(MapView& m, const ControllerGains& defaults, Scenario* s) {
  VehicleList out;
  const auto list = yaml::ListField(m, "vehicles", "vehicles", true);
  if (!list) return out;
  const YAML::Node& list_node = *list;
  out.is_list = true;
  for (std::size_t i = 0; i < list_node.size(); ++i) {
    VehicleSpec v;
    v.tracking = defaults.tracking;
    v.virtual_gains = defaults.virtual_gains;
    v.law = defaults.law;
    v.autopilot = defaults.autopilot;
    bool refs_ok = false;
    ReadVehicleSpec(m.ctx(), list_node[i], Index("vehicles", i), defaults, &v, &refs_ok);
    if (refs_ok) {
      out.checkable.push_back(v);
      out.checkable_index.push_back(i);
    }
    s->vehicles.push_back(std::move(v));
  }
  return out;
}

/// Which top-level values were read correctly (cross-key checks use only those).
struct ReadOk {
  bool duration = false;
  bool step = false;
  bool record = false;
  bool monitor = false;
};

/// Cross-key consistency: rates against the step, duration against the step and the transient.
void CheckCrossKeys(const Ctx& ctx, const MapView& m, const ReadOk& ok, const Scenario& s) {
  if (ok.step) {
    if (ok.record || !m.Has("record_hz"))
      CheckRate(ctx, "record_hz", s.record_hz, s.step_s, ok.record);
    if (ok.monitor || !m.Has("monitor_hz")) {
      CheckRate(ctx, "monitor_hz", s.monitor_hz, s.step_s, ok.monitor);
    }
    CheckRate(ctx, "communication.rate_hz", s.communication.rate_hz, s.step_s,
              ctx.marks.count("communication.rate_hz") != 0);
    if (ok.duration && s.duration_s < s.step_s) {
      ctx.AddAt("duration_s",
                "must be at least one step (" + Num(s.step_s) + " s), got " + Num(s.duration_s));
    }
  }
  if (ok.duration && s.metrics.transient_s >= s.duration_s) {
    ctx.AddAt("metrics.transient_s", "must be shorter than duration_s (" + Num(s.duration_s) +
                                         " s), got " + Num(s.metrics.transient_s) +
                                         ": no time would be left to measure" +
                                         (ctx.marks.count("metrics.transient_s") != 0
                                              ? ""
                                              : " (this is the default; set it explicitly)"));
  }
}

/// The fastest the leader's mission asks for (m/s).
double MissionSpeed(const TrajectorySpec& t) {
  switch (t.type) {
    case TrajectorySpec::Type::kLine:
      return t.velocity_mps.norm();
    case TrajectorySpec::Type::kHelix:
      return std::hypot(t.speed_mps, t.vertical_rate_mps);
    case TrajectorySpec::Type::kPolyline:
    case TrajectorySpec::Type::kLawnmower:
      break;
  }
  return t.speed_mps;
}

/// The autopilot's vehicle and mission: a vehicle it can steer (propeller and fins), a
/// commanded-speed range that is not empty, and a mission the global leader can fly: not
/// faster than the autopilot commands (the margin is kept for catching up), not slower than
/// the vehicle can keep its depth on its stern planes. Each issue at the key that chose it.
/// A speed in a message: two decimals are what a user compares.
std::string Mps(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f m/s", v);
  return buf;
}

void CheckControlLaws(const Ctx& ctx, const Scenario& s) {
  if (s.vehicle.weight_n <= 0.0) return;  // the vehicle's own errors say why
  const std::string unsupported = AutopilotUnsupported(s.vehicle);
  const VehicleModel model(s.vehicle);
  std::optional<Autopilot> ap;  // its trim table solved once for every vehicle of equal gains
  for (std::size_t i = 0; i < s.vehicles.size(); ++i) {
    const VehicleSpec& v = s.vehicles[i];
    if (v.law != ControlLaw::kAutopilot) continue;
    const std::string own = Index("vehicles", i) + ".controller";
    const std::string at = ctx.marks.count(own + ".law") != 0 ? own : "controller";
    if (!unsupported.empty()) {
      ctx.AddAt(at + ".law", "law 'autopilot' needs a propeller and fins: " + unsupported);
      return;
    }
    if (!ap || !(ap->gains() == v.autopilot)) ap.emplace(model, v.autopilot);
    const double u_max = ap->max_command_speed(), mission = MissionSpeed(s.leader_trajectory);
    const std::string range = " (top speed " + Mps(ap->top_speed()) + " at full thrust)";
    if (v.autopilot.min_speed_mps >= u_max) {
      ctx.AddAt(at + ".autopilot.min_speed_mps",
                "must be below the fastest commanded speed, (1 - speed_margin) x top speed = " +
                    Mps(u_max) + range + ", got " + Num(v.autopilot.min_speed_mps));
    } else if (!v.leader && mission > u_max) {
      ctx.AddAt("leader_trajectory",
                "the mission asks for " + Mps(mission) +
                    ", more than the autopilot commands, (1 - speed_margin) x top speed = " +
                    Mps(u_max) + range + "; slow the mission or lower speed_margin");
    } else if (!v.leader && mission < ap->min_level_speed()) {
      ctx.AddAt("leader_trajectory",
                "the mission asks for " + Mps(mission) + ", slower than the " +
                    Mps(ap->min_level_speed()) +
                    " below which the vehicle cannot keep its depth: its level trim (net "
                    "buoyancy " +
                    Num(s.vehicle.buoyancy_n - s.vehicle.weight_n) +
                    " N) needs more stern plane than its limit");
    }
  }
}

void ReadScenario(Ctx& ctx, const YAML::Node& root, const std::string& base_dir, Scenario* s) {
  MapView m(ctx, root, "",
            {"name", "seed", "duration_s", "step_ms", "record_hz", "monitor_hz", "vehicle_file",
             "vehicle", "controller", "leader_trajectory", "communication", "metrics", "vehicles",
             "link_schedule", "actuators", "current", "navigation"});
  if (!m.valid()) return;

  Field<std::string>(m, "name", &s->name, false,
                     [](const std::string& v) -> std::optional<std::string> {
                       if (!v.empty()) return std::nullopt;
                       return "must not be empty";
                     });
  Field<std::uint64_t>(m, "seed", &s->seed, false);
  ReadOk ok;
  ok.duration = Field<double>(m, "duration_s", &s->duration_s, true, kPositive);
  double step_ms = 0.0;
  ok.step = Field<double>(
      m, "step_ms", &step_ms, true, [](const double& v) -> std::optional<std::string> {
        if (v > 0.0 && v <= kMaxStepMs) return std::nullopt;
        return "must be > 0 and <= " + Num(kMaxStepMs) +
               " ms (RK4 with the Section IV gains diverges at 20 ms), got " + Num(v);
      });
  if (ok.step) s->step_s = step_ms / 1000.0;
  ok.record = Field<double>(m, "record_hz", &s->record_hz, false, kPositive);
  ok.monitor = Field<double>(m, "monitor_hz", &s->monitor_hz, false, kPositive);
  ReadVehicleSource(m, base_dir, s);

  ControllerGains defaults;
  ReadController(m, &defaults);
  ReadTrajectory(m, &s->leader_trajectory);
  ReadCommunication(m, &s->communication);
  ReadMetrics(m, &s->metrics);
  ReadActuatorSpec(m, s->vehicle, &s->actuators);
  ReadCurrent(m, &s->current);
  ReadNavigation(m, &s->navigation);

  // Vehicles, then the formation they describe. Selectors of the link schedule name links of
  // the formation: checkable once every vehicle's references are.
  const VehicleList vehicles = ReadVehicleList(m, defaults, s);
  const bool all_checkable = vehicles.is_list && vehicles.checkable.size() == s->vehicles.size();
  ReadLinkSchedule(m, base_dir, all_checkable, s);
  m.Finish();
  CheckCrossKeys(ctx, m, ok, *s);
  CheckControlLaws(ctx, *s);

  // The formation, when every vehicle's id and leader could be read (otherwise a vehicle with
  // an unreadable id would show up as spurious "unknown leader" errors in its followers). The
  // issues get the lines of the keys they name.
  if (all_checkable) {
    for (auto& issue : ValidateFormation(vehicles.checkable, vehicles.checkable_index, ctx.file)) {
      ctx.AddAt(issue.key_path, issue.message);
    }
  }
}

void ThrowIfAny(std::vector<ConfigIssue> issues) {
  if (!issues.empty()) throw ConfigError(std::move(issues));
}

}  // namespace

// -------------------------------------------------------------------------------------------------

std::string ToString(const ConfigIssue& issue) {
  std::string s = issue.file;
  if (issue.line > 0) {
    s += ":" + std::to_string(issue.line);
    if (issue.column > 0) s += ":" + std::to_string(issue.column);
  }
  if (!s.empty()) s += ": ";
  if (!issue.key_path.empty()) s += issue.key_path + ": ";
  return s + issue.message;
}

namespace {
std::string JoinIssues(const std::vector<ConfigIssue>& issues) {
  std::string s;
  for (const auto& i : issues) {
    if (!s.empty()) s += "\n";
    s += ToString(i);
  }
  return s;
}
}  // namespace

ConfigError::ConfigError(std::vector<ConfigIssue> issues_in)
    : std::runtime_error(JoinIssues(issues_in)), issues_(std::move(issues_in)) {}

VehicleParams ParseVehicle(const std::string& yaml_text, const std::string& display_name) {
  std::vector<ConfigIssue> issues;
  Ctx ctx{display_name, &issues, {}};
  VehicleParams p;
  if (const auto root = LoadDocument(ctx, yaml_text)) {
    ReadVehicle(ctx, *root, "", Stem(display_name), &p);
  }
  ThrowIfAny(std::move(issues));
  return p;
}

VehicleParams LoadVehicle(const std::string& path) {
  const auto text = ReadFile(path);
  if (!text) ThrowIfAny({ConfigIssue{path, "", 0, 0, "cannot read the file"}});
  return ParseVehicle(*text, path);
}

Scenario ParseScenario(const std::string& yaml_text, const std::string& display_name,
                       const std::string& base_dir) {
  std::vector<ConfigIssue> issues;
  Ctx ctx{display_name, &issues, {}};
  Scenario s;
  s.source_file = display_name;
  s.name = Stem(display_name);
  try {
    if (const auto root = LoadDocument(ctx, yaml_text)) ReadScenario(ctx, *root, base_dir, &s);
  } catch (const ConfigError&) {
    throw;
  } catch (const std::exception& e) {  // a yaml-cpp surprise must not escape as a crash
    ctx.Add(YAML::Mark::null_mark(), "", std::string("internal error while reading: ") + e.what());
  }
  ThrowIfAny(std::move(issues));
  return s;
}

Scenario LoadScenario(const std::string& path) {
  const auto text = ReadFile(path);
  if (!text) ThrowIfAny({ConfigIssue{path, "", 0, 0, "cannot read the file"}});
  const std::string base_dir = std::filesystem::path(path).parent_path().string();
  return ParseScenario(*text, path, base_dir);
}

}  // namespace auvsim
