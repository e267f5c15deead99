// `auvsim report RUN_DIR [--out FILE]`: writes the run directory's self-contained HTML report
// (RUN_DIR/report.html) by running tools/report.py, shipped in share/auvsim/.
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

/// Runs report.py; returns its exit status (0 ok, 2 bad input), 1 if it could not be run.
int RunReport(const ReportOptions& options);

}  // namespace auvsim::cli
