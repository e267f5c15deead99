// `auvsim sweep SCENARIO`: many in-process runs over channel parameters
// (common/experiments/sweep.hpp), as tasks (tools/sweep_tasks.hpp) on the local pool or a Dask
// cluster (tools/task_runner.hpp), kept in runs.jsonl as they finish (tools/run_store.hpp), written
// as sweep.csv / sweep.json / scenario.yaml.
#include "tools/sweep_command.hpp"

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "common/config/config.hpp"
#include "common/experiments/metrics.hpp"
#include "common/experiments/run_output.hpp"
#include "common/experiments/sweep.hpp"
#include "launcher/programs.hpp"
#include "tools/run_store.hpp"
#include "tools/sweep_tasks.hpp"
#include "tools/task_runner.hpp"

namespace auvsim::cli {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

/// Runs python/auvsim_py/plot_sweep.py on a sweep directory; true if the plots were written.
bool MakeSweepPlots(const std::string& dir, bool quiet) {
  if (RunPythonTool("auvsim_py/plot_sweep.py", {dir}, quiet) == 0) return true;
  std::cerr << "auvsim sweep: plotting failed (plot_sweep.py " << dir << ")\n";
  return false;
}

void WriteFile(const fs::path& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
  f.close();
  if (!f) throw std::runtime_error("cannot write " + path.string());
}

sweep::SweepSpec MakeSpec(const SweepOptions& o) {
  sweep::SweepSpec spec;
  const std::string* ranges[] = {&o.loss,           &o.delay_ms,     &o.period_s,
                                 &o.burst,          &o.current_mps,  &o.nav_drift_mps,
                                 &o.actuator_scale, &o.turn_rate_dps};
  static_assert(std::size(ranges) == std::size(sweep::kAllAxes));
  std::size_t k = 0;
  for (const sweep::Axis axis : sweep::kAllAxes) {
    const std::string& text = *ranges[k++];
    if (text.empty()) continue;
    const std::string opt(sweep::AxisOption(axis));
    spec.axes.push_back({axis, sweep::Expand(sweep::ParseRange(text, opt), opt)});
  }
  spec.grid = o.grid;
  spec.burst_loss = o.burst_loss;
  spec.seeds = o.seeds;
  spec.policies = sweep::ParsePolicies(o.policy);
  if (o.duration_given) spec.duration_s = o.duration_s;
  spec.allow_many_runs = o.grid_limit_free;
  spec.link_profile = o.link_profile;
  return spec;
}

}  // namespace

void AddClusterOptions(CLI::App& command, RunnerOptions& r) {
  command.add_option("--cluster", r.cluster,
                     "Run on the Dask cluster of this scheduler, tcp://HOST:PORT "
                     "(docs/cluster/README.md)");
  command.add_option("--worker-auvsim", r.worker_auvsim,
                     "With --cluster: the auvsim the workers run (default: auvsim on their PATH)");
  command.add_option("--cluster-timeout", r.cluster_timeout_s,
                     "With --cluster: seconds to wait for the scheduler (default 10)");
}

RunnerOptions Runner(const SweepOptions& o, const std::string& label) {
  RunnerOptions r = o.runner;
  r.jobs = o.jobs;
  r.quiet = o.quiet;
  r.label = label;
  return r;
}

std::string RunnerText(const SweepOptions& o) {
  return o.runner.cluster.empty() ? "on " + std::to_string(o.jobs) + " jobs"
                                  : "on the cluster " + o.runner.cluster;
}

int OpenRunStore(const std::string& command, const SweepOptions& o, const std::string& dir,
                 const tasks::TaskSet& set, std::unique_ptr<RunStore>& store) {
  if (o.resume && o.out.empty()) {
    std::cerr << command
              << ": --resume needs --out DIR, the directory of the sweep to go on with\n";
    return kExitBadInput;
  }
  if (o.jobs < 1) {
    std::cerr << command << ": --jobs: must be >= 1\n";
    return kExitBadInput;
  }
  try {
    if (!o.runner.cluster.empty()) CheckSchedulerAddress(o.runner.cluster);
    store = std::make_unique<RunStore>(dir, set, VersionString(), o.resume);
    if (o.export_tasks) {
      const fs::path file = fs::path(dir) / "tasks.jsonl";
      WriteTaskFile(file, set, VersionString(), store->Pending());
      std::printf("%zu tasks in %s, %zu runs done in %s\n", store->Pending().size(), file.c_str(),
                  store->done(), store->path().c_str());
      return kExitOk;
    }
  } catch (const std::runtime_error& e) {  // ClusterError (the address), StoreError
    std::cerr << command << ": " << e.what() << '\n';
    return kExitBadInput;
  }
  if (o.resume) {  // also with -q: what this run will not redo
    std::fprintf(stderr, "%s: %zu of %zu runs already done (%s)\n", command.c_str(),
                 store->resumed(), store->size(), store->path().c_str());
  }
  return -1;
}

int ReportRunError(const std::string& command, const std::exception& e, const RunStore& store) {
  const auto* cluster = dynamic_cast<const ClusterError*>(&e);
  std::cerr << command << (cluster != nullptr ? ": cluster: " : ": ") << e.what() << "\n"
            << command << ": " << store.done() << " of " << store.size()
            << " runs are done and kept in " << store.path().string()
            << "; run the same command with --resume to finish the others\n";
  return cluster != nullptr && cluster->bad_input() ? kExitBadInput : kExitRunFailed;
}

void AddSweepCommand(CLI::App& app, SweepOptions& o) {
  CLI::App* s = app.add_subcommand(
      "sweep",
      "Run a scenario (in process, sampled communication) over channel parameters and report "
      "where the formation stops converging, for the hold and predict leader-input policies");
  s->add_option("scenario", o.scenario, "Scenario file (YAML)")->required();
  s->add_option("--loss", o.loss, "Bernoulli loss probability, A:B:STEP in [0, 1)");
  s->add_option("--delay-ms", o.delay_ms, "Fixed packet delay (ms), A:B:STEP");
  s->add_option("--period-s", o.period_s, "Leader update period (s), A:B:STEP, > 0");
  s->add_option("--burst", o.burst,
                "Mean burst length (packets, >= 1) of a Gilbert-Elliott channel, A:B:STEP");
  s->add_option("--current-mps", o.current_mps,
                "Constant current towards east (m/s, >= 0), A:B:STEP (plant only)");
  s->add_option("--nav-drift-mps", o.nav_drift_mps,
                "Dead-reckoning velocity bias sd per vehicle (m/s, >= 0), A:B:STEP");
  s->add_option("--actuator-scale", o.actuator_scale,
                "Propeller and fins on, thrust limits and fin lift times this factor, A:B:STEP");
  s->add_option("--turn-rate-dps", o.turn_rate_dps,
                "Mission turn rate (deg/s; circle, helix, lawnmower, polyline), A:B:STEP");
  s->add_option("--link-profile", o.link_profile,
                "Baseline channel: a profile name or file (default: ideal)");
  s->add_option("--burst-loss", o.burst_loss,
                "Stationary loss of the --burst channel (default 0.3)");
  s->add_option("--seeds", o.seeds, "Runs per point, scenario seeds seed, seed+1, ... (default 1)");
  s->add_option("--policy", o.policy,
                "Leader-input policies, comma separated (default "
                "hold,predict)");
  s->add_option("--duration", o.duration_s, "Simulated time per run (s; default the scenario's)")
      ->each([&o](const std::string&) { o.duration_given = true; });
  s->add_flag("--grid", o.grid,
              "Full Cartesian product of the given axes (default: one axis at "
              "a time from the baseline)");
  s->add_flag("--grid-limit-free", o.grid_limit_free,
              "Allow more than 10000 runs (the default cap)");
  s->add_option("--medium", o.medium,
                "Shared-medium profiles P1,P2,... (docs/medium): sweep them instead of the axes");
  s->add_option("--vehicles", o.vehicles, "With --medium: vehicles sharing the channel, N1,N2,...");
  s->add_option("--slot-s", o.slot_s,
                "With --medium: TDMA / slotted-ALOHA slot lengths (s), S1,...");
  s->add_option("--jobs", o.jobs, "Worker threads (default 2)");
  AddClusterOptions(*s, o.runner);
  s->add_option("--out", o.out, "Output directory (default runs/<timestamp>-sweep-<scenario>)");
  s->add_flag("--resume", o.resume,
              "Go on with the interrupted sweep in --out: its finished runs (runs.jsonl) are kept");
  s->add_flag("--export-tasks", o.export_tasks,
              "Write the runs as tasks to --out (tasks.jsonl, for deploy/slurm/sweep_array.sh) "
              "and run none");
  s->add_flag("--plot", o.plot, "Also write plots/sweep_<axis>.png (Python 3 + matplotlib)");
  s->add_flag("-q,--quiet", o.quiet, "No progress line");
}

namespace {

/// sweep.csv, sweep.json and the base scenario.yaml into `dir`. Throws on failure.
void WriteSweepDirectory(const std::string& dir, const sweep::Baseline& base,
                         const sweep::SweepSpec& spec, const std::vector<sweep::SweepPoint>& points,
                         const std::vector<sweep::RunResult>& results, double wall) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create " + dir + ": " + ec.message());
  WriteFile(fs::path(dir) / "sweep.csv", sweep::ToCsv(spec, points, results));
  WriteFile(fs::path(dir) / "sweep.json", sweep::ToJson(base, spec, points, results, wall));
  std::string yaml =
      "# The base scenario of `auvsim sweep`: sampled communication at the baseline rate, the "
      "baseline channel.\n# Each run changes the channel (loss, delay, burst), the rate, the "
      "effects (current, navigation,\n# actuators, turn rate), every follower's leader_input "
      "and the seed; see sweep.json.\n";
  WriteFile(fs::path(dir) / "scenario.yaml", yaml + DumpScenario(base.scenario));
}

/// The baseline, the convergence rule and each axis's frontier per policy, on stdout.
void PrintSweepSummary(const SweepOptions& o, const std::string& dir, const sweep::Baseline& base,
                       const sweep::SweepSpec& spec, const std::vector<sweep::SweepPoint>& points,
                       const std::vector<sweep::RunResult>& results, double wall) {
  std::printf("sweep directory: %s\n", dir.c_str());
  std::printf("%zu runs of %.0f s in %.1f s wall %s\n", results.size(), base.scenario.duration_s,
              wall, RunnerText(o).c_str());
  std::printf("baseline: %s channel, leader update period %.6g s (%.6g Hz)%s\n",
              spec.link_profile.empty() ? "ideal" : spec.link_profile.c_str(), base.period_s,
              base.scenario.communication.rate_hz,
              base.was_continuous ? "; the scenario is continuous: sampled at 10 Hz here" : "");
  if (!base.ignored_link_profile.empty()) {
    std::printf("note: the scenario's link_profile '%s' is not used (the baseline is ideal)\n",
                base.ignored_link_profile.c_str());
  }
  std::printf("converged: %s\n", HoldCriterionText(base.scenario.metrics).c_str());
  std::printf("frontier: smallest swept value at which some seed fails to converge%s\n",
              spec.grid ? " (grid: slice at the other axes' first value)" : "");
  std::printf("  %-14s", "axis");
  for (const LeaderInputPolicy p : spec.policies) {
    std::printf(" %12s", std::string(sweep::PolicyName(p)).c_str());
  }
  std::printf("\n");
  const std::vector<sweep::Curve> curves = sweep::MakeCurves(spec, points, results);
  for (const sweep::AxisValues& a : spec.axes) {
    std::printf("  %-14s", std::string(sweep::AxisName(a.axis)).c_str());
    for (const sweep::Curve& c : curves) {
      if (c.axis == a.axis) std::printf(" %12s", sweep::FormatValue(c.frontier).c_str());
    }
    std::printf("\n");
  }
  std::fflush(stdout);  // before the plotting child writes to the same stream
}

}  // namespace

int RunSweepCommand(const SweepOptions& o) {
  if (!o.medium.empty()) return RunMediumSweepCommand(o);
  Scenario loaded;
  try {
    loaded = LoadScenario(o.scenario);
  } catch (const ConfigError& e) {
    std::cerr << e.what() << '\n';
    return kExitBadInput;
  }
  sweep::SweepSpec spec;
  sweep::Baseline base;
  std::vector<sweep::SweepPoint> points;
  try {
    spec = MakeSpec(o);
    base = sweep::MakeBaseline(loaded, spec);
    points = sweep::BuildPoints(spec, base.period_s);
  } catch (const sweep::SweepError& e) {
    std::cerr << "auvsim sweep: " << e.what() << '\n';
    return kExitBadInput;
  }
  const std::vector<sweep::Job> jobs =
      sweep::MakeJobs(points.size(), spec.policies.size(), spec.seeds);
  std::string dir = o.out;
  if (dir.empty()) {
    Scenario named = base.scenario;
    named.name = "sweep-" + named.name;
    dir = DefaultRunDirectory(named);
  }
  const tasks::TaskSet set = tasks::SweepTasks(base, spec, points, jobs);
  std::vector<sweep::RunResult> results(jobs.size());
  double wall = 0.0;
  {
    std::unique_ptr<RunStore> store;
    const int rc = OpenRunStore("auvsim sweep", o, dir, set, store);
    if (rc >= 0) return rc;
    if (!o.quiet) {
      std::fprintf(stderr,
                   "sweep %s: %zu runs (%zu points x %zu policies x %d seeds), %.0f s "
                   "each, %s\n",
                   base.scenario.name.c_str(), jobs.size(), points.size(), spec.policies.size(),
                   spec.seeds, base.scenario.duration_s, RunnerText(o).c_str());
    }
    try {
      wall = RunPending(set, *store, Runner(o, "sweep"), [&](std::size_t i) {
        return tasks::SweepRecord(sweep::RunOne(base, spec, points, jobs[i]));
      });
      for (std::size_t i = 0; i < jobs.size(); ++i) {
        results[i] = tasks::SweepResult(store->Record(i));
      }
    } catch (const std::exception& e) {  // ClusterError, StoreError, TaskError (a record)
      return ReportRunError("auvsim sweep", e, *store);
    }
  }
  try {
    WriteSweepDirectory(dir, base, spec, points, results, wall);
  } catch (const std::exception& e) {
    std::cerr << "auvsim sweep: " << e.what() << '\n';
    return kExitRunFailed;
  }
  PrintSweepSummary(o, dir, base, spec, points, results, wall);
  if (o.plot) MakeSweepPlots(dir, o.quiet);
  for (const sweep::RunResult& r : results) {
    if (!r.error.empty()) {
      std::cerr << "auvsim sweep: a run failed to start (seed " << r.seed << "): " << r.error
                << '\n';
      return kExitRunFailed;
    }
  }
  return kExitOk;
}

}  // namespace auvsim::cli
