// `auvsim report RUN_DIR`: makes sure the run directory has its metrics (for a killed
// distributed run, rebuilds trajectory.csv and summary.json from recording.sqlite with the
// same code the monitor uses), then runs python/auvsim_py/make_report.py, which only draws and
// renders.
#include "tools/report_command.hpp"

#include <CLI/CLI.hpp>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "common/config/config.hpp"
#include "common/experiments/run_output.hpp"
#include "launcher/programs.hpp"
#include "recording/recording.hpp"

namespace auvsim::cli {

namespace fs = std::filesystem;

void AddReportCommand(CLI::App& app, ReportOptions& o) {
  CLI::App* report = app.add_subcommand(
      "report",
      "Write a self-contained HTML report of a run directory (RUN_DIR/report.html); "
      "for a killed run, first rebuilds trajectory.csv and summary.json from recording.sqlite");
  report->add_option("run_dir", o.run_dir, "Run directory")->required();
  report->add_option("--out", o.out, "Output file (default RUN_DIR/report.html)");
}

namespace {

/// trajectory.csv and summary.json of a run that left only its recording (the monitor was
/// killed): ToRunRecord and WriteRunDirectory's writers, as at the end of a run, and
/// "rebuilt_from": "recording.sqlite" in the summary.
int RebuildFromRecording(const std::string& dir) {
  const std::string scenario_path = dir + "/scenario.yaml";
  if (!fs::exists(scenario_path)) {
    std::cerr << "auvsim report: " << scenario_path
              << ": missing: needed to rebuild the metrics from recording.sqlite\n";
    return kExitBadInput;
  }
  try {
    const Scenario sc = LoadScenario(scenario_path);
    const Recording recording = ReadRecording(dir + "/recording.sqlite");
    const RunRecord rec = ToRunRecord(recording, sc, sc.record_hz);
    WriteTrajectoryCsv(dir + "/trajectory.csv", sc, rec);
    nlohmann::json summary = nlohmann::json::parse(
        WriteSummaryJson(dir + "/summary.json", sc, rec, ComputeMetrics(sc, rec)));
    summary["rebuilt_from"] = "recording.sqlite";
    std::ofstream(dir + "/summary.json") << summary.dump(2) << '\n';
    std::cout << "auvsim report: rebuilt trajectory.csv and summary.json from " << dir
              << "/recording.sqlite\n";
  } catch (const ConfigError& e) {
    std::cerr << e.what() << '\n';
    return kExitBadInput;
  } catch (const RecordingError& e) {
    std::cerr << "auvsim report: " << dir << "/recording.sqlite: " << e.what() << '\n';
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "auvsim report: " << e.what() << '\n';
    return kExitRunFailed;
  }
  return kExitOk;
}

}  // namespace

int RunReport(const ReportOptions& o) {
  const std::string& dir = o.run_dir;
  std::error_code ec;
  const bool have_metrics =
      fs::exists(dir + "/summary.json", ec) && fs::exists(dir + "/trajectory.csv", ec);
  if (fs::is_directory(dir, ec) && !have_metrics && fs::exists(dir + "/recording.sqlite", ec)) {
    if (const int rc = RebuildFromRecording(dir); rc != kExitOk) return rc;
  }
  std::vector<std::string> args = {dir};
  if (!o.out.empty()) args.insert(args.end(), {"--out", o.out});
  const int rc = RunPythonTool("auvsim_py/make_report.py", args);
  if (rc == kExitOk || rc == kExitBadInput) return rc;
  std::cerr << "auvsim report: report.py failed (exit status " << rc << ")\n";
  return kExitRunFailed;
}

}  // namespace auvsim::cli
