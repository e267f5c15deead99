// `auvsim sim`'s run directory, written while the run is under way: trajectory.csv's rows on a
// thread of their own as the engine hands them over, so that on a second core the file costs
// the run almost no time (outside common/: the core starts no thread; architecture_test).
#pragma once

#include <memory>
#include <string>

#include "common/base/run_record.hpp"
#include "common/experiments/metrics.hpp"
#include "common/model/scenario.hpp"

namespace auvsim::cli {

/// scenario.yaml at once and trajectory.csv's rows as the engine hands them over (Push, from
/// EngineOptions::on_sample), by a writer thread; summary.json at the end (Finish). The files
/// are byte for byte those WriteRunDirectory (common/experiments/run_output.hpp) writes from the
/// finished record. They are written as <name>.partial and moved into place when all three are
/// complete, so an earlier run's files in the directory stay whole until then; a stream
/// destroyed before Finish (the run failed) removes its .partial files, and the directory if it
/// made it and it is empty.
class RunDirectoryStream {
 public:
  /// Creates `dir` (and parents), opens trajectory.csv.partial and starts the writer; the rows
  /// are of the vehicles of sc.vehicles, in that order (the engine's). `sc` must outlive the
  /// stream. Throws std::runtime_error naming the directory or file that cannot be made.
  RunDirectoryStream(std::string dir, const Scenario& sc);
  ~RunDirectoryStream();
  RunDirectoryStream(const RunDirectoryStream&) = delete;
  RunDirectoryStream& operator=(const RunDirectoryStream&) = delete;

  /// The newest sample of `rec` (rec.t.back(), rec.rows.back()), on the engine's thread after
  /// each sample. Never waits: the writer reads the samples in place, so `rec` is one record
  /// for the whole run, and it must outlive the stream (Engine::Run(RunRecord&), and the stream
  /// destroyed first, also when the run throws).
  void Push(const RunRecord& rec);
  /// Waits for the writer, writes summary.json from `rec` (the record the rows came from; the
  /// metrics are computed while the writer finishes) and moves the files into place. Throws
  /// std::runtime_error naming the file if a write failed.
  RunMetrics Finish(const RunRecord& rec);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace auvsim::cli
