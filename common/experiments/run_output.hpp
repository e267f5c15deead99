// The run directory (docs/design.md, a contract): trajectory.csv, summary.json, scenario.yaml.
// Plots and the report are made from these files by python/auvsim_py/plot_run.py.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "common/base/run_record.hpp"
#include "common/experiments/metrics.hpp"
#include "common/model/scenario.hpp"

namespace auvsim {

/// Header: t, then per vehicle <id>.x y z phi theta psi u v w p q r tauX tauM tauN xd yd zd
/// xe ye ze tauX_dlv tauM_dlv tauN_dlv. x..r: the true state; tauX tauM tauN: what the
/// controller asked; xd yd zd: the vehicle's desired position (global leader: eta1_gld;
/// follower: leader's true position + d); xe ye ze: the vehicle's own position estimate (the
/// truth unless the scenario has navigation error); tauX_dlv tauM_dlv tauN_dlv: what the
/// actuators delivered (= asked with ideal actuators). Empty cells: not reported (distributed
/// runs record the truth message, which carries neither).
void WriteTrajectoryCsv(const std::string& path, const Scenario& sc, const RunRecord& rec);

/// trajectory.csv sample by sample: the header at construction (the vehicles `ids`, as in a
/// record), then a row per Row, written through a buffer of about 64 KiB; Close flushes it.
/// WriteTrajectoryCsv writes a whole record with it. Throws std::runtime_error naming the file
/// if it cannot be opened (construction) or a write failed (Close).
class TrajectoryCsvWriter {
 public:
  TrajectoryCsvWriter(const std::string& path, const Scenario& sc, const std::vector<int>& ids);
  ~TrajectoryCsvWriter();
  TrajectoryCsvWriter(const TrajectoryCsvWriter&) = delete;
  TrajectoryCsvWriter& operator=(const TrajectoryCsvWriter&) = delete;

  void Row(double t, TruthRows::Row row);  // row[i]: vehicle ids[i] at t
  void Close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// scenario.yaml: the resolved scenario (DumpScenario).
void WriteScenarioYaml(const std::string& path, const Scenario& sc);

/// Writes x as fmt's "{}" does, the shortest text that reads back to x ("0.1", "-0", "1e-05",
/// "1.2345e+20", "nan"), at `out` and returns its end: the numbers of trajectory.csv. The text
/// is at most 24 characters, but WriteShortest may write up to kShortestScratch bytes from
/// `out` (fixed-size copies), so `out` needs that much room.
inline constexpr std::size_t kShortestScratch = 48;
char* WriteShortest(char* out, double x);

/// summary.json: metrics, "complete", per-vehicle travel direction, links, the events, the
/// phases (degraded stretches from the link_profile events, with recovery times:
/// common/experiments/soak.hpp) and the numbers of rec.numbers. Returns the JSON text it wrote.
std::string WriteSummaryJson(const std::string& path, const Scenario& sc, const RunRecord& rec,
                             const RunMetrics& metrics);

/// Creates `dir` (and parents) and writes trajectory.csv, summary.json and scenario.yaml.
/// Throws std::runtime_error naming the file if a write fails.
RunMetrics WriteRunDirectory(const std::string& dir, const Scenario& sc, const RunRecord& rec);

/// Default run directory: runs/<UTC timestamp>-<scenario name>.
std::string DefaultRunDirectory(const Scenario& sc);

}  // namespace auvsim
