#include "tools/scenario_command.hpp"

#include <CLI/CLI.hpp>
#include <fstream>
#include <iostream>
#include <stdexcept>

#include "common/config/config.hpp"
#include "launcher/programs.hpp"

namespace auvsim::cli {

void AddScenarioCommand(CLI::App& app, ScenarioOptions& o) {
  CLI::App* scenario = app.add_subcommand("scenario", "Generate scenario files");
  scenario->require_subcommand(1);
  CLI::App* scale = scenario->add_subcommand(
      "scale",
      "A leader and N - 1 followers in a tree on a grid, each starting at its place "
      "(valid in-process at any N)");
  ScaleSpec& s = o.scale;
  scale->add_option("n", s.vehicles, "Number of vehicles, the leader included")->required();
  scale->add_option("--exchange-hz", s.exchange_hz, "Position exchange rate (default 100)");
  scale->add_option("--truth-hz", s.truth_hz, "Truth (monitor) rate (default 10)");
  scale->add_option("--duration", s.duration_s, "Duration in seconds (default 60)");
  scale->add_option("--branching", s.branching, "Followers per leader in the tree (default 3)");
  scale->add_option("--vehicle-file", o.vehicle_file,
                    "Vehicle file (default: REMUS 100, share/auvsim/vehicles/)");
  scale->add_option("--out", o.out, "Scenario file to write (default: standard output)");
  scenario
      ->add_subcommand("keys",
                       "Print every scenario key (type, bound, default, meaning) as the Markdown "
                       "table of docs/reference.md")
      ->callback([&o] { o.keys = true; });
}

int RunScenarioCommand(const ScenarioOptions& o) {
  if (o.keys) {
    std::cout << ScenarioKeyTable();
    return kExitOk;
  }
  const std::string vehicle_file =
      o.vehicle_file.empty() ? FindShared("vehicles/remus100.yaml") : o.vehicle_file;
  if (vehicle_file.empty()) {
    std::cerr << "auvsim scenario: vehicles/remus100.yaml not found next to the executable "
                 "(share/auvsim/); give --vehicle-file\n";
    return kExitBadInput;
  }
  std::string yaml;
  try {
    const Scenario sc = MakeScaleScenario(o.scale, LoadVehicle(vehicle_file));
    yaml = DumpScenario(sc);
    // What is written must load as it is (rates against the step, the formation).
    ParseScenario(yaml, sc.name + ".yaml", ".");
  } catch (const std::exception& e) {
    std::cerr << "auvsim scenario scale: " << e.what() << '\n';
    return kExitBadInput;
  }
  if (o.out.empty()) {
    std::cout << yaml;
    return kExitOk;
  }
  std::ofstream f(o.out);
  f << yaml;
  f.close();
  if (!f) {
    std::cerr << "auvsim scenario: cannot write " << o.out << '\n';
    return kExitRunFailed;
  }
  return kExitOk;
}

}  // namespace auvsim::cli
