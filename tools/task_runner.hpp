// Who runs a sweep's tasks (sweep_tasks.hpp): the local pool (threads in this process, on the
// in-memory baseline) or a Dask cluster (python/auvsim_py/cluster.py, a child process, whose
// workers run `auvsim task`). Either way each record goes to the run store as it finishes and
// a progress line with an ETA goes to stderr; the tables are then made from the store alone,
// so local and cluster give the same files.
//
// `auvsim task` (hidden) runs one task: its text on stdin, its record on stdout; with
// `--serve` one task a line for as long as stdin is open (what a Dask worker keeps running:
// one process and one scenario parse for many runs); with `--tasks FILE --index A[-B]` the
// runs A..B of a task file, one run-store line each (what a Slurm array job runs). `auvsim
// --version` names the build (VersionString): the cluster client refuses a worker whose auvsim
// prints anything else.
#pragma once

#include <functional>
#include <stdexcept>
#include <string>

#include "tools/run_store.hpp"
#include "tools/sweep_tasks.hpp"

namespace CLI {
class App;
}

namespace auvsim::cli {

/// "auvsim 0.1.0 build 6978d2c4...": the project version and the executable's GNU build ID (the
/// linker's hash of its contents), so two builds differ unless they are the same binary.
const std::string& VersionString();

/// How to run a task set; `cluster` empty: the local pool.
struct RunnerOptions {
  int jobs = 2;
  std::string cluster;                   // tcp://HOST:PORT of a Dask scheduler
  std::string worker_auvsim = "auvsim";  // the executable on the workers (their PATH)
  double cluster_timeout_s = 10.0;       // connecting to the scheduler
  bool quiet = false;
  std::string label = "sweep";  // the progress line's first word
};

/// A cluster that cannot run the tasks: `bad_input` when the scheduler could not be reached or
/// refused (the address, the workers' build), else a task failed.
class ClusterError : public std::runtime_error {
 public:
  ClusterError(const std::string& message, bool bad_input)
      : std::runtime_error(message), bad_input_(bad_input) {}
  [[nodiscard]] bool bad_input() const { return bad_input_; }

 private:
  bool bad_input_;
};

/// Checks a --cluster address: tcp://HOST:PORT (or HOST:PORT). Throws ClusterError(bad input).
void CheckSchedulerAddress(const std::string& address);

/// Where a record goes as its run finishes; called from several threads at once (the local
/// pool), so it must be safe for that (RunStore::Add is).
using RecordSink = std::function<void(std::size_t, tasks::json)>;

/// Runs the runs `indices` of `set`: locally by run_local(i) on o.jobs threads, or on
/// o.cluster (the task file in `work_dir`); each record goes to `sink` as it finishes. The
/// progress line counts `before` runs already done of `total`. Returns the wall time (s).
/// Throws ClusterError (the sink has what finished).
double RunTasks(const tasks::TaskSet& set, const std::vector<std::size_t>& indices,
                const RunnerOptions& o, const std::function<tasks::json(std::size_t)>& run_local,
                const RecordSink& sink, const std::filesystem::path& work_dir, std::size_t total,
                std::size_t before);

/// RunTasks of every run not yet in `store`, into it.
double RunPending(const tasks::TaskSet& set, RunStore& store, const RunnerOptions& o,
                  const std::function<tasks::json(std::size_t)>& run_local);

struct TaskOptions {
  std::string tasks_file;  // empty: one task on stdin
  std::string index;       // "A" or "A-B" (with tasks_file)
  bool serve = false;      // tasks on stdin one a line, {"record": ...} or {"task_error": ...} out
};
void AddTaskCommand(CLI::App& app, TaskOptions& options);
int RunTaskCommand(const TaskOptions& options);

}  // namespace auvsim::cli
