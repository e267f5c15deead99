// What the scenario-loading tests share (config_test.cpp, config_errors_test.cpp): paths of the
// test data, a minimal valid scenario, and assertions on the issues a load reports.
#pragma once

#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "common/config/config.hpp"

namespace auvsim::config_test {

inline std::string Src(const std::string& rel) {
  return std::string(AUVSIM_SOURCE_DIR) + "/" + rel;
}
inline std::string Bad(const std::string& name) { return Src("tests/data/bad/" + name); }
inline std::string ScenarioDir() { return Src("deploy/scenarios"); }

inline std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline std::string Describe(const std::vector<ConfigIssue>& issues) {
  std::string s;
  for (const auto& i : issues) s += "  " + ToString(i) + "\n";
  return s;
}

/// Runs `fn`, which must throw ConfigError, and returns its issues.
inline std::vector<ConfigIssue> IssuesOf(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const ConfigError& e) {
    EXPECT_FALSE(e.issues().empty());
    return e.issues();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "threw something other than ConfigError: " << e.what();
    return {};
  }
  ADD_FAILURE() << "did not throw";
  return {};
}

/// Whether some issue has this key path, line and a message containing `fragment`.
inline ::testing::AssertionResult HasIssue(const std::vector<ConfigIssue>& issues,
                                           const std::string& key_path, int line,
                                           const std::string& fragment) {
  for (const auto& i : issues) {
    if (i.key_path == key_path && i.line == line && i.message.find(fragment) != std::string::npos) {
      return ::testing::AssertionSuccess();
    }
  }
  return ::testing::AssertionFailure() << "no issue at '" << key_path << "' line " << line
                                       << " containing '" << fragment << "'; got:\n"
                                       << Describe(issues);
}

inline const std::string kVehicleRel = "../../deploy/vehicles/remus100.yaml";

/// A small valid scenario as text; `extra` is appended at the top level.
inline std::string MinimalText(const std::string& extra = "") {
  return "duration_s: 60\n"
         "step_ms: 10\n"
         "vehicle_file: " +
         kVehicleRel +
         "\n"
         "leader_trajectory: {type: line, origin_m: [0, 0, 5], velocity_mps: [1, 0.5, 0]}\n"
         "vehicles:\n"
         "  - id: 1\n"
         "  - {id: 2, leader: 1, offset_m: [8, 8, 0]}\n" +
         extra;
}
inline Scenario ParseText(const std::string& text) {
  return ParseScenario(text, "inline_test.yaml", Src("tests/data"));
}

}  // namespace auvsim::config_test
