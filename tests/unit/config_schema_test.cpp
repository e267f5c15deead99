// The scenario schema (common/config/config_schema.hpp): every key of every shipped scenario
// survives the dump that the distributed processes read (so `sim` and `run` see the same values),
// every key off its default is written, and the key table of docs/reference.md is the schema's.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "common/config/config.hpp"
#include "tests/unit/config_test_support.hpp"

namespace auvsim {
namespace {

using namespace config_test;  // NOLINT(google-build-using-namespace)

std::vector<std::string> ShippedScenarios() {
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(ScenarioDir())) {
    if (e.path().extension() == ".yaml") files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::string Lines(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += "  " + l + "\n";
  return s;
}

/// What a distributed process reads: the dump, loaded where no vehicle or profile file is.
Scenario Reloaded(const Scenario& s) {
  return ParseScenario(DumpScenario(s), "dump.yaml", "no/such/dir");
}

TEST(ConfigSchema, EveryShippedScenarioRoundTripsEveryKey) {
  const auto files = ShippedScenarios();
  ASSERT_GE(files.size(), 8U);
  for (const auto& file : files) {
    SCOPED_TRACE(file);
    const Scenario s = LoadScenario(file);
    const Scenario back = Reloaded(s);
    EXPECT_EQ(ScenarioDifferences(s, back), std::vector<std::string>{})
        << Lines(ScenarioDifferences(s, back));
    // The dump is a fixed point (but for the provenance comments at its top).
    const auto body = [](const std::string& d) { return d.substr(d.find("\nname:")); };
    EXPECT_EQ(body(DumpScenario(back)), body(DumpScenario(s)));
  }
}

TEST(ConfigSchema, TheComparatorSeesEveryKind) {
  const Scenario a = LoadScenario(ScenarioDir() + "/realistic_circle.yaml");
  Scenario b = a;
  b.metrics.hold_limit_m = 3.0;
  b.navigation.fix_blend_s = 7.0;
  b.vehicles[1].autopilot.drift_ki = 0.5;
  b.vehicles[2].initial.euler_rad.z() = 0.25;
  b.leader_trajectory.radius_m += 1.0;
  b.vehicle.actuators.fins.Nuudr = 1.0;
  std::set<std::string> paths;
  for (const auto& d : ScenarioDifferences(a, b)) paths.insert(d.substr(0, d.find(": ")));
  EXPECT_EQ(paths, (std::set<std::string>{
                       "metrics.hold_limit_m", "navigation.fix_blend_s",
                       "vehicles[1].controller.autopilot.drift_ki", "vehicles[2].initial.euler_deg",
                       "leader_trajectory.radius_m", "vehicle.actuators.fins.Nuudr"}));
}

// ---------------------------------------------------------------------------------------------
// Every key off its default is in the dump.

/// Scenarios that together set every key of the schema off its default (with the shipped
/// ones): a line (with an inline vehicle), and each other trajectory type.
std::vector<Scenario> RichScenarios() {
  const std::string body =
      "name: rich\nseed: 7\nduration_s: 60\nstep_ms: 5\nrecord_hz: 20\nmonitor_hz: 25\n"
      "vehicle_file: " +
      kVehicleRel +
      "\n"
      "controller:\n"
      "  {rho_x_m: -0.2, k: 0.7, h: [[1, 0, 0, 0, 0, 0], [0, 0, 0, 0, 1, 0.5], [0, 0, 0, 0, 0, 1]],"
      "   xi: 40, kappa: 0.4, nu_dot_d: zero, lambda: [3, 2, 1], mu: [3, 2, 1], K: [9, 8, 7],"
      "   autopilot: {closing_time_s: 6, catch_up_mps: 0.5, speed_margin: 0.3, min_speed_mps: 0.6,"
      "     max_pitch_deg: 15, drift_ki: 0.01, speed_kp: 10, speed_ki: 1, heading_kp: 1,"
      "     heading_kd: 1, heading_ki: 0.1, pitch_kp: 1, pitch_kd: 1, depth_ki: 0.001,"
      "     velocity_filter_s: 1}}\n"
      "communication: {mode: continuous, rate_hz: 50, first_send_s: 2.5, link_profile: acoustic}\n"
      "metrics: {transient_s: 20, settle_threshold_m: 0.4, tolerance_m: 2, hold_limit_m: 3}\n"
      "actuators: {model: saturation}\n"
      "current: {velocity_mps: [0.1, 0, 0], gm_sigma_mps: 0.02, gm_time_constant_s: 30}\n"
      "navigation: {model: dead_reckoning, bias_sigma_mps: 0.01, noise_mps_rthz: 0.002,\n"
      "             fix_period_s: 30, fix_sigma_m: 1, fix_blend_s: 5}\n"
      "link_schedule:\n"
      "  - {at_s: 10, duration_s: 5, links: \"1-2\", profile: {latency_ms: 100}}\n"
      "vehicles:\n"
      "  - {id: 1, initial: {position_m: [1, 2, 3], euler_deg: [1, 2, 3], nu: [1, 0, 0, 0, 0, "
      "0]}}\n"
      "  - {id: 2, leader: 1, offset_m: [8, 8, 0], leader_input: predict, virtual_init: zero,\n"
      "     controller: {law: autopilot, k: 0.9}}\n";
  const std::vector<std::string> trajectories = {
      "{type: line, origin_m: [1, 1, 6], velocity_mps: [0.8, 0.2, 0]}",
      "{type: polyline, waypoints_m: [[0, 0, 5], [50, 0, 5], [50, 40, 8]], speed_mps: 1.5,"
      " turn_radius_m: 7}",
      "{type: helix, center_m: [1, 2, 6], radius_m: 30, speed_mps: 1.2, start_angle_deg: 33.3,"
      " direction: -1, vertical_rate_mps: 0.05}",
      "{type: lawnmower, origin_m: [0, 0, 6], leg_length_m: 80, spacing_m: 15, legs: 5,"
      " speed_mps: 1.1, heading_deg: 30}"};
  // And the shipped vehicle inline, with its centre of buoyancy off the origin and another g
  // (its only keys at their defaults in the file).
  std::string vehicle = "vehicle:\n";
  std::istringstream file(ReadText(Src("deploy/vehicles/remus100.yaml")));
  for (std::string line; std::getline(file, line);) {
    if (line.rfind("r_b_m:", 0) == 0) line = "r_b_m: [0, 0, -0.01]";
    if (line.rfind("gravity_mps2:", 0) == 0) line = "gravity_mps2: 9.80665";
    vehicle += "  " + line + "\n";
  }
  const std::string inline_body =
      std::regex_replace(body, std::regex("vehicle_file: [^\n]*\n"), vehicle);
  std::vector<Scenario> out;
  for (const auto& t : trajectories) {
    const std::string text = (out.empty() ? inline_body : body) + "leader_trajectory: " + t + "\n";
    try {
      out.push_back(ParseText(text));
    } catch (const ConfigError& e) {
      ADD_FAILURE() << e.what() << "\n" << text;
    }
  }
  return out;
}

/// The node at `path` ("vehicles[1].initial.nu") of `root`, if there is one.
std::optional<YAML::Node> At(const YAML::Node& root, const std::string& path) {
  YAML::Node node;
  node.reset(root);
  static const std::regex part(R"(([A-Za-z_0-9]+)((?:\[\d+\])*))");
  std::size_t pos = 0;
  while (pos < path.size()) {
    const std::size_t end = std::min(path.find('.', pos), path.size());
    std::smatch m;
    const std::string step = path.substr(pos, end - pos);
    if (!std::regex_match(step, m, part) || !node.IsMap() || !node[m[1].str()]) return {};
    node.reset(node[m[1].str()]);  // a Node's operator= would assign to what it refers to
    static const std::regex index(R"(\d+)");
    for (std::sregex_iterator it(step.begin() + m.position(2), step.end(), index), last; it != last;
         ++it) {
      const std::size_t i = std::stoul(it->str());
      if (!node.IsSequence() || i >= node.size()) return {};
      node.reset(node[i]);
    }
    pos = end + 1;
  }
  return node;
}

/// A vehicle's controller key is written under `controller:` where it equals the first
/// vehicle's.
std::string TopLevelControllerPath(const std::string& path) {
  static const std::regex own(R"(^vehicles\[\d+\]\.controller\.)");
  return std::regex_replace(path, own, "controller.");
}

TEST(ConfigSchema, EveryKeyOffItsDefaultIsInTheDump) {
  std::vector<Scenario> scenarios = RichScenarios();
  for (const auto& file : ShippedScenarios()) scenarios.push_back(LoadScenario(file));
  std::set<std::string> covered;
  for (const auto& s : scenarios) {
    SCOPED_TRACE(s.source_file + ", trajectory type " +
                 std::to_string(static_cast<int>(s.leader_trajectory.type)));
    const YAML::Node dump = YAML::Load(DumpScenario(s));
    for (const auto& path : ScenarioKeysOffDefault(s)) {
      const std::string top = TopLevelControllerPath(path);
      EXPECT_TRUE(At(dump, path) || At(dump, top)) << path << " is off its default but not dumped";
      const std::string key = std::regex_replace(path, std::regex(R"(\[\d+\])"), "[]");
      covered.insert(key);
      covered.insert(TopLevelControllerPath(key));
      if (key != top) covered.insert(std::regex_replace(top, std::regex(R"(\[\d+\])"), "[]"));
    }
  }
  // Each key of the schema was off its default somewhere, so the check above saw it.
  const auto seen = [&](const std::string& key) {
    return std::any_of(covered.begin(), covered.end(), [&](const std::string& c) {
      return c == key || c.rfind(key + ".", 0) == 0 || c.rfind(key + "[]", 0) == 0;
    });
  };
  for (const auto& key : ScenarioKeyPaths()) {
    if (key == "vehicle_file") continue;  // provenance: the dump holds the vehicle inline
    EXPECT_TRUE(seen(key)) << key << ": no test scenario sets it off its default";
  }
}

// ---------------------------------------------------------------------------------------------
// The docs.

TEST(ConfigSchema, DocsKeyTableIsTheSchemas) {
  const std::string doc = ReadText(Src("docs/reference.md"));
  const std::string begin = "<!-- scenario keys: begin -->\n";
  const std::string end = "<!-- scenario keys: end -->";
  const auto from = doc.find(begin);
  const auto to = doc.find(end);
  ASSERT_NE(from, std::string::npos) << "docs/reference.md has no " << begin;
  ASSERT_NE(to, std::string::npos) << "docs/reference.md has no " << end;
  EXPECT_EQ(doc.substr(from + begin.size(), to - from - begin.size()), ScenarioKeyTable())
      << "regenerate the table with `auvsim scenario keys`";
}

}  // namespace
}  // namespace auvsim
