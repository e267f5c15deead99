// The robustness sweep (`auvsim sweep`), its pure part: parameter ranges, the grid of points,
// one run of the in-process engine per (point, policy, seed), and the aggregation into curves
// and frontiers. No threads and no clocks here (the wall of architecture_test): the worker pool,
// the cluster and the progress line live in tools/ (task_runner.hpp), which call RunOne on each
// job, here or in `auvsim task` on a worker.
//
// Axes (every point starts from the baseline: ideal channel, sampled at the scenario's rate,
// or at 10 Hz when the scenario is continuous):
//   loss      Bernoulli loss probability, [0, 1)
//   delay_ms  fixed latency of every packet (channel latency_s), >= 0
//   period_s  leader update period, communication.rate_hz = 1 / period_s, > 0
//   burst     mean burst length L (packets, >= 1) of a Gilbert-Elliott channel: r = 1/L,
//             loss_bad = 1, loss_good = 0, and p such that the stationary loss p / (p + r)
//             equals the sweep's burst_loss
// and beyond the paper's idealisations (sweep_effects.cpp; each replaces the scenario's own
// setting of that effect, the others stay as the scenario has them):
//   current_mps     a constant current of this speed towards east (NED +y), >= 0
//   nav_drift_mps   dead-reckoning navigation with this per-vehicle bias sd, >= 0
//   actuator_scale  the REMUS 100 propeller and fins (model propeller_fins) with the thrust
//                   and torque limits and the fin lift (fin area) scaled by this factor, > 0
//   turn_rate_dps   the mission's turn rate: circle / helix radius, lawnmower half-spacing,
//                   polyline corner radius = speed / rate, > 0
// With a link_profile in the spec, the baseline channel is that profile (the channel axes
// then change its loss, latency or burst model) instead of the ideal one.
//
// The sweep's convergence criterion is the one of every run (metrics.hpp FormationHolds): a
// run converged when the engine did not diverge, every metric is finite, and the worst pair
// error max over the metrics window is below the scenario's metrics.hold_limit_m (2 m unless
// the scenario says otherwise).
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "common/channel/link_profile.hpp"
#include "common/model/scenario.hpp"

namespace auvsim::sweep {

inline constexpr double kContinuousBaselineRateHz = 10.0;
inline constexpr double kDefaultBurstLoss = 0.3;
inline constexpr std::size_t kMaxRuns = 10000;            // more needs allow_many_runs
inline constexpr std::size_t kMaxValuesPerAxis = 100000;  // a range beyond this is a typo

/// A bad sweep request; `option` names the command-line option (e.g. "--loss").
class SweepError : public std::invalid_argument {
 public:
  SweepError(std::string option, const std::string& message)
      : std::invalid_argument(option + ": " + message), option_(std::move(option)) {}
  [[nodiscard]] const std::string& option() const { return option_; }

 private:
  std::string option_;
};

/// A closed range start, start + step, ..., <= stop.
struct Range {
  double start = 0.0;
  double stop = 0.0;
  double step = 1.0;
};

/// Parses "A:B:STEP" (STEP > 0, B >= A) or a single number "A". Throws SweepError naming
/// `option` for anything else (non-numbers, non-finite numbers, STEP <= 0, B < A).
Range ParseRange(std::string_view text, const std::string& option);

/// The values of a range: start + k step for k = 0, 1, ... while <= stop (plus a tolerance of
/// 1e-9 step), each rounded to 12 significant digits so that 0:0.9:0.1 gives 0.3, not
/// 0.30000000000000004. Throws SweepError when there would be more than kMaxValuesPerAxis.
std::vector<double> Expand(const Range& range, const std::string& option = "range");

enum class Axis {
  kLoss,
  kDelayMs,
  kPeriodS,
  kBurst,
  kCurrentMps,
  kNavDriftMps,
  kActuatorScale,
  kTurnRateDps
};
inline constexpr Axis kAllAxes[] = {Axis::kLoss,          Axis::kDelayMs,    Axis::kPeriodS,
                                    Axis::kBurst,         Axis::kCurrentMps, Axis::kNavDriftMps,
                                    Axis::kActuatorScale, Axis::kTurnRateDps};

std::string_view AxisName(Axis axis);    // "loss", "delay_ms", ..., "turn_rate_dps"
std::string_view AxisOption(Axis axis);  // "--loss", "--delay-ms", ..., "--turn-rate-dps"
std::string_view AxisUnit(Axis axis);    // "probability", "ms", ...
std::string_view AxisLabel(Axis axis);   // for plots: "Bernoulli loss probability", ...

/// Parses "hold,predict" (any order, duplicates ignored). Throws SweepError("--policy").
std::vector<LeaderInputPolicy> ParsePolicies(std::string_view text);
std::string_view PolicyName(LeaderInputPolicy policy);  // LeaderInputPolicyName

/// The channel and rate of one point.
struct PointParams {
  double loss = 0.0;            // Bernoulli loss probability
  double delay_ms = 0.0;        // fixed latency
  double period_s = 0.1;        // leader update period
  std::optional<double> burst;  // Gilbert-Elliott mean burst length; empty: no burst channel
  // The effect axes; empty: as the scenario has it.
  std::optional<double> current_mps, nav_drift_mps, actuator_scale, turn_rate_dps;
};

struct SweepPoint {
  std::string axis;    // the swept axis ("loss", ...), or "grid" for a --grid point
  double value = 0.0;  // the value of that axis (grid: 0, see params)
  PointParams params;
};

struct AxisValues {
  Axis axis = Axis::kLoss;
  std::vector<double> values;
};

struct SweepSpec {
  std::vector<AxisValues> axes;  // the given axes, in kAllAxes order
  bool grid = false;             // Cartesian product instead of one axis at a time
  double burst_loss = kDefaultBurstLoss;
  int seeds = 1;
  std::vector<LeaderInputPolicy> policies = {LeaderInputPolicy::kHold, LeaderInputPolicy::kPredict};
  std::optional<double> duration_s;  // overrides the scenario's
  bool allow_many_runs = false;      // lifts kMaxRuns
  std::string link_profile;          // the baseline channel (a profile name or path); empty: ideal
};

/// The base scenario every run starts from: sampled mode forced (at the scenario's rate, or
/// kContinuousBaselineRateHz if it was continuous), the ideal channel, the duration override.
struct Baseline {
  Scenario scenario;
  double period_s = 0.1;
  bool was_continuous = false;
  std::string ignored_link_profile;  // the scenario's non-ideal link_profile, if any
  channel::LinkProfile profile = channel::IdealProfile();  // the baseline channel
};

/// Checks the spec (values of each axis in range, seeds >= 1, duration beyond the metrics
/// transient, the run count cap, ...) and makes the baseline. Throws SweepError.
Baseline MakeBaseline(const Scenario& loaded, const SweepSpec& spec);

/// The points: one curve per axis (each axis swept from the baseline, the others at the
/// baseline), or with spec.grid the Cartesian product of the given axes (axis "grid").
/// Throws SweepError when grid combines loss and burst (both set the random-loss model).
std::vector<SweepPoint> BuildPoints(const SweepSpec& spec, double baseline_period_s);

/// The channel of a point: `base` (the ideal profile by default) with the point's loss,
/// latency and burst model where the point sets them.
channel::LinkProfile MakeProfile(const PointParams& params, double burst_loss,
                                 const channel::LinkProfile& base = channel::IdealProfile());

/// Checks one value of an effect axis against the scenario (sweep_effects.cpp). Throws
/// SweepError naming the axis's option.
void CheckEffectValue(Axis axis, double value, const Scenario& scenario);

/// Applies the point's effect axes to a run's scenario (sweep_effects.cpp).
void ApplyEffects(const PointParams& params, Scenario& scenario);

/// One run of the sweep.
struct Job {
  std::size_t point = 0;   // index into the points
  std::size_t policy = 0;  // index into spec.policies
  int seed_offset = 0;     // the scenario seed is base seed + seed_offset
};

/// Jobs in output order: point-major, then policy, then seed.
std::vector<Job> MakeJobs(std::size_t points, std::size_t policies, int seeds);

struct RunResult {
  std::uint64_t seed = 0;
  double worst_pair_rms = 0.0;
  double worst_pair_p95 = 0.0;          // p95 of the worst (highest RMS) pair
  double worst_pair_max = 0.0;          // highest max over the followers
  std::optional<double> settle_time_s;  // of the worst pair
  bool diverged = false;
  bool converged = false;
  std::string error;  // the run could not be set up (an exception); counts as diverged
};

/// The scenario of one run (a copy of the baseline with the point's rate, the policy for
/// every follower and the seed).
Scenario MakeRunScenario(const Baseline& base, const SweepPoint& point, LeaderInputPolicy policy,
                         int seed_offset);

/// Runs one job on its own engine. Deterministic; safe to call from several threads at once.
RunResult RunOne(const Baseline& base, const SweepSpec& spec, const std::vector<SweepPoint>& points,
                 const Job& job);

/// Statistics over the seeds of one point and policy. Diverged runs are left out of the
/// RMS / p95 / max statistics (their window is cut short); null (empty) when every seed failed.
struct SeedStats {
  std::optional<double> mean_rms, worst_rms, min_rms;
  std::optional<double> mean_p95, worst_p95, min_p95;
  std::optional<double> mean_max, worst_max, min_max;
  int converged = 0;
  int diverged = 0;
  int runs = 0;
};

SeedStats Aggregate(const std::vector<RunResult>& seeds);

/// The smallest value at which some seed of (axis, policy) fails to converge; empty if none.
/// `values` and `stats` are parallel.
std::optional<double> Frontier(const std::vector<double>& values,
                               const std::vector<SeedStats>& stats);

/// A curve: one axis, one policy; for grid sweeps the slice where the other axes sit at their
/// first value.
struct Curve {
  Axis axis = Axis::kLoss;
  LeaderInputPolicy policy = LeaderInputPolicy::kHold;
  std::vector<double> values;
  std::vector<SeedStats> stats;
  std::optional<double> frontier;
};

/// results[job index], jobs from MakeJobs.
std::vector<Curve> MakeCurves(const SweepSpec& spec, const std::vector<SweepPoint>& points,
                              const std::vector<RunResult>& results);

/// sweep.csv: one row per run: axis, value, policy, seed, worst_pair_rms_m, worst_pair_p95_m,
/// worst_pair_max_m, settle_time_s (empty: never settled), diverged, converged, then the
/// point's full parameters loss, delay_ms, period_s, burst (empty: no burst channel), and
/// current_mps, nav_drift_mps, actuator_scale, turn_rate_dps (empty: the scenario's own).
std::string ToCsv(const SweepSpec& spec, const std::vector<SweepPoint>& points,
                  const std::vector<RunResult>& results);

/// sweep.json: the baseline, the criterion, per axis and policy the values, mean / worst / min
/// curves, converged and diverged counts and the frontier; for grid sweeps also every point.
std::string ToJson(const Baseline& base, const SweepSpec& spec,
                   const std::vector<SweepPoint>& points, const std::vector<RunResult>& results,
                   double wall_time_s);

/// A number for tables and messages: "%.6g", or "none".
std::string FormatValue(std::optional<double> v);

}  // namespace auvsim::sweep
