// Scenario loading, bad input: invalid profile files in a schedule, several errors reported at
// once, wrong shapes anywhere, vehicle and trajectory rules, and hostile or truncated text that
// must parse or throw ConfigError, never crash.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "common/config/config.hpp"
#include "tests/unit/config_test_support.hpp"

namespace auvsim {
namespace {

using namespace config_test;  // NOLINT(google-build-using-namespace)

TEST(ConfigSchedule, AnInvalidProfileFileReportsItsOwnIssues) {
  const auto issues = IssuesOf([] {
    ParseText(
        MinimalText("link_schedule:\n"
                    "  - {at_s: 1, links: all, profile: profiles/bad_many.yaml}\n"));
  });
  EXPECT_TRUE(HasIssue(issues, "link_schedule[0].profile", 9, "is not valid"));
  std::size_t from_profile = 0;
  for (const auto& i : issues) {
    if (i.file.find("bad_many.yaml") != std::string::npos && i.line > 0) ++from_profile;
  }
  EXPECT_GE(from_profile, 2U) << Describe(issues);
}

TEST(ConfigSchedule, ShapesAndMissingKeys) {
  const auto issues = IssuesOf([] {
    ParseText(
        MinimalText("link_schedule:\n"
                    "  - {at_s: 1, profile: ideal}\n"
                    "  - {links: all, profile: ideal, when: 3}\n"
                    "  - {at_s: 1, links: all, profile: [1, 2]}\n"
                    "  - 5\n"));
  });
  EXPECT_TRUE(HasIssue(issues, "link_schedule[0].links", 9, "missing required key 'links'"));
  EXPECT_TRUE(HasIssue(issues, "link_schedule[1].at_s", 10, "missing required key 'at_s'"));
  EXPECT_TRUE(HasIssue(issues, "link_schedule[1].when", 10, "unknown key 'when'"));
  EXPECT_TRUE(HasIssue(issues, "link_schedule[2].profile", 11, "expected a profile name"));
  EXPECT_TRUE(HasIssue(issues, "link_schedule[3]", 12, "expected a mapping"));
  EXPECT_EQ(issues.size(), 5U) << Describe(issues);
  const auto not_list = IssuesOf([] { ParseText(MinimalText("link_schedule: {at_s: 1}\n")); });
  EXPECT_TRUE(HasIssue(not_list, "link_schedule", 8, "expected a list"));
}

TEST(ConfigBadScenario, SeveralErrorsAreAllReportedAtOnce) {
  const auto issues = IssuesOf([] { LoadScenario(Bad("several_errors.yaml")); });
  EXPECT_EQ(issues.size(), 4U) << Describe(issues);
  EXPECT_TRUE(HasIssue(issues, "duration_s", 3, "must be > 0, got -1"));
  EXPECT_TRUE(HasIssue(issues, "controller.kappa", 7, "must be > 0, got 0"));
  EXPECT_TRUE(HasIssue(issues, "controller.colour", 8, "unknown key 'colour'"));
  EXPECT_TRUE(HasIssue(issues, "vehicles[1].leader", 13, "unknown leader id 7"));  // formation
  try {
    LoadScenario(Bad("several_errors.yaml"));
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_EQ(std::count(what.begin(), what.end(), '\n'), 3) << what;
    EXPECT_NE(what.find("several_errors.yaml:13:5: vehicles[1].leader: unknown leader id 7"),
              std::string::npos)
        << what;
  }
}

TEST(ConfigBadScenario, MissingScenarioFile) {
  const auto issues = IssuesOf([] { LoadScenario(Bad("does_not_exist.yaml")); });
  EXPECT_TRUE(HasIssue(issues, "", 0, "cannot read the file"));
  const auto vissues = IssuesOf([] { LoadVehicle(Bad("does_not_exist.yaml")); });
  EXPECT_TRUE(HasIssue(vissues, "", 0, "cannot read the file"));
  const auto dir = IssuesOf([] { LoadScenario(Src("tests/data/bad")); });  // a directory
  EXPECT_TRUE(HasIssue(dir, "", 0, "cannot read the file"));
}

TEST(ConfigBadScenario, WrongShapesAnywhere) {
  struct Shape {
    std::string extra;
    std::string path;
    std::string fragment;
  };
  const std::vector<Shape> shapes = {
      {"controller: 5\n", "controller", "expected a mapping, got the scalar '5'"},
      {"communication: [sampled]\n", "communication", "expected a mapping, got a list"},
      {"metrics: {tolerance_m: {a: 1}}\n", "metrics.tolerance_m", "expected a number"},
      {"seed: 1.5\n", "seed", "non-negative integer"},
      {"name: [a]\n", "name", "expected a string, got a list"},
      {"monitor_hz: 0\n", "monitor_hz", "must be > 0"},
      {"communication: {rate_hz: -1}\n", "communication.rate_hz", "must be > 0"},
      {"communication: {mode: burst}\n", "communication.mode", "expected one of: continuous"},
      {"controller: {K: [1, 2]}\n", "controller.K", "expected 3 numbers, got 2"},
      {"controller: {h: 1}\n", "controller.h", "expected 3 rows of 6 numbers"},
      {"controller: {k: -0.5}\n", "controller.k", "must be > 0"},
      {"controller: {nu_dot_d: fast}\n", "controller.nu_dot_d", "backward_difference"},
      {"metrics: {settle_threshold_m: 0}\n", "metrics.settle_threshold_m", "must be > 0"},
      {"? [1, 2]\n: 3\n", "", "a key must be a plain name"},
  };
  for (const auto& s : shapes) {
    SCOPED_TRACE(s.extra);
    const auto issues = IssuesOf([&] { ParseText(MinimalText(s.extra)); });
    EXPECT_TRUE(HasIssue(issues, s.path, 8, s.fragment));
    EXPECT_EQ(issues.size(), 1U) << Describe(issues);
  }
}

TEST(ConfigBadScenario, VehicleEntryShapes) {
  const auto base = [](const std::string& vehicles) {
    return "duration_s: 60\nstep_ms: 10\nvehicle_file: " + kVehicleRel +
           "\nleader_trajectory: {type: line, origin_m: [0, 0, 5], velocity_mps: [1, 0, 0]}\n"
           "vehicles:\n" +
           vehicles;
  };
  auto issues = IssuesOf([&] { ParseText(base("  - 5\n")); });
  EXPECT_TRUE(HasIssue(issues, "vehicles[0]", 6, "expected a mapping, got the scalar '5'"));
  issues = IssuesOf([&] { ParseText(base("  - {id: one}\n")); });
  EXPECT_TRUE(HasIssue(issues, "vehicles[0].id", 6, "expected an integer, got 'one'"));
  EXPECT_EQ(issues.size(), 1U) << Describe(issues);  // no spurious formation errors
  issues = IssuesOf([&] { ParseText(base("  - {id: 1, initial: 3}\n")); });
  EXPECT_TRUE(HasIssue(issues, "vehicles[0].initial", 6, "expected a mapping"));
  issues = IssuesOf([&] { ParseText(base("  - {id: 1, colour: red}\n")); });
  EXPECT_TRUE(HasIssue(issues, "vehicles[0].colour", 6, "unknown key 'colour'"));
  issues = IssuesOf([&] { ParseText(base("  []\n")); });
  EXPECT_TRUE(HasIssue(issues, "vehicles", 5, "at least one vehicle"));
  issues = IssuesOf([&] {
    ParseText(
        base("  - {id: 1, leader: 2, offset_m: [0, 0, 0]}\n"
             "  - {id: 2, leader: 1, offset_m: [0, 0, 0]}\n"));
  });
  EXPECT_TRUE(HasIssue(issues, "vehicles", 5, "no global leader"));
  EXPECT_TRUE(HasIssue(issues, "vehicles[0].leader", 6, "cycle: 1 -> 2 -> 1"));
}

TEST(ConfigBadScenario, TrajectoryRules) {
  const auto with = [](const std::string& traj) {
    std::string text = MinimalText();
    const std::string old_line =
        "leader_trajectory: {type: line, origin_m: [0, 0, 5], velocity_mps: [1, 0.5, 0]}";
    text.replace(text.find(old_line), old_line.size(), "leader_trajectory: " + traj);
    return text;
  };
  struct Rule {
    std::string traj;
    std::string path;
    std::string fragment;
  };
  const std::vector<Rule> rules = {
      {"{origin_m: [0, 0, 5]}", "leader_trajectory.type", "missing required key 'type'"},
      {"{type: line, origin_m: [0, 0, 5]}", "leader_trajectory.velocity_mps", "missing"},
      {"{type: line, origin_m: [0, 0, 5], velocity_mps: [1, 0, 0], radius_m: 3}",
       "leader_trajectory.radius_m", "key 'radius_m' does not apply to type 'line'"},
      {"{type: circle, center_m: [0, 0, 5], radius_m: 5, speed_mps: 1, vertical_rate_mps: 1}",
       "leader_trajectory.vertical_rate_mps", "does not apply to type 'circle'"},
      {"{type: helix, center_m: [0, 0, 5], radius_m: -5, speed_mps: 1}",
       "leader_trajectory.radius_m", "must be > 0"},
      {"{type: polyline, waypoints_m: [[0, 0, 5], [0, 0, 5]], speed_mps: 1}",
       "leader_trajectory.waypoints_m[1]", "zero length"},
      {"{type: polyline, waypoints_m: [[0, 0, 5], [9, 0, 5]], speed_mps: 0}",
       "leader_trajectory.speed_mps", "must be > 0"},
      {"{type: lawnmower, origin_m: [0, 0, 5], leg_length_m: 50, spacing_m: 10, legs: 0,"
       " speed_mps: 1}",
       "leader_trajectory.legs", "must be >= 1"},
      {"line", "leader_trajectory", "expected a mapping"},
  };
  for (const auto& r : rules) {
    SCOPED_TRACE(r.traj);
    const auto issues = IssuesOf([&] { ParseText(with(r.traj)); });
    EXPECT_TRUE(HasIssue(issues, r.path, 4, r.fragment));
    EXPECT_EQ(issues.size(), 1U) << Describe(issues);
  }
}

// ---------------------------------------------------------------------------------------------
// Never crash: hostile input and every truncation / line deletion of a real scenario either
// parses or throws ConfigError.

void ExpectParsesOrConfigError(const std::string& text) {
  try {
    ParseScenario(text, "fuzz.yaml", ScenarioDir());
  } catch (const ConfigError& e) {
    for (const auto& i : e.issues()) {
      EXPECT_FALSE(i.message.empty());
      EXPECT_GE(i.line, 0);
    }
  } catch (const std::exception& e) {
    ADD_FAILURE() << "unexpected exception " << e.what() << " for:\n" << text;
  }
}

TEST(ConfigRobustness, HostileInputs) {
  std::string deep(5000, '[');
  const std::vector<std::string> inputs = {"",
                                           " ",
                                           "\n\n",
                                           "~",
                                           "null",
                                           "[]",
                                           "{}",
                                           "- - -",
                                           ":",
                                           "a",
                                           "a: {b: [",
                                           "\t",
                                           "vehicles: [[]]",
                                           "vehicles: [~, ~]",
                                           "&a [*a]",
                                           "x: &a {y: *a}",
                                           "--- 1\n--- 2",
                                           "key: !!binary AAAA",
                                           "%YAML 1.2\n---\n{}",
                                           std::string("\0\1\2\377", 4),
                                           deep,
                                           "vehicles: [{id: 1}, {id: 1, leader: 1}]",
                                           "step_ms: 1e999",
                                           "seed: 99999999999999999999",
                                           "vehicles: [{id: 99999999999999}]",
                                           "leader_trajectory: {type: ~}"};
  for (const auto& in : inputs) ExpectParsesOrConfigError(in);
}

TEST(ConfigRobustness, TruncationsAndDeletionsOfARealScenario) {
  const std::string text = ReadText(ScenarioDir() + "/paper_prism.yaml");
  ASSERT_FALSE(text.empty());
  for (std::size_t n = 0; n < text.size(); n += 3) ExpectParsesOrConfigError(text.substr(0, n));
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  for (std::size_t skip = 0; skip < lines.size(); ++skip) {
    std::string t;
    for (std::size_t i = 0; i < lines.size(); ++i) {
      if (i != skip) t += lines[i] + "\n";
    }
    ExpectParsesOrConfigError(t);
  }
}

}  // namespace
}  // namespace auvsim
