// Strict YAML loading of scenarios and vehicles (units in the key names).
//
// Scenario file: every key is declared once in the scenario schema (config_schema.cpp), which
// also drives the dump and the key table of docs/reference.md ("Scenario keys"; `auvsim
// scenario keys` prints it).
//
// Vehicle file: its keys are declared once too (config_schema_vehicle.cpp), the same as the
// inline `vehicle:` of a scenario; they are the `vehicle.*` rows of that table.
#include "common/config/config.hpp"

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

#include "common/base/yaml_reader.hpp"
#include "common/channel/link_profile.hpp"
#include "common/channel/link_schedule.hpp"
#include "common/config/config_detail.hpp"
#include "common/config/config_schema.hpp"
#include "common/model/autopilot.hpp"
#include "common/model/formation.hpp"

namespace auvsim {

namespace config_detail {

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

}  // namespace config_detail

namespace {

using namespace config_detail;  // NOLINT(google-build-using-namespace): internal names

/// A rate in Hz must be at most one per step. `given`: written in the file (else the default).
void CheckRate(const Ctx& ctx, const std::string& path, double rate_hz, double step_s, bool given) {
  if (!(rate_hz > 0.0)) return;  // positivity is checked where the value is read
  if (rate_hz * step_s > 1.0 + 1e-9) {
    ctx.AddAt(path, "must be at most one per step: " + Num(rate_hz) +
                        " Hz > 1/step = " + Num(1.0 / step_s) + " Hz" +
                        (given ? "" : " (this is the default; set it explicitly)"));
  }
}

/// Cross-key consistency: rates against the step, duration against the step and the transient.
/// `got`: the top-level keys read and found valid (only those are judged).
void CheckCrossKeys(MapView& m, const std::vector<std::string>& got, const Scenario& s) {
  const Ctx& ctx = m.ctx();
  const auto ok = [&](const char* key) {
    return std::find(got.begin(), got.end(), key) != got.end();
  };
  if (ok("step_ms")) {
    if (ok("record_hz") || !m.Has("record_hz"))
      CheckRate(ctx, "record_hz", s.record_hz, s.step_s, ok("record_hz"));
    if (ok("monitor_hz") || !m.Has("monitor_hz")) {
      CheckRate(ctx, "monitor_hz", s.monitor_hz, s.step_s, ok("monitor_hz"));
    }
    CheckRate(ctx, "communication.rate_hz", s.communication.rate_hz, s.step_s,
              ctx.marks.count("communication.rate_hz") != 0);
    if (ok("duration_s") && s.duration_s < s.step_s) {
      ctx.AddAt("duration_s",
                "must be at least one step (" + Num(s.step_s) + " s), got " + Num(s.duration_s));
    }
  }
  if (ok("duration_s") && s.communication.first_send_s >= s.duration_s) {
    ctx.AddAt("communication.first_send_s", "must be before duration_s (" + Num(s.duration_s) +
                                                " s), got " + Num(s.communication.first_send_s) +
                                                ": no sample would be sent");
  }
  if (ok("duration_s") && s.metrics.transient_s >= s.duration_s) {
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

}  // namespace

namespace config_detail {

void CheckScenario(MapView& m, const std::vector<std::string>& got, const Scenario& s,
                   ReadEnv& env) {
  Ctx& ctx = m.ctx();
  CheckCrossKeys(m, got, s);
  CheckControlLaws(ctx, s);
  // The formation, when every vehicle's id and leader could be read (otherwise a vehicle with
  // an unreadable id would show up as spurious "unknown leader" errors in its followers). The
  // issues get the lines of the keys they name.
  if (!env.vehicle_refs_ok || env.checkable.size() != s.vehicles.size()) return;
  for (auto& issue : ValidateFormation(env.checkable, env.checkable_index, ctx.file)) {
    ctx.AddAt(issue.key_path, issue.message);
  }
}

}  // namespace config_detail

namespace {

void ReadScenario(Ctx& ctx, const YAML::Node& root, const std::string& base_dir, Scenario* s) {
  const Block<Scenario>& schema = ScenarioBlock();
  MapView m(ctx, root, "", schema.Names());
  if (!m.valid()) return;
  ReadEnv env;
  env.base_dir = base_dir;
  env.scenario = s;
  const auto got = ReadKeys(m, schema, *s, env);
  m.Finish();
  for (const auto& check : schema.checks) check(m, got, *s, env);
}

void ThrowIfAny(std::vector<ConfigIssue> issues) {
  if (!issues.empty()) throw ConfigError(std::move(issues));
}

}  // namespace

// -------------------------------------------------------------------------------------------------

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
