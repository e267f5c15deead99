// Internal to the scenario and vehicle loader (config.cpp, config_schema_vehicle.cpp,
// config_dump.cpp): the yaml:: reader names they use, the enum and coefficient tables shared
// by the reader and the dump, and the vehicle reader.
#pragma once

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <numbers>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/base/yaml_reader.hpp"
#include "common/config/config.hpp"
#include "common/model/leader_input.hpp"

namespace auvsim::config_detail {

using yaml::Check;
using yaml::ColumnOf;
using yaml::Ctx;
using yaml::EditDistance;
using yaml::EmitKeyList;
using yaml::EmitKeyNum;
using yaml::EmitList;
using yaml::EmitNum;
using yaml::EnumField;
using yaml::Field;
using yaml::Index;
using yaml::IntRange;
using yaml::Join;
using yaml::kAllPositive;
using yaml::KindOf;
using yaml::kNonNegative;
using yaml::kPositive;
using yaml::LineOf;
using yaml::LoadDocument;
using yaml::MapView;
using yaml::NameOf;
using yaml::NameTable;
using yaml::Num;
using yaml::NumList;
using yaml::ReadDouble;
using yaml::ReadFile;
using yaml::ReadInt;
using yaml::ReadInteger;
using yaml::ReadString;
using yaml::ReadUint64;
using yaml::ReadValue;
using yaml::ReadVector;

inline constexpr double kDegToRad = std::numbers::pi / 180.0;

inline const Check<double> kNonPositive = [](const double& v) -> std::optional<std::string> {
  if (v <= 0.0) return std::nullopt;
  return "must be <= 0 in Prestero's sign convention, got " + Num(v);
};

inline const Check<std::string> kNotEmpty = [](const std::string& v) -> std::optional<std::string> {
  if (!v.empty()) return std::nullopt;
  return "must not be empty";
};

// ---------------------------------------------------------------------------------------------
// Formatting helpers.

inline std::string Stem(const std::string& path) {
  const std::string stem = std::filesystem::path(path).stem().string();
  return stem.empty() ? path : stem;
}

// ---------------------------------------------------------------------------------------------
// Enum tables (shared by the reader and the dump).

inline const NameTable<NuDotDMode> kNuDotDNames = {
    {"exact", NuDotDMode::kExact},
    {"backward_difference", NuDotDMode::kBackwardDifference},
    {"zero", NuDotDMode::kZero}};
inline const NameTable<LeaderInputPolicy> kLeaderInputNames = [] {
  NameTable<LeaderInputPolicy> t;
  for (const auto& [name, p] : kLeaderInputPolicyNames) t.emplace_back(std::string(name), p);
  return t;
}();
inline const NameTable<VirtualInit> kVirtualInitNames = {
    {"follower_position", VirtualInit::kFollowerPosition}, {"zero", VirtualInit::kZero}};
inline const NameTable<CommunicationSpec::Mode> kModeNames = {
    {"continuous", CommunicationSpec::Mode::kContinuous},
    {"sampled", CommunicationSpec::Mode::kSampled}};

inline const NameTable<ControlLaw> kControlLawNames = {{"paper", ControlLaw::kPaper},
                                                       {"autopilot", ControlLaw::kAutopilot}};

inline Check<double> OpenRange(double lo, double hi) {
  return [lo, hi](const double& v) -> std::optional<std::string> {
    if (v > lo && v <= hi) return std::nullopt;
    return "must be > " + Num(lo) + " and <= " + Num(hi) + ", got " + Num(v);
  };
}

inline const NameTable<ActuatorSpec::Model> kActuatorModelNames = {
    {"ideal", ActuatorSpec::Model::kIdeal},
    {"saturation", ActuatorSpec::Model::kSaturation},
    {"propeller_fins", ActuatorSpec::Model::kPropellerFins},
    {"off", ActuatorSpec::Model::kOff}};
inline const NameTable<NavigationSpec::Model> kNavigationModelNames = {
    {"truth", NavigationSpec::Model::kTruth},
    {"dead_reckoning", NavigationSpec::Model::kDeadReckoning}};

/// Reads a vehicle (a vehicle file, or the inline `vehicle:` mapping) at `path`.
void ReadVehicle(Ctx& ctx, const YAML::Node& node, const std::string& path,
                 const std::string& default_name, VehicleParams* p);

}  // namespace auvsim::config_detail
