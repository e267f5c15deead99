// The scenario schema, part 2: the vehicles and link_schedule lists and the top level (part 1,
// config_schema_blocks.cpp, has the blocks of settings). config_schema.hpp says what a
// declaration drives.
#include "common/config/config_schema.hpp"

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "common/channel/link_profile.hpp"
#include "common/channel/link_schedule.hpp"

namespace auvsim::config_detail {
namespace {

constexpr double kMaxStepMs = 15.0;  // RK4 with the Section IV gains diverges at 20 ms

// ---------------------------------------------------------------------------------------------
// vehicles[]: each entry, its initial state and its own controller.

const Check<Vec3> kPitchBelow90 = [](const Vec3& e) -> std::optional<std::string> {
  if (std::abs(e.y()) < 90.0) return std::nullopt;
  return "pitch (the second angle) must be strictly between -90 and 90 deg (Euler angles are "
         "singular there), got " +
         Num(e.y());
};

const Block<InitialState>& InitialBlock() {
  using I = InitialState;
  static const Block<I> b{
      .keys = {Value<I, Vec3>("position_m", M(&I::position_m), Any<Vec3>(), "eta1(0), NED"),
               Value<I, Vec3>("euler_deg", M(&I::euler_rad), {kPitchBelow90, "pitch in (-90, 90)"},
                              "phi, theta, psi at t = 0", kDegrees),
               Value<I, Vec6>("nu", M(&I::nu), Any<Vec6>(), "u v w p q r at t = 0")}};
  return b;
}

/// A follower needs its offset; the global leader has none.
bool ReadOffset(MapView& m, const Key<VehicleSpec>& k, bool, VehicleSpec& v, ReadEnv&) {
  if (m.Has("leader")) return Field<Vec3>(m, k.name, &v.offset_m, true);
  if (const auto off = m.Get(k.name)) {
    m.ctx().Add(off->Mark(), m.Path(k.name),
                "the global leader (no `leader`) has no offset; remove offset_m or give a leader");
  }
  return false;
}

VehicleSpec& Self(VehicleSpec& v) { return v; }

}  // namespace

const Block<VehicleSpec>& VehicleEntryBlock() {
  using V = VehicleSpec;
  static const Block<V> b{
      .keys = {
          Value<V, int>("id", M(&V::id), Any<int>(), "small positive integer, unique").Required(),
          Maybe<V, int>("leader", M(&V::leader), Any<int>(), "the id of its leader")
              .Fallback("absent: the global leader"),
          Value<V, Vec3>("offset_m", M(&V::offset_m), Any<Vec3>(),
                         "desired position w.r.t. its leader, NED")
              .Reads(ReadOffset)
              .When([](const V& v) { return v.leader.has_value(); })
              .Fallback("required for a follower"),
          Choice<V, LeaderInputPolicy>("leader_input", M(&V::leader_input), kLeaderInputNames,
                                       "what a follower does with the samples it receives"),
          Choice<V, VirtualInit>("virtual_init", M(&V::virtual_init), kVirtualInitNames,
                                 "where the virtual trajectory starts (docs/paper.md 5)"),
          Sub<V, InitialState>("initial", M(&V::initial), InitialBlock, "the state at t = 0"),
          // Written by the vehicles list, against the top-level controller.
          [] {
            auto k = Sub<V, V>("controller", Self, ControllerBlock,
                               "this vehicle's own controller keys (any key of `controller`)");
            k.write = nullptr;
            k.docs = nullptr;  // its keys are the top-level controller's
            k.fallback = "the top-level `controller`";
            return k;
          }()}};
  return b;
}

namespace {

/// The top-level controller of a dump: the first vehicle's (each vehicle writes only the keys
/// where it differs).
const VehicleSpec& ControllerHolder(const Scenario& s) {
  return s.vehicles.empty() ? Default<VehicleSpec>() : s.vehicles.front();
}

bool ReadController(MapView& m, const Key<Scenario>& k, bool, Scenario&, ReadEnv& env) {
  return ReadBlock(m, k.name, ControllerBlock(), env.controller, env, false);
}

Key<Scenario> TopController() {
  auto k = Custom<Scenario>("controller", "mapping",
                            "the controller of every vehicle (Section IV values are the defaults)");
  k.read = ReadController;
  k.write = [](YAML::Emitter& out, const Scenario& s) {
    out << YAML::BeginMap;
    WriteKeys(out, ControllerBlock(), ControllerHolder(s));
    out << YAML::EndMap;
  };
  k.diff = NoDiff<Scenario>;  // its values are the vehicles' (compared there)
  k.docs = [](const std::string& path, std::vector<DocRow>& rows) {
    DocKeys(ControllerBlock(), path, rows);
  };
  return k;
}

/// Each vehicle starts from the top-level controller. Records whether every vehicle's id and
/// leader could be read (the formation check and the link schedule's selectors need them all).
bool ReadVehicles(MapView& m, const Key<Scenario>& k, bool, Scenario& s, ReadEnv& env) {
  const auto list = yaml::ListField(m, k.name, "vehicles", true);
  if (!list) return false;
  const YAML::Node& nodes = *list;
  std::size_t refs_ok = 0;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    VehicleSpec v = env.controller;
    MapView e(m.ctx(), nodes[i], Index(k.name, i), VehicleEntryBlock().Names());
    if (e.valid()) {
      const auto got = ReadKeys(e, VehicleEntryBlock(), v, env);
      const auto has = [&](const char* key) {
        return std::find(got.begin(), got.end(), key) != got.end();
      };
      if (has("id") && (!e.Has("leader") || has("leader"))) {
        env.checkable.push_back(v);
        env.checkable_index.push_back(i);
        ++refs_ok;
      }
      e.Finish();
    }
    s.vehicles.push_back(std::move(v));
  }
  env.vehicle_refs_ok = refs_ok == nodes.size();
  return true;
}

void WriteVehicles(YAML::Emitter& out, const Scenario& s) {
  const VehicleSpec& holder = ControllerHolder(s);
  out << YAML::BeginSeq;
  for (const auto& v : s.vehicles) {
    out << YAML::BeginMap;
    WriteKeys(out, VehicleEntryBlock(), v);
    Differences own;
    DiffKeys(ControllerBlock(), v, holder, "", own);
    if (!own.empty()) {
      out << YAML::Key << "controller" << YAML::Value << YAML::BeginMap;
      WriteKeys(out, ControllerBlock(), v, &holder);
      out << YAML::EndMap;
    }
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
}

// ---------------------------------------------------------------------------------------------
// link_schedule[].

/// Adds a profile's issues to the scenario's (they keep their own file, key path, line).
void AddProfileIssues(Ctx& ctx, const channel::ProfileError& e) {
  ctx.issues->insert(ctx.issues->end(), e.issues().begin(), e.issues().end());
}

/// A selector names links of the formation: judged once every vehicle's references are known.
bool ReadLinks(MapView& m, const Key<LinkScheduleEntry>& k, bool required, LinkScheduleEntry& e,
               ReadEnv& env) {
  const auto sel = required ? m.Require(k.name) : m.Get(k.name);
  if (!sel || !ReadString(m.ctx(), *sel, m.Path(k.name), &e.links)) return false;
  if (!env.vehicle_refs_ok) return true;
  const LinkSelection chosen = SelectLinks(e.links, ScenarioLinks(*env.scenario));
  if (chosen.ok()) return true;
  m.ctx().Add(sel->Mark(), m.Path(k.name), chosen.error);
  return false;
}

void ReadProfileRef(Ctx& ctx, const YAML::Node& prof, const std::string& ppath,
                    LinkScheduleEntry& e, const std::string& base_dir) {
  ReadString(ctx, prof, ppath, &e.profile_ref);
  const auto dirs = ProfileSearchDirs((std::filesystem::path(base_dir) / "scenario").string());
  try {
    e.profile_yaml = channel::LinkProfileToYaml(LoadProfileRef(e.profile_ref, dirs, base_dir));
  } catch (const channel::ProfileError& err) {
    const bool not_found = err.issues().size() == 1 && err.issues()[0].line == 0;
    if (not_found) {
      ctx.Add(prof.Mark(), ppath, err.issues()[0].message);
    } else {
      ctx.Add(prof.Mark(), ppath,
              "profile '" + e.profile_ref + "' is not valid (" +
                  std::to_string(err.issues().size()) + " issue(s), listed with its file)");
      AddProfileIssues(ctx, err);
    }
  }
}

/// A profile name or path (resolved now), or an inline profile mapping (named after its entry
/// when it has no name).
bool ReadProfile(MapView& m, const Key<LinkScheduleEntry>& k, bool required, LinkScheduleEntry& e,
                 ReadEnv& env) {
  const auto prof = required ? m.Require(k.name) : m.Get(k.name);
  if (!prof) return false;
  Ctx& ctx = m.ctx();
  const std::string ppath = m.Path(k.name);
  if (prof->IsMap()) {
    try {
      channel::LinkProfile p = channel::ParseLinkProfileNode(*prof, ctx.file, ppath);
      if (!(*prof)["name"]) p.name = m.path();
      e.profile_yaml = channel::LinkProfileToYaml(p);
    } catch (const channel::ProfileError& err) {
      AddProfileIssues(ctx, err);
    }
  } else if (prof->IsScalar()) {
    ReadProfileRef(ctx, *prof, ppath, e, env.base_dir);
  } else {
    ctx.Add(prof->Mark(), ppath,
            "expected a profile name or path, or an inline profile mapping, got " + KindOf(*prof));
  }
  return true;
}

Key<LinkScheduleEntry> Profile() {
  auto k = Custom<LinkScheduleEntry>(
      "profile", "profile name or path, or an inline profile mapping",
      "what the selected links run (the dump writes it inline, as resolved)");
  k.read = ReadProfile;
  // Inline, as resolved: the dump runs the same profile wherever it is read.
  k.write = [](YAML::Emitter& out, const LinkScheduleEntry& e) {
    out << YAML::Load(e.profile_yaml);
  };
  k.show = [](const LinkScheduleEntry& e) { return e.profile_yaml; };
  k.diff = [](const LinkScheduleEntry& a, const LinkScheduleEntry& b, const std::string& path,
              Differences& out) {
    if (a.profile_yaml != b.profile_yaml) out.push_back({path, a.profile_yaml, b.profile_yaml});
  };
  return k;
}

const Block<LinkScheduleEntry>& LinkScheduleBlock() {
  using E = LinkScheduleEntry;
  static const Block<E> b{
      .keys = {
          Value<E, double>("at_s", M(&E::at_s), NonNegative(), "from this time on").Required(),
          Maybe<E, double>("duration_s", M(&E::duration_s), Positive(), "for this long")
              .Fallback("absent: until the end"),
          Value<E, std::string>("links", M(&E::links), Any<std::string>(),
                                "`all`, `S-D` (one directed link) or `vehicle:N`, naming links of "
                                "the formation")
              .Reads(ReadLinks)
              .Required(),
          Profile().Required()}};
  return b;
}

bool ReadLinkSchedule(MapView& m, const Key<Scenario>& k, bool, Scenario& s, ReadEnv& env) {
  const auto node = yaml::ListField(m, k.name, "{at_s, duration_s, links, profile}");
  if (!node) return false;
  const YAML::Node& list = *node;
  for (std::size_t i = 0; i < list.size(); ++i) {
    MapView e(m.ctx(), list[i], Index(k.name, i), LinkScheduleBlock().Names());
    if (!e.valid()) continue;
    LinkScheduleEntry entry;
    entry.line = LineOf(list[i].Mark());
    ReadKeys(e, LinkScheduleBlock(), entry, env);
    e.Finish();
    s.link_schedule.push_back(std::move(entry));
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// The top level.

const Check<double> kStepMs = [](const double& v) -> std::optional<std::string> {
  if (v > 0.0 && v <= kMaxStepMs) return std::nullopt;
  return "must be > 0 and <= " + Num(kMaxStepMs) +
         " ms (RK4 with the Section IV gains diverges at 20 ms), got " + Num(v);
};

Key<Scenario> VehicleSourceKey() {
  auto k = Custom<Scenario>(
      "vehicle_file", "text",
      "the vehicle file, relative to the scenario (or an inline `vehicle`: exactly one)");
  k.fallback = "required, or `vehicle`";
  k.read = [](MapView& m, const Key<Scenario>&, bool, Scenario& s, ReadEnv& env) {
    ReadVehicleSource(m, env.base_dir, &s);
    return true;
  };
  // Provenance: the dump writes the vehicle inline and names the file in a comment.
  k.diff = NoDiff<Scenario>;
  return k;
}

Key<Scenario> VehicleKey() {
  auto k = Sub<Scenario, VehicleParams>("vehicle", M(&Scenario::vehicle), VehicleBlock,
                                        "a vehicle file's keys, inline (a vehicle file has the "
                                        "`vehicle.*` keys below at its top level)");
  k.fallback = "required, or `vehicle_file`";
  k.read = [](MapView&, const Key<Scenario>&, bool, Scenario&, ReadEnv&) {
    return false;  // read with vehicle_file: exactly one of them
  };
  return k;
}

}  // namespace

const Block<Scenario>& ScenarioBlock() {
  using S = Scenario;
  static const Block<S> b{
      .keys = {Value<S, std::string>("name", M(&S::name), {kNotEmpty, "not empty"},
                                     "the run's name")
                   .Fallback("the file's stem"),
               Value<S, std::uint64_t>("seed", M(&S::seed), Any<std::uint64_t>(),
                                       "every random draw of the run follows from it"),
               Value<S, double>("duration_s", M(&S::duration_s), Positive(),
                                "simulated time, at least one step")
                   .Required(),
               Value<S, double>("step_ms", M(&S::step_s), {kStepMs, "(0, 15]"},
                                "integrator and agent tick period", kMillis)
                   .Required(),
               Value<S, double>("record_hz", M(&S::record_hz), Positive(),
                                "trajectory.csv rate, at most one per step"),
               Value<S, double>("monitor_hz", M(&S::monitor_hz), Positive(),
                                "truth publication rate (distributed), at most one per step"),
               VehicleSourceKey(), VehicleKey(), TopController(),
               Sub<S, TrajectorySpec>("leader_trajectory", M(&S::leader_trajectory),
                                      TrajectoryBlock, "the global leader's mission")
                   .Reads(ReadTrajectory)
                   .Required(),
               Sub<S, CommunicationSpec>("communication", M(&S::communication), CommunicationBlock,
                                         "how leader positions reach followers"),
               Sub<S, MetricsSpec>("metrics", M(&S::metrics), MetricsBlock,
                                   "metric definitions (docs/design.md \"Metrics\")"),
               Sub<S, ActuatorSpec>("actuators", M(&S::actuators), ActuatorsBlock,
                                    "actuators between the controller and the plant")
                   .OmitDefault(),
               Sub<S, CurrentSpec>("current", M(&S::current), CurrentBlock,
                                   "an ocean current in the plant")
                   .OmitDefault(),
               Sub<S, NavigationSpec>("navigation", M(&S::navigation), NavigationBlock,
                                      "dead-reckoning navigation")
                   .OmitDefault(),
               // After the vehicles: its selectors name links of the formation.
               List<S, LinkScheduleEntry>("link_schedule", M(&S::link_schedule), LinkScheduleBlock,
                                          "from at_s on, the selected links run another profile")
                   .Reads(ReadLinkSchedule)
                   .Fallback("absent: none")
                   .Pass(1)
                   .OmitDefault(),
               [] {
                 auto k = List<S, VehicleSpec>("vehicles", M(&S::vehicles), VehicleEntryBlock,
                                               "the formation, in file order")
                              .Reads(ReadVehicles)
                              .Required();
                 k.write = WriteVehicles;
                 return k;
               }()},
      .checks = {CheckScenario}};
  return b;
}

}  // namespace auvsim::config_detail
