// Scenario and vehicle loading: the shipped files, the dump round trip, and one malformed
// fixture per validation rule (tests/data/bad/), each asserting message, key path and line.
#include "common/config/config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "tests/unit/config_test_support.hpp"

namespace auvsim {
namespace {

using namespace config_test;  // NOLINT(google-build-using-namespace)

// ---------------------------------------------------------------------------------------------
// Equality, with messages naming the key.

void ExpectVehicleParamsEq(const VehicleParams& a, const VehicleParams& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.weight_n, b.weight_n);
  EXPECT_EQ(a.buoyancy_n, b.buoyancy_n);
  EXPECT_EQ(a.gravity_mps2, b.gravity_mps2);
  EXPECT_EQ(a.r_g_m, b.r_g_m);
  EXPECT_EQ(a.r_b_m, b.r_b_m);
  EXPECT_EQ(a.inertia_kgm2, b.inertia_kgm2);
  const double VehicleParams::*coeffs[] = {
      &VehicleParams::Xudot, &VehicleParams::Yvdot, &VehicleParams::Yrdot, &VehicleParams::Zwdot,
      &VehicleParams::Zqdot, &VehicleParams::Kpdot, &VehicleParams::Mwdot, &VehicleParams::Mqdot,
      &VehicleParams::Nvdot, &VehicleParams::Nrdot, &VehicleParams::Xuu,   &VehicleParams::Yvv,
      &VehicleParams::Yrr,   &VehicleParams::Zww,   &VehicleParams::Zqq,   &VehicleParams::Kpp,
      &VehicleParams::Mww,   &VehicleParams::Mqq,   &VehicleParams::Nvv,   &VehicleParams::Nrr,
      &VehicleParams::Yuv,   &VehicleParams::Yur,   &VehicleParams::Zuw,   &VehicleParams::Zuq,
      &VehicleParams::Muw,   &VehicleParams::Muq,   &VehicleParams::Nuv,   &VehicleParams::Nur};
  for (std::size_t i = 0; i < std::size(coeffs); ++i) {
    EXPECT_EQ(a.*coeffs[i], b.*coeffs[i]) << "coefficient #" << i;
  }
}

/// Equal in every key of the scenario schema (everything but provenance: source_file,
/// vehicle_file).
void ExpectScenarioEq(const Scenario& a, const Scenario& b) {
  const std::vector<std::string> diffs = ScenarioDifferences(a, b);
  std::string listed;
  for (const auto& d : diffs) listed += "  " + d + "\n";
  EXPECT_TRUE(diffs.empty()) << listed;
}

void ExpectRoundTrip(const Scenario& s) {
  const std::string dump = DumpScenario(s);
  SCOPED_TRACE(dump);
  // A directory that does not exist: the dump must not need its vehicle file.
  const Scenario back = ParseScenario(dump, "dump.yaml", "no/such/dir");
  ExpectScenarioEq(s, back);
  // And the dump is a fixed point (but for the provenance comments at its top).
  const auto body = [](const std::string& d) { return d.substr(d.find("\nname:")); };
  EXPECT_EQ(body(DumpScenario(back)), body(dump));
}

// ---------------------------------------------------------------------------------------------
// The shipped scenarios.

TEST(ConfigShipped, PaperPrism) {
  const Scenario s = LoadScenario(Src("deploy/scenarios/paper_prism.yaml"));
  EXPECT_EQ(s.name, "paper_prism");
  EXPECT_EQ(s.seed, 1U);
  EXPECT_EQ(s.duration_s, 100.0);
  EXPECT_DOUBLE_EQ(s.step_s, 0.01);
  EXPECT_EQ(s.record_hz, 10.0);
  EXPECT_EQ(s.vehicle_file, "../vehicles/remus100.yaml");
  EXPECT_NE(s.source_file.find("paper_prism.yaml"), std::string::npos);

  EXPECT_EQ(s.vehicle.name, "remus100");
  EXPECT_NEAR(s.vehicle.mass_kg(), 30.479, 1e-3);  // 299 N / 9.81 m/s^2
  EXPECT_EQ(s.vehicle.buoyancy_n, 308.0);
  EXPECT_EQ(s.vehicle.r_g_m, Vec3(0.0, 0.0, 0.0196));
  EXPECT_EQ(s.vehicle.inertia_kgm2, Vec3(0.177, 3.45, 3.45));
  EXPECT_EQ(s.vehicle.Xudot, -0.930);
  EXPECT_EQ(s.vehicle.Yvv, -1310.0);
  EXPECT_EQ(s.vehicle.Nur, -3.93);

  EXPECT_EQ(s.leader_trajectory.type, TrajectorySpec::Type::kLine);
  EXPECT_EQ(s.leader_trajectory.origin_m, Vec3(0, 0, 5));
  EXPECT_EQ(s.leader_trajectory.velocity_mps, Vec3(1, 0.5, 0));
  EXPECT_EQ(s.communication.mode, CommunicationSpec::Mode::kContinuous);
  EXPECT_EQ(s.communication.rate_hz, 100.0);
  EXPECT_EQ(s.communication.link_profile, "ideal");
  EXPECT_EQ(s.metrics.transient_s, 30.0);

  ASSERT_EQ(s.vehicles.size(), 6U);
  EXPECT_EQ(s.GlobalLeader().id, 1);
  for (std::size_t i = 0; i < 6; ++i) {
    const VehicleSpec& v = s.vehicles[i];
    EXPECT_EQ(v.id, static_cast<int>(i) + 1);
    if (i == 0) {
      EXPECT_FALSE(v.leader.has_value());
    } else {
      EXPECT_EQ(v.leader, static_cast<int>(i));
    }
    EXPECT_EQ(v.tracking.rho_x_m, 0.1);
    EXPECT_EQ(v.tracking.k, 0.5);
    EXPECT_EQ(v.tracking.xi, 50.0);
    EXPECT_EQ(v.tracking.kappa, 0.5);
    EXPECT_EQ(v.tracking.nu_dot_d, NuDotDMode::kExact);
    EXPECT_EQ(v.tracking.h(1, 4), 1.0);
    EXPECT_EQ(v.tracking.h(2, 5), 1.0);
    EXPECT_EQ(v.tracking.h.sum(), 3.0);
    EXPECT_EQ(v.virtual_gains.lambda, Vec3(2, 1, 0.1));
    EXPECT_EQ(v.virtual_gains.mu, Vec3(2, 1, 0.1));
    EXPECT_EQ(v.virtual_gains.K, Vec3(50, 45, 40));
    EXPECT_EQ(v.leader_input, LeaderInputPolicy::kHold);
    EXPECT_EQ(v.virtual_init, VirtualInit::kFollowerPosition);
    EXPECT_EQ(v.initial.euler_rad, Vec3::Zero());
  }
  const VehicleSpec* v4 = s.Find(4);
  ASSERT_NE(v4, nullptr);
  EXPECT_EQ(v4->offset_m, Vec3(0, 0, -3));
  EXPECT_EQ(v4->initial.position_m, Vec3(0, -0.5, 0));
  EXPECT_EQ(s.Find(2)->offset_m, Vec3(8, 8, 0));
  EXPECT_EQ(s.Find(6)->offset_m, Vec3(-8, -8, 0));
}

TEST(ConfigShipped, PrismForwardDiffersOnlyInRhoAndName) {
  const Scenario p = LoadScenario(Src("deploy/scenarios/paper_prism.yaml"));
  Scenario f = LoadScenario(Src("deploy/scenarios/prism_forward.yaml"));
  EXPECT_EQ(f.name, "prism_forward");
  EXPECT_DOUBLE_EQ(f.step_s, 0.01);
  for (auto& v : f.vehicles) {
    EXPECT_EQ(v.tracking.rho_x_m, -0.1);
    v.tracking.rho_x_m = 0.1;
  }
  f.name = p.name;
  ExpectScenarioEq(p, f);
}

TEST(ConfigShipped, VehicleFileAlone) {
  const VehicleParams v = LoadVehicle(Src("deploy/vehicles/remus100.yaml"));
  EXPECT_EQ(v.name, "remus100");
  EXPECT_EQ(v.weight_n, 299.0);
  EXPECT_EQ(v.gravity_mps2, 9.81);
  EXPECT_EQ(v.r_b_m, Vec3::Zero());
  EXPECT_EQ(v.Zuq, -6.15);
  ExpectVehicleParamsEq(v, LoadScenario(Src("deploy/scenarios/paper_prism.yaml")).vehicle);
}

// ---------------------------------------------------------------------------------------------
// Dump and round trip.

// Every shipped scenario round-trips key by key: config_schema_test.cpp.

TEST(ConfigDump, IsSelfContainedAndResolved) {
  const Scenario s = ParseText(MinimalText());
  const std::string dump = DumpScenario(s);
  EXPECT_NE(dump.find("\nvehicle:\n"), std::string::npos) << dump;
  EXPECT_EQ(dump.find("\nvehicle_file:"), std::string::npos) << dump;  // only as a comment
  for (const char* key : {"seed: 1", "monitor_hz: 10", "record_hz: 10", "transient_s: 30",
                          "leader_input: hold", "virtual_init: follower_position",
                          "nu_dot_d: exact", "mode: sampled", "link_profile: ideal"}) {
    EXPECT_NE(dump.find(key), std::string::npos) << key << "\n" << dump;
  }
}

TEST(ConfigDump, RichScenarioRoundTrips) {
  // Every enum value off its default, angles that are not round in radians, a per-vehicle
  // controller override, an inline vehicle and the largest seed.
  const std::string vehicle = ReadText(Src("deploy/vehicles/remus100.yaml"));
  std::string inline_vehicle;
  std::istringstream lines(vehicle);
  for (std::string line; std::getline(lines, line);) inline_vehicle += "  " + line + "\n";
  const std::string text =
      "name: rich\n"
      "seed: 18446744073709551615\n"
      "duration_s: 250.5\n"
      "step_ms: 7.3\n"
      "record_hz: 20\n"
      "monitor_hz: 25\n"
      "vehicle:\n" +
      inline_vehicle +
      "controller: {rho_x_m: -0.1, nu_dot_d: backward_difference, k: 0.7}\n"
      "leader_trajectory:\n"
      "  type: helix\n"
      "  center_m: [10, -5, 8]\n"
      "  radius_m: 30\n"
      "  speed_mps: 1.2\n"
      "  start_angle_deg: 33.3\n"
      "  direction: -1\n"
      "  vertical_rate_mps: 0.05\n"
      "communication: {mode: sampled, rate_hz: 0.5, link_profile: acoustic}\n"
      "metrics: {transient_s: 40, settle_threshold_m: 0.25, tolerance_m: 3}\n"
      "vehicles:\n"
      "  - id: 7\n"
      "    initial: {position_m: [1, 2, 3], euler_deg: [1.1, -12.7, 271.9],\n"
      "              nu: [1, 0.1, -0.2, 0.01, 0.02, 0.03]}\n"
      "  - id: 3\n"
      "    leader: 7\n"
      "    offset_m: [0.1, -0.3, 2.7]\n"
      "    leader_input: predict\n"
      "    virtual_init: zero\n"
      "    controller: {lambda: [3, 2, 1], kappa: 0.25, nu_dot_d: zero,\n"
      "                 h: [[1, 0, 0, 0, 0, 0], [0, 0, 0, 0, 1, 0.5],\n"
      "                     [0, 0, 0, 0, 0, 1]]}\n";
  const Scenario s = ParseText(text);
  EXPECT_EQ(s.seed, std::numeric_limits<std::uint64_t>::max());
  EXPECT_EQ(s.vehicle.name, "remus100");
  EXPECT_EQ(s.vehicles[1].tracking.kappa, 0.25);
  EXPECT_EQ(s.vehicles[1].tracking.k, 0.7);  // from the top level, not overridden
  EXPECT_EQ(s.vehicles[1].tracking.nu_dot_d, NuDotDMode::kZero);
  EXPECT_EQ(s.vehicles[0].tracking.nu_dot_d, NuDotDMode::kBackwardDifference);
  EXPECT_EQ(s.vehicles[1].tracking.h(1, 5), 0.5);
  EXPECT_EQ(s.vehicles[0].virtual_gains.lambda, Vec3(2, 1, 0.1));
  ExpectRoundTrip(s);
}

TEST(ConfigDump, EveryTrajectoryTypeRoundTrips) {
  const std::vector<std::string> trajectories = {
      "{type: polyline, waypoints_m: [[0, 0, 5], [50, 0, 5], [50, 40, 8]], speed_mps: 1.5,"
      " turn_radius_m: 7}",
      "{type: circle, center_m: [0, 0, 5], radius_m: 20, speed_mps: 1, start_angle_deg: 45}",
      "{type: lawnmower, origin_m: [0, 0, 6], leg_length_m: 80, spacing_m: 15, legs: 5,"
      " speed_mps: 1.1, heading_deg: 30}",
  };
  for (const auto& t : trajectories) {
    SCOPED_TRACE(t);
    std::string text = MinimalText();
    const std::string old_line =
        "leader_trajectory: {type: line, origin_m: [0, 0, 5], velocity_mps: [1, 0.5, 0]}";
    text.replace(text.find(old_line), old_line.size(), "leader_trajectory: " + t);
    ExpectRoundTrip(ParseText(text));
  }
}

// ---------------------------------------------------------------------------------------------
// Defaults, conversions, overrides.

TEST(ConfigParse, DefaultsAndConversions) {
  const Scenario s = ParseText(MinimalText());
  EXPECT_EQ(s.name, "inline_test");  // the display name's stem
  EXPECT_EQ(s.source_file, "inline_test.yaml");
  EXPECT_EQ(s.seed, 1U);
  EXPECT_EQ(s.monitor_hz, 10.0);
  EXPECT_EQ(s.communication.mode, CommunicationSpec::Mode::kSampled);
  EXPECT_EQ(s.metrics.tolerance_m, MetricsSpec{}.tolerance_m);
  EXPECT_EQ(s.vehicles[1].tracking.xi, TrackingGains{}.xi);

  const Scenario t =
      ParseText("duration_s: 60\nstep_ms: 5\nvehicle_file: " + kVehicleRel +
                "\nleader_trajectory: {type: lawnmower, origin_m: [0, 0, 5], leg_length_m: 50,"
                " spacing_m: 10, legs: 3, speed_mps: 1, heading_deg: 90}\n"
                "vehicles:\n  - {id: 1, initial: {euler_deg: [0, 30, -90]}}\n");
  EXPECT_EQ(t.step_s, 0.005);
  EXPECT_DOUBLE_EQ(t.leader_trajectory.heading, std::numbers::pi / 2);
  EXPECT_DOUBLE_EQ(t.vehicles[0].initial.euler_rad.y(), std::numbers::pi / 6);
  EXPECT_DOUBLE_EQ(t.vehicles[0].initial.euler_rad.z(), -std::numbers::pi / 2);
}

TEST(ConfigParse, CircleIsAFlatHelix) {
  std::string text = MinimalText();
  const std::string old_line =
      "leader_trajectory: {type: line, origin_m: [0, 0, 5], velocity_mps: [1, 0.5, 0]}";
  text.replace(text.find(old_line), old_line.size(),
               "leader_trajectory: {type: circle, center_m: [1, 2, 3], radius_m: 15,"
               " speed_mps: 0.8, direction: -1}");
  const Scenario s = ParseText(text);
  EXPECT_EQ(s.leader_trajectory.type, TrajectorySpec::Type::kHelix);
  EXPECT_EQ(s.leader_trajectory.vertical_rate_mps, 0.0);
  EXPECT_EQ(s.leader_trajectory.direction, -1);
  EXPECT_EQ(s.leader_trajectory.radius_m, 15.0);
}

TEST(ConfigParse, InlineVehicleEqualsTheFile) {
  const std::string vehicle = ReadText(Src("deploy/vehicles/remus100.yaml"));
  std::string text = MinimalText();
  const std::string vf = "vehicle_file: " + kVehicleRel + "\n";
  std::string inline_vehicle = "vehicle:\n";
  std::istringstream lines(vehicle);
  for (std::string line; std::getline(lines, line);) inline_vehicle += "  " + line + "\n";
  text.replace(text.find(vf), vf.size(), inline_vehicle);
  const Scenario s = ParseText(text);
  EXPECT_TRUE(s.vehicle_file.empty());
  ExpectVehicleParamsEq(s.vehicle, LoadVehicle(Src("deploy/vehicles/remus100.yaml")));
}

TEST(ConfigParse, DefaultRateAboveStepRateIsReported) {
  // With 12 ms steps the default communication rate (100 Hz) is above one per step.
  std::string text = MinimalText();
  text.replace(text.find("step_ms: 10"), 11, "step_ms: 12");
  const auto issues = IssuesOf([&] { ParseText(text); });
  EXPECT_TRUE(HasIssue(issues, "communication.rate_hz", 1, "this is the default"));
}

// ---------------------------------------------------------------------------------------------
// Issue formatting.

TEST(ConfigIssueFormat, ToStringAndWhat) {
  EXPECT_EQ(ToString(ConfigIssue{"a.yaml", "vehicles[2].offset_m", 12, 5, "bad"}),
            "a.yaml:12:5: vehicles[2].offset_m: bad");
  EXPECT_EQ(ToString(ConfigIssue{"a.yaml", "", 3, 1, "YAML syntax error: x"}),
            "a.yaml:3:1: YAML syntax error: x");
  EXPECT_EQ(ToString(ConfigIssue{"a.yaml", "k", 0, 0, "m"}), "a.yaml: k: m");
  const ConfigError e({ConfigIssue{"f", "a", 1, 2, "one"}, ConfigIssue{"f", "b", 3, 4, "two"}});
  EXPECT_STREQ(e.what(), "f:1:2: a: one\nf:3:4: b: two");
  EXPECT_EQ(e.issues().size(), 2U);
}

// ---------------------------------------------------------------------------------------------
// Malformed fixtures: one per rule.

struct BadCase {
  const char* file;
  bool vehicle_file;  // load with LoadVehicle instead of LoadScenario
  const char* key_path;
  int line;
  const char* fragment;
  const char* defect_file = nullptr;  // when not `file` itself
};

void PrintTo(const BadCase& c, std::ostream* os) { *os << c.file; }

class ConfigBad : public ::testing::TestWithParam<BadCase> {};

TEST_P(ConfigBad, ReportsPathLineAndMessage) {
  const BadCase& c = GetParam();
  const std::string path = Bad(c.file);
  const auto issues = IssuesOf([&] {
    if (c.vehicle_file) {
      LoadVehicle(path);
    } else {
      LoadScenario(path);
    }
  });
  EXPECT_TRUE(HasIssue(issues, c.key_path, c.line, c.fragment));
  // Each fixture holds exactly one defect: nothing else may be reported.
  EXPECT_EQ(issues.size(), 1U) << Describe(issues);
  // The issue names the file that holds the defect (the vehicle file, for a scenario whose
  // vehicle file is broken).
  const std::string defect_file = c.defect_file != nullptr ? c.defect_file : c.file;
  for (const auto& i : issues) {
    EXPECT_NE(i.file.find(defect_file), std::string::npos) << "wrong file: " << i.file;
  }
}

const BadCase kBadCases[] = {
    {"unknown_key.yaml", false, "durations", 6,
     "unknown key 'durations' (did you mean 'duration_s"},
    {"missing_key.yaml", false, "step_ms", 2, "missing required key 'step_ms'"},
    {"wrong_type.yaml", false, "duration_s", 3, "expected a number, got a list"},
    {"syntax_error.yaml", false, "", 7, "YAML syntax error"},
    {"nan_value.yaml", false, "vehicles[1].offset_m[1]", 11, "must be a finite number"},
    {"inf_value.yaml", false, "controller.xi", 7, "must be a finite number, got '.inf'"},
    {"negative_duration.yaml", false, "duration_s", 3, "must be > 0, got -5"},
    {"step_20ms.yaml", false, "step_ms", 4,
     "<= 15 ms (RK4 with the Section IV gains diverges at 20 ms), got 20"},
    {"kappa_zero.yaml", false, "controller.kappa", 7, "must be > 0, got 0"},
    {"record_rate_too_high.yaml", false, "record_hz", 6, "at most one per step: 200 Hz"},
    {"direction_invalid.yaml", false, "leader_trajectory.direction", 11, "or -1, got 2"},
    {"unknown_leader.yaml", false, "vehicles[1].leader", 10, "unknown leader id 9"},
    {"cycle.yaml", false, "vehicles[1].leader", 10, "cycle: 2 -> 3 -> 2"},
    {"two_global_leaders.yaml", false, "vehicles[2]", 12, "more than one global leader"},
    {"duplicate_id.yaml", false, "vehicles[2].id", 12, "duplicate id 2"},
    {"self_leader.yaml", false, "vehicles[1].leader", 10, "cannot be its own leader"},
    {"id_out_of_range.yaml", false, "vehicles[1].id", 9, "id must be in 1..65535, got 70000"},
    {"bad_trajectory_type.yaml", false, "leader_trajectory.type", 6, "unknown value 'spiral'"},
    {"polyline_one_waypoint.yaml", false, "leader_trajectory.waypoints_m", 8,
     "at least 2 waypoints, got 1"},
    {"vehicle_file_missing.yaml", false, "vehicle_file", 5, "cannot read vehicle file"},
    {"empty.yaml", false, "", 0, "the file is empty"},
    {"scalar_root.yaml", false, "", 1, "expected a mapping, got the scalar"},
    {"vehicles_not_list.yaml", false, "vehicles", 7, "expected a list of vehicles, got a mapping"},
    {"both_vehicle_sources.yaml", false, "vehicle_file", 5, "not both"},
    {"lambda_nonpositive.yaml", false, "vehicles[1].controller.lambda", 13,
     "every component must be > 0, got [2, 0, 0.1]"},
    {"h_bad_shape.yaml", false, "controller.h[1]", 7, "expected 6 numbers, got 5"},
    {"rho_zero.yaml", false, "controller.rho_x_m", 6, "must not be 0"},
    {"quoted_number.yaml", false, "step_ms", 4, "got the quoted string '10'"},
    {"transient_too_long.yaml", false, "metrics.transient_s", 6, "shorter than duration_s"},
    {"first_send_after_end.yaml", false, "communication.first_send_s", 6,
     "must be before duration_s (60 s), got 75"},
    {"bad_enum.yaml", false, "vehicles[1].leader_input", 12,
     "unknown value 'guess'; expected one of: hold, predict"},
    {"duplicate_key.yaml", false, "duration_s", 6, "duplicate key (first given on line 3)"},
    {"null_value.yaml", false, "duration_s", 3, "no value given"},
    {"negative_seed.yaml", false, "seed", 6, "non-negative integer"},
    {"pitch_90.yaml", false, "vehicles[0].initial.euler_deg", 9, "strictly between -90 and 90"},
    {"nu_five_numbers.yaml", false, "vehicles[0].initial.nu", 10, "expected 6 numbers, got 5"},
    {"two_documents.yaml", false, "", 13, "2 YAML documents"},
    {"leader_offset_missing.yaml", false, "vehicles[1].offset_m", 9,
     "missing required key 'offset_m'"},
    {"schedule_unknown_link.yaml", false, "link_schedule[0].links", 11,
     "no link 2-1 in the formation (links: 1-2)"},
    {"schedule_bad_selector.yaml", false, "link_schedule[0].links", 11,
     "bad selector 'everything'"},
    {"schedule_unknown_vehicle.yaml", false, "link_schedule[0].links", 11,
     "no link into or out of vehicle 7"},
    {"schedule_negative_at.yaml", false, "link_schedule[0].at_s", 11, "must be >= 0, got -5"},
    {"schedule_zero_duration.yaml", false, "link_schedule[0].duration_s", 11, "must be > 0, got 0"},
    {"schedule_unknown_profile.yaml", false, "link_schedule[0].profile", 11,
     "no profile named 'no_such_profile'"},
    {"schedule_bad_inline_profile.yaml", false, "link_schedule[0].profile.loss.probability", 15,
     "must be in [0, 1]"},
    // A scenario whose vehicle file is broken: the issue names the vehicle file and its line.
    {"scenario_with_bad_vehicle.yaml", false, "drag.Xuu", 32, "expected a number, got 'minus'",
     "vehicle_bad_coefficient.yaml"},
    {"vehicle_bad_coefficient.yaml", true, "drag.Xuu", 32, "expected a number, got 'minus'"},
    {"vehicle_unknown_key.yaml", true, "mass_kg", 14, "unknown key 'mass_kg'"},
    {"vehicle_negative_weight.yaml", true, "weight_n", 12, "must be > 0, got -299"},
    {"vehicle_missing_coefficient.yaml", true, "drag.Nrr", 31, "missing required key 'Nrr'"},
    {"vehicle_zero_inertia.yaml", true, "inertia_kgm2", 17, "every component must be > 0"},
};

std::string CaseName(const ::testing::TestParamInfo<BadCase>& info) {
  std::string name = info.param.file;
  name = name.substr(0, name.find('.'));
  for (char& ch : name) {
    if (ch == '-') ch = '_';
  }
  return name;
}

INSTANTIATE_TEST_SUITE_P(Fixtures, ConfigBad, ::testing::ValuesIn(kBadCases), CaseName);

// ---------------------------------------------------------------------------------------------
// link_schedule.

TEST(ConfigSchedule, ParsesResolvesAndRoundTrips) {
  setenv("AUVSIM_PROFILES_DIR", Src("deploy/profiles").c_str(), 1);
  const Scenario s = ParseText(
      MinimalText("link_schedule:\n"
                  "  - {at_s: 60, duration_s: 30, links: all, profile: blackout_30s}\n"
                  "  - {at_s: 100, links: \"1-2\", profile: {name: lossy, loss: {model: bernoulli, "
                  "probability: 0.5}}}\n"
                  "  - {at_s: 120.5, links: \"vehicle:2\", profile: {latency_ms: 100}}\n"));
  ASSERT_EQ(s.link_schedule.size(), 3U);
  const LinkScheduleEntry& a = s.link_schedule[0];
  EXPECT_EQ(a.at_s, 60.0);
  ASSERT_TRUE(a.duration_s.has_value());
  EXPECT_EQ(*a.duration_s, 30.0);
  EXPECT_EQ(a.links, "all");
  EXPECT_EQ(a.profile_ref, "blackout_30s");
  EXPECT_EQ(a.line, 9);
  EXPECT_NE(a.profile_yaml.find("blackout_30s"), std::string::npos) << a.profile_yaml;
  EXPECT_NE(a.profile_yaml.find("blackouts"), std::string::npos) << "resolved, not a name";
  const LinkScheduleEntry& b = s.link_schedule[1];
  EXPECT_FALSE(b.duration_s.has_value()) << "until the end";
  EXPECT_TRUE(b.profile_ref.empty());
  EXPECT_NE(b.profile_yaml.find("lossy"), std::string::npos) << b.profile_yaml;
  EXPECT_NE(b.profile_yaml.find("probability: 0.5"), std::string::npos) << b.profile_yaml;
  const LinkScheduleEntry& c = s.link_schedule[2];
  EXPECT_EQ(c.at_s, 120.5);
  EXPECT_EQ(c.links, "vehicle:2");
  EXPECT_NE(c.profile_yaml.find("link_schedule[2]"), std::string::npos)
      << "an inline profile without a name is named after its entry: " << c.profile_yaml;

  ExpectRoundTrip(s);
  // The dump holds the profiles inline: it loads anywhere, with no profile directory.
  unsetenv("AUVSIM_PROFILES_DIR");
  const std::string dump = DumpScenario(s);
  const Scenario back = ParseScenario(dump, "elsewhere/dumped.yaml", "/nonexistent");
  ASSERT_EQ(back.link_schedule.size(), 3U);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(back.link_schedule[i].profile_yaml, s.link_schedule[i].profile_yaml) << i;
    EXPECT_EQ(back.link_schedule[i].links, s.link_schedule[i].links) << i;
    EXPECT_EQ(back.link_schedule[i].at_s, s.link_schedule[i].at_s) << i;
    EXPECT_EQ(back.link_schedule[i].duration_s, s.link_schedule[i].duration_s) << i;
  }
  EXPECT_EQ(ParseText(MinimalText()).link_schedule.size(), 0U);
  EXPECT_EQ(DumpScenario(ParseText(MinimalText())).find("link_schedule"), std::string::npos);
}

}  // namespace
}  // namespace auvsim
