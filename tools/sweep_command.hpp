// `auvsim sweep SCENARIO`: the robustness frontier of the formation controller over channel
// loss, delay, update period and burst length, hold and predict side by side. The grid, the
// runs and the aggregation are common/experiments/sweep.hpp; this is the command line and the
// output directory (who runs the runs, the progress line and the run store: tools/task_runner.hpp).
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "tools/task_runner.hpp"

namespace CLI {
class App;
}

namespace auvsim::cli {

struct SweepOptions {
  std::string scenario;
  std::string loss, delay_ms, period_s, burst;  // ranges A:B:STEP, empty: not swept
  std::string current_mps, nav_drift_mps, actuator_scale, turn_rate_dps;  // the effect axes
  std::string link_profile;  // baseline channel; empty: ideal
  double burst_loss = 0.3;
  int seeds = 1;
  std::string policy = "hold,predict";
  double duration_s = 0.0;
  bool duration_given = false;  // --duration was given (else the scenario's)
  bool grid = false;
  bool grid_limit_free = false;
  int jobs = 2;
  RunnerOptions runner;  // --cluster ADDR (docs/cluster/README.md); jobs and quiet from here
  std::string out;
  bool resume = false;        // keep the finished runs of --out (its runs.jsonl)
  bool export_tasks = false;  // write --out/tasks.jsonl and run nothing (Slurm)
  bool plot = false;
  bool quiet = false;
  // The shared-medium sweep (tools/medium_sweep_command.cpp): comma lists; --medium selects it.
  std::string medium;    // medium profiles
  std::string vehicles;  // vehicles sharing the channel
  std::string slot_s;    // TDMA / slotted-ALOHA slot lengths (s)
};

void AddSweepCommand(CLI::App& app, SweepOptions& options);
int RunSweepCommand(const SweepOptions& options);
/// `auvsim sweep SCENARIO --medium P1,P2 [--vehicles N,..] [--slot-s S,..]`
/// (common/experiments/medium_sweep.hpp).
int RunMediumSweepCommand(const SweepOptions& options);

// The pieces the sweeps share (tools/sweep_command.cpp): --cluster, --worker-auvsim and
// --cluster-timeout on a command; the runner of the options; "on 2 jobs" / "on the cluster A".
void AddClusterOptions(CLI::App& command, RunnerOptions& runner);
RunnerOptions Runner(const SweepOptions& options, const std::string& label);
std::string RunnerText(const SweepOptions& options);
/// Opens the run store of `dir` (with --resume: the interrupted sweep's), or with --export-tasks
/// writes the tasks. Returns -1 to go on, or the exit status (a message printed).
int OpenRunStore(const std::string& command, const SweepOptions& options, const std::string& dir,
                 const tasks::TaskSet& set, std::unique_ptr<RunStore>& store);
/// Prints why the runs stopped (a ClusterError, a StoreError, ...) and what is kept; returns the
/// exit status (bad input for a cluster that refused or could not be reached).
int ReportRunError(const std::string& command, const std::exception& error, const RunStore& store);

/// Runs body(i) for i in [0, n) on `jobs` worker threads (at least one, at most n). Each index
/// runs exactly once; the caller writes results by index, so the outcome does not depend on
/// the number of jobs. on_done(done) is called after each index completes, serialised (never
/// two at once), with the number completed so far. The first exception a body throws is
/// rethrown here after every worker has stopped; the remaining indices are then skipped.
inline void ParallelFor(std::size_t n, int jobs, const std::function<void(std::size_t)>& body,
                        const std::function<void(std::size_t)>& on_done = {}) {
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  std::mutex mutex;  // guards done, on_done and error
  std::size_t done = 0;
  std::exception_ptr error;
  const auto worker = [&] {
    while (!stop.load()) {
      const std::size_t i = next.fetch_add(1);
      if (i >= n) return;
      try {
        body(i);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(mutex);
        if (!error) error = std::current_exception();
        stop.store(true);
        return;
      }
      const std::lock_guard<std::mutex> lock(mutex);
      ++done;
      if (on_done) on_done(done);
    }
  };
  const std::size_t count = std::clamp<std::size_t>(static_cast<std::size_t>(std::max(jobs, 1)), 1,
                                                    std::max<std::size_t>(n, 1));
  std::vector<std::thread> pool;
  pool.reserve(count - 1);
  for (std::size_t k = 1; k < count; ++k) pool.emplace_back(worker);
  worker();  // the calling thread is worker 0
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace auvsim::cli
