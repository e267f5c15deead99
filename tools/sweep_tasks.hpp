// The runs of a sweep as self-contained texts (tasks) and their results as records, for the
// three in-process searches: `auvsim sweep` (common/experiments/sweep.hpp), the shared-medium sweep
// (common/experiments/medium_sweep.hpp) and the design search
// (common/experiments/design_search.hpp).
//
// A sweep is a task set: its kind, a common part (the resolved scenario as DumpScenario writes
// it, the profiles as LinkProfileToYaml writes them, the sweep's own settings) and one small
// run part per run (the point, the policy, the seed offset, ...). A task is kind + common +
// run: everything one run needs, no file to read, so it runs anywhere (`auvsim task`, a Dask
// worker, a Slurm array job). Its record is the run's result in JSON, every double exact
// (shortest round-trip form; non-finite values as "nan", "-nan", "inf", "-inf").
//
// The local pool runs the same runs on the in-memory baseline; parsing the common part gives
// back that baseline exactly (ParseScenario(DumpScenario(s)) == s, the same for profiles), so
// a record is the same wherever its task ran (sweep_tasks_test).
#pragma once

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "common/channel/link_profile.hpp"
#include "common/experiments/design_search.hpp"
#include "common/experiments/medium_sweep.hpp"
#include "common/experiments/sweep.hpp"
#include "common/model/scenario.hpp"

namespace auvsim::cli::tasks {

using nlohmann::json;

/// A task or record that cannot be read: names the key.
class TaskError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class Kind { kSweep, kMedium, kDesign };
std::string_view KindName(Kind kind);   // "sweep", "medium", "design"
Kind ParseKind(std::string_view name);  // throws TaskError

/// A double that reads back bit for bit (Num / NumFrom).
json Num(double v);
double NumFrom(const json& j, const char* key);

/// A sweep's runs: what tools/run_store.hpp keeps and what the cluster client sends.
struct TaskSet {
  Kind kind = Kind::kSweep;
  json common;
  std::vector<json> runs;
};

/// The task text of run `i`: {"kind", "common", "run"}.
std::string TaskText(const TaskSet& set, std::size_t i);

// --- auvsim sweep ---------------------------------------------------------------------------
TaskSet SweepTasks(const sweep::Baseline& base, const sweep::SweepSpec& spec,
                   const std::vector<sweep::SweepPoint>& points,
                   const std::vector<sweep::Job>& jobs);
json SweepRecord(const sweep::RunResult& r);
sweep::RunResult SweepResult(const json& record);

// --- auvsim sweep --medium ------------------------------------------------------------------
/// `profile_refs` and `profiles` are parallel (the spec's references and their profiles).
TaskSet MediumTasks(const Scenario& base, const medium_sweep::Spec& spec,
                    const std::vector<channel::LinkProfile>& profiles,
                    const std::vector<medium_sweep::Case>& cases);
/// One case as the local pool runs it: RunCase, an exception's message in `error`.
json MediumRecord(const Scenario& base, const medium_sweep::Case& c, double duration_s);
/// The result of case `c` from its record; `error` gets the run's error ("" if none).
medium_sweep::Result MediumResult(const json& record, const medium_sweep::Case& c,
                                  std::string* error);

// --- auvsim design --------------------------------------------------------------------------
/// One (modem, design, N) over its seeds, stopping at the first seed that fails; cpu_s is this
/// thread's CPU time.
design::Point RunDesignPoint(const Scenario& base, const std::string& modem_name,
                             const channel::LinkProfile& modem, const design::Design& d, int n,
                             int seeds);
/// The common part of a design search; runs are made per round (DesignRun).
json DesignCommon(const Scenario& base, int seeds, const std::vector<std::string>& modem_names,
                  const std::vector<channel::LinkProfile>& modems);
json DesignRun(const std::string& modem_name, const design::Design& d, int n);
/// The record of a point is its points.csv line (design::PointCsv), what the search keeps.
json DesignRecord(const design::Point& p);
design::Point DesignResult(const json& record);

/// Runs one task (kind, common, run) and returns its record. Throws TaskError for a task that
/// cannot be read; the run's own failures are in the record.
json RunTask(const json& task);

}  // namespace auvsim::cli::tasks
