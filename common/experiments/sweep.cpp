#include "common/experiments/sweep.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/channel/channel_link.hpp"
#include "common/engine/engine.hpp"
#include "common/experiments/metrics.hpp"

namespace auvsim::sweep {

namespace {

using nlohmann::json;

std::string Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return std::string(s);
}

double ParseNumber(std::string_view text, const std::string& option, std::string_view what,
                   std::string_view whole) {
  const std::string t = Trim(text);
  double v = 0.0;
  const char* first = t.data();
  const char* last = t.data() + t.size();
  const auto [ptr, ec] = std::from_chars(first, last, v);
  if (t.empty() || ec != std::errc() || ptr != last || !std::isfinite(v)) {
    throw SweepError(option, "'" + std::string(whole) + "' is not a range A:B:STEP: " +
                                 std::string(what) + " '" + t + "' is not a finite number");
  }
  return v;
}

// 12 significant digits: 0.1 * 3 -> 0.3.
double Snap(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.12g", v);
  return std::strtod(buf, nullptr);
}

json Opt(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

bool Finite(double v) { return std::isfinite(v); }

}  // namespace

Range ParseRange(std::string_view text, const std::string& option) {
  std::vector<std::string_view> parts;
  std::size_t begin = 0;
  for (std::size_t i = 0; i <= text.size(); ++i) {
    if (i == text.size() || text[i] == ':') {
      parts.push_back(text.substr(begin, i - begin));
      begin = i + 1;
    }
  }
  Range r;
  if (parts.size() == 1) {
    r.start = r.stop = ParseNumber(parts[0], option, "the value", text);
    r.step = 1.0;
    return r;
  }
  if (parts.size() != 3) {
    throw SweepError(option, "'" + std::string(text) +
                                 "' is not a range: expected A:B:STEP (start, stop, step) or a "
                                 "single value");
  }
  r.start = ParseNumber(parts[0], option, "start A", text);
  r.stop = ParseNumber(parts[1], option, "stop B", text);
  r.step = ParseNumber(parts[2], option, "STEP", text);
  if (r.step <= 0.0) {
    throw SweepError(option, "'" + std::string(text) + "': STEP must be > 0");
  }
  if (r.stop < r.start) {
    throw SweepError(option, "'" + std::string(text) + "': stop B must be >= start A");
  }
  return r;
}

std::vector<double> Expand(const Range& range, const std::string& option) {
  const double count = std::floor((range.stop - range.start) / range.step + 1e-9) + 1.0;
  if (!(count <= static_cast<double>(kMaxValuesPerAxis))) {
    throw SweepError(option, "the range has " + FormatValue(count) + " values; at most " +
                                 std::to_string(kMaxValuesPerAxis) + " per axis");
  }
  std::vector<double> values;
  const auto n = static_cast<std::size_t>(count);
  values.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    values.push_back(Snap(range.start + static_cast<double>(k) * range.step));
  }
  return values;
}

namespace {
struct AxisInfo {
  Axis axis;
  std::string_view name, option, unit, label;
};
constexpr AxisInfo kAxisInfo[] = {
    {Axis::kLoss, "loss", "--loss", "probability", "Bernoulli loss probability"},
    {Axis::kDelayMs, "delay_ms", "--delay-ms", "ms", "fixed delay (ms)"},
    {Axis::kPeriodS, "period_s", "--period-s", "s", "leader update period (s)"},
    {Axis::kBurst, "burst", "--burst", "packets", "mean burst length (packets, Gilbert-Elliott)"},
    {Axis::kCurrentMps, "current_mps", "--current-mps", "m/s",
     "constant current towards east (m/s)"},
    {Axis::kNavDriftMps, "nav_drift_mps", "--nav-drift-mps", "m/s",
     "dead-reckoning velocity bias sd per vehicle (m/s)"},
    {Axis::kActuatorScale, "actuator_scale", "--actuator-scale", "factor",
     "thrust limits and fin lift, x REMUS 100"},
    {Axis::kTurnRateDps, "turn_rate_dps", "--turn-rate-dps", "deg/s", "mission turn rate (deg/s)"},
};
const AxisInfo& Info(Axis axis) {
  for (const AxisInfo& a : kAxisInfo) {
    if (a.axis == axis) return a;
  }
  return kAxisInfo[0];
}
}  // namespace

std::string_view AxisName(Axis axis) { return Info(axis).name; }
std::string_view AxisOption(Axis axis) { return Info(axis).option; }
std::string_view AxisUnit(Axis axis) { return Info(axis).unit; }
std::string_view AxisLabel(Axis axis) { return Info(axis).label; }

std::string_view PolicyName(LeaderInputPolicy policy) { return LeaderInputPolicyName(policy); }

std::vector<LeaderInputPolicy> ParsePolicies(std::string_view text) {
  std::vector<LeaderInputPolicy> out;
  std::size_t begin = 0;
  for (std::size_t i = 0; i <= text.size(); ++i) {
    if (i != text.size() && text[i] != ',') continue;
    const std::string name = Trim(text.substr(begin, i - begin));
    begin = i + 1;
    const std::optional<LeaderInputPolicy> parsed = ParseLeaderInputPolicy(name);
    if (!parsed) {
      throw SweepError("--policy", "unknown policy '" + name +
                                       "'; expected a comma-separated list of " +
                                       LeaderInputPolicyList());
    }
    const LeaderInputPolicy p = *parsed;
    if (std::find(out.begin(), out.end(), p) == out.end()) out.push_back(p);
  }
  return out;
}

namespace {

/// Every swept value is in its axis's range (the effect axes by CheckEffectValue). Throws
/// SweepError naming the option.
void CheckAxisValues(const Scenario& loaded, const SweepSpec& spec) {
  for (const AxisValues& a : spec.axes) {
    const std::string opt(AxisOption(a.axis));
    if (a.values.empty()) throw SweepError(opt, "no values");
    for (const double v : a.values) {
      const std::string sv = FormatValue(v);
      switch (a.axis) {
        case Axis::kLoss:
          if (v < 0.0 || v >= 1.0) {
            throw SweepError(opt, "loss probability " + sv + " is outside [0, 1)");
          }
          break;
        case Axis::kDelayMs:
          if (v < 0.0) throw SweepError(opt, "delay " + sv + " ms is negative");
          break;
        case Axis::kPeriodS:
          if (v <= 0.0) throw SweepError(opt, "update period " + sv + " s must be > 0");
          break;
        case Axis::kBurst:
          if (v < 1.0) {
            throw SweepError(opt, "mean burst length " + sv + " packets must be >= 1");
          }
          // p = r pi / (1 - pi) must be a probability: L >= pi / (1 - pi).
          if (spec.burst_loss / (1.0 - spec.burst_loss) / v > 1.0) {
            throw SweepError(opt, "mean burst length " + sv + " is too short for --burst-loss " +
                                      FormatValue(spec.burst_loss) +
                                      " (needs L >= loss / (1 - loss))");
          }
          break;
        default:
          CheckEffectValue(a.axis, v, loaded);
          break;
      }
    }
  }
}

/// The number of runs is within kMaxRuns, unless allowed. Throws SweepError.
void CheckRunCount(const SweepSpec& spec) {
  std::size_t points = 1;
  for (const AxisValues& a : spec.axes) {
    points = spec.grid ? points * a.values.size() : points + a.values.size();
  }
  if (!spec.grid) points -= 1;
  const std::size_t runs = points * spec.policies.size() * static_cast<std::size_t>(spec.seeds);
  if (runs > kMaxRuns && !spec.allow_many_runs) {
    throw SweepError(spec.grid ? "--grid" : "--grid-limit-free",
                     std::to_string(runs) + " runs (" + std::to_string(points) + " points x " +
                         std::to_string(spec.policies.size()) + " policies x " +
                         std::to_string(spec.seeds) + " seeds) exceed the cap of " +
                         std::to_string(kMaxRuns) +
                         "; use coarser steps, or pass --grid-limit-free to run them anyway");
  }
}

}  // namespace

Baseline MakeBaseline(const Scenario& loaded, const SweepSpec& spec) {
  if (spec.axes.empty()) {
    throw SweepError("--loss/--delay-ms/--period-s/--burst",
                     "nothing to sweep: give at least one axis");
  }
  if (!(spec.burst_loss >= 0.0 && spec.burst_loss < 1.0)) {
    throw SweepError("--burst-loss",
                     "stationary loss " + FormatValue(spec.burst_loss) + " is outside [0, 1)");
  }
  CheckAxisValues(loaded, spec);
  if (spec.seeds < 1) throw SweepError("--seeds", "must be >= 1");
  if (spec.policies.empty()) throw SweepError("--policy", "no policy given");

  Baseline b;
  b.scenario = loaded;
  Scenario& sc = b.scenario;
  if (spec.duration_s) {
    if (!(*spec.duration_s > sc.metrics.transient_s)) {
      throw SweepError("--duration", "duration " + FormatValue(*spec.duration_s) +
                                         " s must exceed the metrics transient (" +
                                         FormatValue(sc.metrics.transient_s) + " s)");
    }
    sc.duration_s = *spec.duration_s;
  }
  b.was_continuous = sc.communication.mode == CommunicationSpec::Mode::kContinuous;
  if (b.was_continuous) sc.communication.rate_hz = kContinuousBaselineRateHz;
  sc.communication.mode = CommunicationSpec::Mode::kSampled;
  if (sc.communication.link_profile != "ideal") {
    b.ignored_link_profile = sc.communication.link_profile;
  }
  sc.communication.link_profile = "ideal";
  if (!spec.link_profile.empty()) {
    Scenario with_profile = loaded;
    with_profile.communication.link_profile = spec.link_profile;
    try {
      b.profile = LoadScenarioProfile(with_profile);
    } catch (const std::exception& e) {
      throw SweepError("--link-profile", e.what());
    }
    sc.communication.link_profile = spec.link_profile;
    b.ignored_link_profile.clear();
  }
  b.period_s = 1.0 / sc.communication.rate_hz;

  CheckRunCount(spec);
  return b;
}

namespace {
void SetAxis(PointParams& p, Axis axis, double v) {
  switch (axis) {
    case Axis::kLoss:
      p.loss = v;
      break;
    case Axis::kDelayMs:
      p.delay_ms = v;
      break;
    case Axis::kPeriodS:
      p.period_s = v;
      break;
    case Axis::kBurst:
      p.burst = v;
      break;
    case Axis::kCurrentMps:
      p.current_mps = v;
      break;
    case Axis::kNavDriftMps:
      p.nav_drift_mps = v;
      break;
    case Axis::kActuatorScale:
      p.actuator_scale = v;
      break;
    case Axis::kTurnRateDps:
      p.turn_rate_dps = v;
      break;
  }
}

std::optional<double> AxisValue(const PointParams& p, Axis axis) {
  switch (axis) {
    case Axis::kLoss:
      return p.loss;
    case Axis::kDelayMs:
      return p.delay_ms;
    case Axis::kPeriodS:
      return p.period_s;
    case Axis::kBurst:
      return p.burst;
    case Axis::kCurrentMps:
      return p.current_mps;
    case Axis::kNavDriftMps:
      return p.nav_drift_mps;
    case Axis::kActuatorScale:
      return p.actuator_scale;
    case Axis::kTurnRateDps:
      return p.turn_rate_dps;
  }
  return std::nullopt;
}
}  // namespace

std::vector<SweepPoint> BuildPoints(const SweepSpec& spec, double baseline_period_s) {
  PointParams base;
  base.period_s = baseline_period_s;
  std::vector<SweepPoint> points;
  if (!spec.grid) {
    for (const AxisValues& a : spec.axes) {
      for (const double v : a.values) {
        SweepPoint pt;
        pt.axis = std::string(AxisName(a.axis));
        pt.value = v;
        pt.params = base;
        SetAxis(pt.params, a.axis, v);
        points.push_back(pt);
      }
    }
    return points;
  }
  const auto has = [&spec](Axis x) {
    return std::any_of(spec.axes.begin(), spec.axes.end(),
                       [x](const AxisValues& a) { return a.axis == x; });
  };
  if (has(Axis::kLoss) && has(Axis::kBurst)) {
    throw SweepError("--grid",
                     "--loss and --burst cannot be combined in a grid (both set the "
                     "random-loss model); sweep them one at a time");
  }
  // Odometer over the axes, the last axis varying fastest.
  std::vector<std::size_t> index(spec.axes.size(), 0);
  while (true) {
    SweepPoint pt;
    pt.axis = "grid";
    pt.params = base;
    for (std::size_t k = 0; k < spec.axes.size(); ++k) {
      SetAxis(pt.params, spec.axes[k].axis, spec.axes[k].values[index[k]]);
    }
    points.push_back(pt);
    std::size_t k = spec.axes.size();
    while (k > 0) {
      --k;
      if (++index[k] < spec.axes[k].values.size()) break;
      index[k] = 0;
      if (k == 0) return points;
    }
    if (spec.axes.empty()) return points;
  }
}

channel::LinkProfile MakeProfile(const PointParams& params, double burst_loss,
                                 const channel::LinkProfile& base) {
  channel::LinkProfile p = base;
  p.name = base.name == channel::IdealProfile().name ? "sweep" : base.name + "+sweep";
  if (params.delay_ms != 0.0 || base.latency_s == 0.0) p.latency_s = params.delay_ms * 1e-3;
  if (params.burst) {
    const double r = 1.0 / *params.burst;
    p.loss.model = channel::RandomLossModel::kGilbertElliott;
    p.loss.r_bad_to_good = r;
    p.loss.p_good_to_bad = r * burst_loss / (1.0 - burst_loss);  // p / (p + r) = burst_loss
    p.loss.loss_good = 0.0;
    p.loss.loss_bad = 1.0;
  } else if (params.loss > 0.0) {
    p.loss.model = channel::RandomLossModel::kBernoulli;
    p.loss.probability = params.loss;
  }
  return p;
}

std::vector<Job> MakeJobs(std::size_t points, std::size_t policies, int seeds) {
  std::vector<Job> jobs;
  jobs.reserve(points * policies * static_cast<std::size_t>(std::max(seeds, 0)));
  for (std::size_t i = 0; i < points; ++i) {
    for (std::size_t p = 0; p < policies; ++p) {
      for (int s = 0; s < seeds; ++s) jobs.push_back(Job{i, p, s});
    }
  }
  return jobs;
}

Scenario MakeRunScenario(const Baseline& base, const SweepPoint& point, LeaderInputPolicy policy,
                         int seed_offset) {
  Scenario sc = base.scenario;
  sc.communication.rate_hz = 1.0 / point.params.period_s;
  sc.seed = base.scenario.seed + static_cast<std::uint64_t>(seed_offset);
  for (VehicleSpec& v : sc.vehicles) {
    if (v.leader) v.leader_input = policy;
  }
  ApplyEffects(point.params, sc);
  return sc;
}

RunResult RunOne(const Baseline& base, const SweepSpec& spec, const std::vector<SweepPoint>& points,
                 const Job& job) {
  const SweepPoint& point = points.at(job.point);
  const Scenario sc = MakeRunScenario(base, point, spec.policies.at(job.policy), job.seed_offset);
  RunResult r;
  r.seed = sc.seed;
  try {
    const channel::LinkProfile profile = MakeProfile(point.params, spec.burst_loss, base.profile);
    EngineOptions eo;
    eo.profile = profile;  // ChannelLinks seeded by the run's seed (MakeChannel)
    Engine engine(sc, eo);
    const RunRecord rec = engine.Run();
    const RunMetrics m = ComputeMetrics(sc, rec);
    r.worst_pair_rms = m.worst_pair_rms;
    r.worst_pair_max = m.worst_pair_max;
    for (const VehicleMetrics& v : m.vehicles) {
      if (v.id == m.worst_pair_id && v.leader) {
        r.worst_pair_p95 = v.tracking.p95;
        r.settle_time_s = v.tracking.settle_time_s;
      }
    }
    r.diverged = rec.diverged || engine.diverged() || !Finite(r.worst_pair_rms) ||
                 !Finite(r.worst_pair_p95) || !Finite(r.worst_pair_max);
  } catch (const std::exception& e) {
    r.error = e.what();
    r.diverged = true;
  }
  r.converged = FormationHolds(r.diverged, r.worst_pair_max, sc.metrics);
  return r;
}

SeedStats Aggregate(const std::vector<RunResult>& seeds) {
  SeedStats s;
  s.runs = static_cast<int>(seeds.size());
  double sum_rms = 0.0, sum_p95 = 0.0, sum_max = 0.0;
  int n = 0;
  const auto fold = [](std::optional<double>& worst, std::optional<double>& best, double v) {
    worst = worst ? std::max(*worst, v) : v;
    best = best ? std::min(*best, v) : v;
  };
  for (const RunResult& r : seeds) {
    if (r.converged) ++s.converged;
    if (r.diverged) {
      ++s.diverged;
      continue;
    }
    sum_rms += r.worst_pair_rms;
    sum_p95 += r.worst_pair_p95;
    sum_max += r.worst_pair_max;
    fold(s.worst_rms, s.min_rms, r.worst_pair_rms);
    fold(s.worst_p95, s.min_p95, r.worst_pair_p95);
    fold(s.worst_max, s.min_max, r.worst_pair_max);
    ++n;
  }
  if (n > 0) {
    s.mean_rms = sum_rms / n;
    s.mean_p95 = sum_p95 / n;
    s.mean_max = sum_max / n;
  }
  return s;
}

std::optional<double> Frontier(const std::vector<double>& values,
                               const std::vector<SeedStats>& stats) {
  std::optional<double> f;
  for (std::size_t k = 0; k < values.size() && k < stats.size(); ++k) {
    if (stats[k].converged < stats[k].runs && (!f || values[k] < *f)) f = values[k];
  }
  return f;
}

std::vector<Curve> MakeCurves(const SweepSpec& spec, const std::vector<SweepPoint>& points,
                              const std::vector<RunResult>& results) {
  const std::size_t np = spec.policies.size();
  const auto seeds = static_cast<std::size_t>(spec.seeds);
  const auto seed_results = [&](std::size_t point, std::size_t policy) {
    const std::size_t first = (point * np + policy) * seeds;
    return std::vector<RunResult>(results.begin() + static_cast<std::ptrdiff_t>(first),
                                  results.begin() + static_cast<std::ptrdiff_t>(first + seeds));
  };
  std::vector<Curve> curves;
  for (const AxisValues& a : spec.axes) {
    for (std::size_t p = 0; p < np; ++p) {
      Curve c;
      c.axis = a.axis;
      c.policy = spec.policies[p];
      for (std::size_t i = 0; i < points.size(); ++i) {
        const SweepPoint& pt = points[i];
        bool on_curve = false;
        if (spec.grid) {
          // The slice through the grid where every other axis sits at its first value.
          on_curve = true;
          for (const AxisValues& other : spec.axes) {
            if (other.axis != a.axis && AxisValue(pt.params, other.axis) != other.values.front()) {
              on_curve = false;
            }
          }
        } else {
          on_curve = pt.axis == AxisName(a.axis);
        }
        if (!on_curve) continue;
        c.values.push_back(*AxisValue(pt.params, a.axis));
        c.stats.push_back(Aggregate(seed_results(i, p)));
      }
      c.frontier = Frontier(c.values, c.stats);
      curves.push_back(std::move(c));
    }
  }
  return curves;
}

std::string FormatValue(std::optional<double> v) {
  if (!v) return "none";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", *v);
  return buf;
}

namespace {
std::string CsvNumber(double v) {
  if (!std::isfinite(v)) return std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}
}  // namespace

std::string ToCsv(const SweepSpec& spec, const std::vector<SweepPoint>& points,
                  const std::vector<RunResult>& results) {
  std::ostringstream os;
  os << "axis,value,policy,seed,worst_pair_rms_m,worst_pair_p95_m,worst_pair_max_m,"
        "settle_time_s,diverged,converged,loss,delay_ms,period_s,burst,current_mps,"
        "nav_drift_mps,actuator_scale,turn_rate_dps\n";
  const std::vector<Job> jobs = MakeJobs(points.size(), spec.policies.size(), spec.seeds);
  for (std::size_t j = 0; j < jobs.size() && j < results.size(); ++j) {
    const SweepPoint& pt = points[jobs[j].point];
    const RunResult& r = results[j];
    os << pt.axis << ',' << (pt.axis == "grid" ? std::string() : CsvNumber(pt.value)) << ','
       << PolicyName(spec.policies[jobs[j].policy]) << ',' << r.seed << ','
       << CsvNumber(r.worst_pair_rms) << ',' << CsvNumber(r.worst_pair_p95) << ','
       << CsvNumber(r.worst_pair_max) << ','
       << (r.settle_time_s ? CsvNumber(*r.settle_time_s) : std::string()) << ','
       << (r.diverged ? 1 : 0) << ',' << (r.converged ? 1 : 0) << ',' << CsvNumber(pt.params.loss)
       << ',' << CsvNumber(pt.params.delay_ms) << ',' << CsvNumber(pt.params.period_s) << ','
       << (pt.params.burst ? CsvNumber(*pt.params.burst) : std::string());
    for (const auto* v : {&pt.params.current_mps, &pt.params.nav_drift_mps,
                          &pt.params.actuator_scale, &pt.params.turn_rate_dps}) {
      os << ',' << (*v ? CsvNumber(**v) : std::string());
    }
    os << '\n';
  }
  return os.str();
}

namespace {
json StatsJson(const std::vector<SeedStats>& stats) {
  json mean = {{"rms", json::array()}, {"p95", json::array()}, {"max", json::array()}};
  json worst = mean;
  json best = mean;
  json converged = json::array();
  json diverged = json::array();
  for (const SeedStats& s : stats) {
    mean["rms"].push_back(Opt(s.mean_rms));
    mean["p95"].push_back(Opt(s.mean_p95));
    mean["max"].push_back(Opt(s.mean_max));
    worst["rms"].push_back(Opt(s.worst_rms));
    worst["p95"].push_back(Opt(s.worst_p95));
    worst["max"].push_back(Opt(s.worst_max));
    best["rms"].push_back(Opt(s.min_rms));
    best["p95"].push_back(Opt(s.min_p95));
    best["max"].push_back(Opt(s.min_max));
    converged.push_back(s.converged);
    diverged.push_back(s.diverged);
  }
  return {{"mean", mean},
          {"worst", worst},
          {"min", best},
          {"converged", converged},
          {"diverged", diverged}};
}

/// The baseline every axis departs from.
json BaselineJson(const Baseline& base, const SweepSpec& spec) {
  const Scenario& sc = base.scenario;
  json b = {{"loss", 0.0},
            {"delay_ms", 0.0},
            {"period_s", base.period_s},
            {"burst", nullptr},
            {"channel", spec.link_profile.empty() ? "ideal" : spec.link_profile},
            {"rate_hz", sc.communication.rate_hz},
            {"scenario_was_continuous", base.was_continuous}};
  if (base.was_continuous) {
    b["note"] = "the scenario is continuous; the sweep samples it, baseline " +
                FormatValue(kContinuousBaselineRateHz) + " Hz";
  }
  if (!base.ignored_link_profile.empty()) b["ignored_link_profile"] = base.ignored_link_profile;
  return b;
}

/// One curve per axis and policy: values, statistics over the seeds, frontier.
json AxesJson(const SweepSpec& spec, const std::vector<SweepPoint>& points,
              const std::vector<RunResult>& results) {
  json axes = json::object();
  const std::vector<Curve> curves = MakeCurves(spec, points, results);
  for (const Curve& c : curves) {
    json& a = axes[std::string(AxisName(c.axis))];
    a["unit"] = AxisUnit(c.axis);
    a["label"] = AxisLabel(c.axis);
    a["values"] = c.values;
    json pol = StatsJson(c.stats);
    pol["frontier"] = Opt(c.frontier);
    a["policies"][std::string(PolicyName(c.policy))] = pol;
  }
  return axes;
}

/// A grid sweep's every point: its parameters and, per policy, the statistics over the seeds.
json PointsJson(const SweepSpec& spec, const std::vector<SweepPoint>& points,
                const std::vector<RunResult>& results) {
  json pts = json::array();
  const std::size_t np = spec.policies.size();
  const auto seeds = static_cast<std::size_t>(spec.seeds);
  for (std::size_t i = 0; i < points.size(); ++i) {
    json pt;
    const PointParams& pp = points[i].params;
    pt["params"] = {{"loss", pp.loss},
                    {"delay_ms", pp.delay_ms},
                    {"period_s", pp.period_s},
                    {"burst", Opt(pp.burst)},
                    {"current_mps", Opt(pp.current_mps)},
                    {"nav_drift_mps", Opt(pp.nav_drift_mps)},
                    {"actuator_scale", Opt(pp.actuator_scale)},
                    {"turn_rate_dps", Opt(pp.turn_rate_dps)}};
    for (std::size_t p = 0; p < np; ++p) {
      const std::size_t first = (i * np + p) * seeds;
      const std::vector<RunResult> rs(results.begin() + static_cast<std::ptrdiff_t>(first),
                                      results.begin() + static_cast<std::ptrdiff_t>(first + seeds));
      const SeedStats s = Aggregate(rs);
      pt["policies"][std::string(PolicyName(spec.policies[p]))] = {
          {"mean_rms", Opt(s.mean_rms)},   {"worst_rms", Opt(s.worst_rms)},
          {"worst_max", Opt(s.worst_max)}, {"converged", s.converged},
          {"diverged", s.diverged},        {"runs", s.runs}};
    }
    pts.push_back(pt);
  }
  return pts;
}

}  // namespace

std::string ToJson(const Baseline& base, const SweepSpec& spec,
                   const std::vector<SweepPoint>& points, const std::vector<RunResult>& results,
                   double wall_time_s) {
  const Scenario& sc = base.scenario;
  json j;
  j["scenario"] = sc.name;
  j["source_file"] = sc.source_file;
  j["mode"] = spec.grid ? "grid" : "one_at_a_time";
  j["duration_s"] = sc.duration_s;
  j["seeds"] = json::array();
  for (int s = 0; s < spec.seeds; ++s) j["seeds"].push_back(sc.seed + static_cast<unsigned>(s));
  j["policies"] = json::array();
  for (const LeaderInputPolicy p : spec.policies) j["policies"].push_back(PolicyName(p));
  j["runs"] = results.size();
  j["wall_time_s"] = wall_time_s;
  j["burst_loss"] = spec.burst_loss;
  j["baseline"] = BaselineJson(base, spec);
  j["criterion"] = {
      {"converged",
       "the formation holds (FormationHolds): not diverged, every metric finite, and worst "
       "pair error max over the metrics window < limit_m (the scenario's metrics.hold_limit_m)"},
      {"limit_m", sc.metrics.hold_limit_m},
      {"window_start_s", sc.metrics.transient_s},
      {"frontier", "smallest swept value at which any seed fails to converge (null: none)"},
      {"statistics", "mean / worst / min over the seeds that did not diverge (null: none)"}};
  if (spec.grid) {
    j["curves_note"] =
        "grid sweep: each axis curve is the slice where the other axes sit at "
        "their first value";
  }
  j["axes"] = AxesJson(spec, points, results);
  if (spec.grid) j["points"] = PointsJson(spec, points, results);
  return j.dump(2) + "\n";
}

}  // namespace auvsim::sweep
