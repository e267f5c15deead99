// Strict loading of scenario and vehicle files (YAML) into the plain structs of scenario.hpp.
//
// Every key is read; unknown keys, missing required keys, wrong types, non-finite numbers,
// out-of-range values and inconsistent references (the formation, see formation.hpp) are all
// collected and thrown together in one ConfigError, each naming the file, the key path and the
// line. Keys carry their unit (step_ms, euler_deg, ...); the loader converts to SI once.
// The accepted keys are listed at the top of config.cpp.
#pragma once

#include <string>
#include <vector>

#include "common/base/config_issue.hpp"
#include "common/model/scenario.hpp"
#include "common/model/vehicle_params.hpp"

namespace auvsim {

/// Loads a vehicle file (deploy/vehicles/*.yaml). Throws ConfigError.
VehicleParams LoadVehicle(const std::string& path);

/// Parses vehicle-file text; `display_name` is used in messages and as the default name.
VehicleParams ParseVehicle(const std::string& yaml_text, const std::string& display_name);

/// Loads a scenario file: resolves `vehicle_file` relative to the scenario's directory (or
/// reads an inline `vehicle:` mapping), validates the formation, sets `source_file`.
/// Throws ConfigError holding every problem in the scenario and in its vehicle file.
Scenario LoadScenario(const std::string& path);

/// As LoadScenario, from text. `display_name` names the text in messages (and gives the
/// default scenario name, its stem); `vehicle_file` is resolved relative to `base_dir`.
Scenario ParseScenario(const std::string& yaml_text, const std::string& display_name,
                       const std::string& base_dir);

/// The resolved scenario as YAML: every default filled in, the seed written, the vehicle
/// parameters inline under `vehicle:`. ParseScenario(DumpScenario(s)) gives back s (except
/// for the provenance fields source_file and vehicle_file, which are written as comments).
std::string DumpScenario(const Scenario& scenario);

// The scenario schema (config_schema.cpp) declares every key of a scenario file once; these
// walk it.

/// Where `a` and `b` differ, key by key over every key of the schema and the vehicle
/// parameters ("vehicles[1].offset_m: [8, 8, 0] != [8, 8, 1]"); empty: the same run. The
/// provenance fields (source_file, vehicle_file) are not compared.
std::vector<std::string> ScenarioDifferences(const Scenario& a, const Scenario& b);

/// The key paths of `s` whose values are off their defaults ("vehicles[1].leader_input").
std::vector<std::string> ScenarioKeysOffDefault(const Scenario& s);

/// Every key path of the schema, as the key table names them ("vehicles[].initial.nu").
std::vector<std::string> ScenarioKeyPaths();

/// The scenario keys as a Markdown table: key, type and bound, default, meaning.
std::string ScenarioKeyTable();

}  // namespace auvsim
