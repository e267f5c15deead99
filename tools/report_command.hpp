// `auvsim report RUN_DIR [--out FILE]`: writes the run directory's self-contained HTML report
// (RUN_DIR/report.html) by running python/auvsim_py/make_report.py, shipped in share/auvsim/. A run
// that left only recording.sqlite (a killed monitor) first gets its trajectory.csv and summary.json
// rebuilt from the recording: the metrics are always computed here, in C++.
#pragma once

#include <string>

namespace CLI {
class App;
}

namespace auvsim::cli {

struct ReportOptions {
  std::string run_dir;
  std::string out;  // empty: RUN_DIR/report.html
};

void AddReportCommand(CLI::App& app, ReportOptions& options);

/// Rebuilds the metrics if needed and runs report.py; returns 0 ok, 2 bad input, 1 otherwise.
int RunReport(const ReportOptions& options);

}  // namespace auvsim::cli
