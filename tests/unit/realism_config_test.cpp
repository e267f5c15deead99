// Loading the realism keys (actuators, current, navigation, missions): each malformed fixture
// refused with file, key path and line; several at once; the dump round trip of the new keys.
#include <gtest/gtest.h>

#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include "common/config/config.hpp"

namespace auvsim {
namespace {

std::string Src(const std::string& rel) { return std::string(AUVSIM_SOURCE_DIR) + "/" + rel; }

std::vector<ConfigIssue> IssuesOf(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const ConfigError& e) {
    return e.issues();
  }
  ADD_FAILURE() << "did not throw ConfigError";
  return {};
}

std::string Describe(const std::vector<ConfigIssue>& issues) {
  std::string s;
  for (const auto& i : issues) s += "  " + ToString(i) + "\n";
  return s;
}

bool Has(const std::vector<ConfigIssue>& issues, const std::string& file_part,
         const std::string& key, int line, const std::string& fragment) {
  for (const auto& i : issues) {
    if (i.file.find(file_part) != std::string::npos && i.key_path == key && i.line == line &&
        i.message.find(fragment) != std::string::npos) {
      return true;
    }
  }
  return false;
}

struct Case {
  const char* file;
  bool vehicle;  // a vehicle file (LoadVehicle)
  const char* defect_file;
  const char* key;
  int line;
  const char* fragment;
};

class RealismBad : public ::testing::TestWithParam<Case> {};

TEST_P(RealismBad, RefusedWithFileLineAndKey) {
  const Case& c = GetParam();
  const std::string path = Src(std::string("tests/data/bad/") + c.file);
  const auto issues = IssuesOf([&] {
    if (c.vehicle) {
      LoadVehicle(path);
    } else {
      LoadScenario(path);
    }
  });
  EXPECT_TRUE(Has(issues, c.defect_file, c.key, c.line, c.fragment)) << Describe(issues);
  EXPECT_EQ(issues.size(), 1U) << Describe(issues);
}

const Case kCases[] = {
    {"helix_zero_radius.yaml", false, "helix_zero_radius.yaml", "leader_trajectory.radius_m", 9,
     "must be > 0, got 0"},
    {"polyline_one_waypoint.yaml", false, "polyline_one_waypoint.yaml",
     "leader_trajectory.waypoints_m", 8, "at least 2 waypoints, got 1"},
    {"unknown_actuator_model.yaml", false, "unknown_actuator_model.yaml", "actuators.model", 8,
     "unknown value 'thrusters'; expected one of: ideal, saturation, propeller_fins, off"},
    {"actuators_without_vehicle_block.yaml", false, "actuators_without_vehicle_block.yaml",
     "actuators.model", 8, "needs the vehicle's 'actuators' block"},
    {"navigation_negative_noise.yaml", false, "navigation_negative_noise.yaml",
     "navigation.noise_mps_rthz", 9, "must be >= 0, got -0.01"},
    {"navigation_negative_blend.yaml", false, "navigation_negative_blend.yaml",
     "navigation.fix_blend_s", 10, "must be >= 0, got -5"},
    {"autopilot_negative_drift_gain.yaml", false, "autopilot_negative_drift_gain.yaml",
     "controller.autopilot.drift_ki", 10, "must be >= 0, got -0.01"},
    {"current_unknown_key.yaml", false, "current_unknown_key.yaml", "current.velocity", 8,
     "unknown key 'velocity'; accepted here: velocity_mps"},
    {"vehicle_negative_fin_limit.yaml", true, "vehicle_negative_fin_limit.yaml",
     "actuators.fins.deflection_limit_deg", 67, "must be > 0 and < 90 deg, got -13.6"},
    {"autopilot_unknown_law.yaml", false, "autopilot_unknown_law.yaml", "controller.law", 9,
     "unknown value 'pid'; expected one of: paper, autopilot"},
    {"autopilot_margin_out_of_range.yaml", false, "autopilot_margin_out_of_range.yaml",
     "controller.autopilot.speed_margin", 10, "must be in [0, 1), got 1.2"},
    {"autopilot_unknown_gain.yaml", false, "autopilot_unknown_gain.yaml",
     "controller.autopilot.heading_kb", 12,
     "unknown key 'heading_kb' (did you mean 'heading_kp'?)"},
    {"autopilot_without_fins.yaml", false, "autopilot_without_fins.yaml",
     "vehicles[0].controller.law", 10, "needs a propeller and fins"},
    {"autopilot_mission_too_slow.yaml", false, "autopilot_mission_too_slow.yaml",
     "leader_trajectory", 6, "asks for 1.12 m/s, slower than the 1.35 m/s below which"},
    {"autopilot_mission_too_fast.yaml", false, "autopilot_mission_too_fast.yaml",
     "leader_trajectory", 6, "asks for 2.20 m/s, more than the autopilot commands"},
    {"vehicle_negative_axis_limit.yaml", true, "vehicle_negative_axis_limit.yaml",
     "actuators.axis_limits.tauM_nm", 75, "must be > 0, got -3.28"},
};

INSTANTIATE_TEST_SUITE_P(Fixtures, RealismBad, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<Case>& p) {
                           std::string n = p.param.file;
                           for (char& ch : n) {
                             if (ch == '.' || ch == '-') ch = '_';
                           }
                           return n;
                         });

TEST(RealismConfig, EveryErrorAtOnce) {
  const auto issues =
      IssuesOf([] { LoadScenario(Src("tests/data/bad/realism_several_errors.yaml")); });
  EXPECT_EQ(issues.size(), 3U) << Describe(issues);
  EXPECT_TRUE(Has(issues, "realism_several_errors", "leader_trajectory.radius_m", 6, "> 0"));
  EXPECT_TRUE(Has(issues, "realism_several_errors", "actuators.model", 7, "'fins_only'"));
  EXPECT_TRUE(Has(issues, "realism_several_errors", "navigation.bias_sigma_mps", 8, ">= 0"));
}

TEST(RealismConfig, ScenarioKeysConvertedOnce) {
  const std::string text = R"(
name: t
duration_s: 60
step_ms: 10
vehicle_file: deploy/vehicles/remus100.yaml
leader_trajectory: {type: circle, center_m: [0, 0, 5], radius_m: 30, speed_mps: 1}
actuators: {model: saturation}
current: {velocity_mps: [0.1, 0.2, 0], gm_sigma_mps: 0.05, gm_time_constant_s: 120}
navigation: {model: dead_reckoning, bias_sigma_mps: 0.01, noise_mps_rthz: 0.002,
             fix_period_s: 60, fix_sigma_m: 2}
vehicles:
  - id: 1
)";
  const Scenario s = ParseScenario(text, "inline.yaml", AUVSIM_SOURCE_DIR);
  EXPECT_EQ(s.actuators.model, ActuatorSpec::Model::kSaturation);
  EXPECT_EQ(s.current.velocity_mps, Vec3(0.1, 0.2, 0.0));
  EXPECT_EQ(s.current.gm_sigma_mps, 0.05);
  EXPECT_EQ(s.current.gm_time_constant_s, 120.0);
  EXPECT_EQ(s.navigation.model, NavigationSpec::Model::kDeadReckoning);
  EXPECT_EQ(s.navigation.fix_period_s, 60.0);
  EXPECT_EQ(s.vehicle.actuators.fins.rate_limit, 20.0 * std::numbers::pi / 180.0);
  EXPECT_EQ(s.leader_trajectory.type, TrajectorySpec::Type::kHelix);
  EXPECT_EQ(s.leader_trajectory.vertical_rate_mps, 0.0);
}

/// The dump without its provenance comments (source_file, vehicle_file).
std::string WithoutComments(const std::string& yaml) {
  std::string out;
  std::size_t pos = 0;
  while (pos < yaml.size()) {
    const std::size_t end = std::min(yaml.find('\n', pos), yaml.size());
    if (yaml[pos] != '#') out += yaml.substr(pos, end - pos) + "\n";
    pos = end + 1;
  }
  return out;
}

TEST(RealismConfig, DumpRoundTripsTheNewKeys) {
  for (const char* name : {"realistic_prism", "realistic_circle", "realistic_helix",
                           "realistic_lawnmower", "realistic_waypoints"}) {
    const Scenario s = LoadScenario(Src(std::string("deploy/scenarios/") + name + ".yaml"));
    const Scenario back = ParseScenario(DumpScenario(s), "dump.yaml", "");
    EXPECT_EQ(ScenarioDifferences(s, back), std::vector<std::string>{}) << name;
    EXPECT_EQ(WithoutComments(DumpScenario(back)), WithoutComments(DumpScenario(s))) << name;
  }
}

TEST(RealismConfig, PaperScenariosKeepTheIdealisations) {
  for (const char* name : {"paper_prism", "prism_forward"}) {
    const Scenario s = LoadScenario(Src(std::string("deploy/scenarios/") + name + ".yaml"));
    EXPECT_EQ(s.actuators.model, ActuatorSpec::Model::kIdeal) << name;
    EXPECT_FALSE(s.current.enabled()) << name;
    EXPECT_EQ(s.navigation.model, NavigationSpec::Model::kTruth) << name;
    const std::string dump = DumpScenario(s);
    EXPECT_EQ(dump.find("navigation:"), std::string::npos);
    EXPECT_EQ(dump.find("current:"), std::string::npos);
  }
}

}  // namespace
}  // namespace auvsim
