// `auvsim scenario scale N [--exchange-hz R] [--truth-hz R] [--duration S] [--branching B]
// [--vehicle-file FILE] [--out FILE]`: writes a scaling scenario
// (common/experiments/scale_scenario.hpp), checked by the strict loader before it is written.
// `auvsim scenario keys`: prints the scenario keys as the Markdown table of docs/reference.md
// (common/config/config_schema.cpp).
#pragma once

#include <string>

#include "common/experiments/scale_scenario.hpp"

namespace CLI {
class App;
}

namespace auvsim::cli {

struct ScenarioOptions {
  ScaleSpec scale;
  std::string vehicle_file;  // empty: the REMUS 100 file shipped in share/auvsim/vehicles/
  std::string out;           // empty: standard output
  bool keys = false;         // `scenario keys`
};

void AddScenarioCommand(CLI::App& app, ScenarioOptions& options);
int RunScenarioCommand(const ScenarioOptions& options);

}  // namespace auvsim::cli
