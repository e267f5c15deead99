#include "tools/sweep_tasks.hpp"

#include <time.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>

#include "common/config/config.hpp"
#include "common/model/leader_input.hpp"

namespace auvsim::cli::tasks {

namespace {

const json& Get(const json& j, const char* key) {
  if (!j.is_object() || !j.contains(key)) {
    throw TaskError(std::string("missing key '") + key + "'");
  }
  return j.at(key);
}

template <class T>
T GetAs(const json& j, const char* key) {
  try {
    return Get(j, key).get<T>();
  } catch (const json::exception& e) {
    throw TaskError(std::string("key '") + key + "': " + e.what());
  }
}

std::optional<double> OptFrom(const json& j, const char* key) {
  const json& v = Get(j, key);
  if (v.is_null()) return std::nullopt;
  return NumFrom(v, key);
}

json Opt(const std::optional<double>& v) { return v ? Num(*v) : json(nullptr); }

LeaderInputPolicy PolicyFrom(const json& j, const char* key) {
  const auto p = ParseLeaderInputPolicy(GetAs<std::string>(j, key));
  if (!p) throw TaskError(std::string("key '") + key + "': unknown policy");
  return *p;
}

Scenario ScenarioFrom(const json& common) {
  try {
    return ParseScenario(GetAs<std::string>(common, "scenario"), "task scenario", "");
  } catch (const ConfigError& e) {
    throw TaskError(std::string("key 'scenario': ") + e.what());
  }
}

/// The scenario of a common part, parsed once per thread for a row of tasks of one sweep
/// (`auvsim task --serve` runs many): the last text and its scenario.
const Scenario& CachedScenario(const json& common) {
  thread_local std::string last_text;
  thread_local Scenario last;
  const json& text = Get(common, "scenario");
  if (!text.is_string() || text.get_ref<const std::string&>() != last_text) {
    last = ScenarioFrom(common);
    last_text = text.get<std::string>();
  }
  return last;
}

/// A profile of a common part, parsed once per thread and text (as CachedScenario).
channel::LinkProfile ProfileFrom(const json& text, const std::string& key) {
  thread_local std::map<std::string, channel::LinkProfile> parsed;
  try {
    const std::string& t = text.get_ref<const std::string&>();
    const auto it = parsed.find(t);
    if (it != parsed.end()) return it->second;
    if (parsed.size() >= 64) parsed.clear();  // another sweep's
    return parsed.emplace(t, channel::ParseLinkProfile(t, "task profile " + key)).first->second;
  } catch (const std::exception& e) {
    throw TaskError("key '" + key + "': " + e.what());
  }
}

json PointParamsJson(const sweep::PointParams& p) {
  return {{"loss", Num(p.loss)},
          {"delay_ms", Num(p.delay_ms)},
          {"period_s", Num(p.period_s)},
          {"burst", Opt(p.burst)},
          {"current_mps", Opt(p.current_mps)},
          {"nav_drift_mps", Opt(p.nav_drift_mps)},
          {"actuator_scale", Opt(p.actuator_scale)},
          {"turn_rate_dps", Opt(p.turn_rate_dps)}};
}

sweep::PointParams PointParamsFrom(const json& j) {
  sweep::PointParams p;
  p.loss = NumFrom(Get(j, "loss"), "loss");
  p.delay_ms = NumFrom(Get(j, "delay_ms"), "delay_ms");
  p.period_s = NumFrom(Get(j, "period_s"), "period_s");
  p.burst = OptFrom(j, "burst");
  p.current_mps = OptFrom(j, "current_mps");
  p.nav_drift_mps = OptFrom(j, "nav_drift_mps");
  p.actuator_scale = OptFrom(j, "actuator_scale");
  p.turn_rate_dps = OptFrom(j, "turn_rate_dps");
  return p;
}

json DesignJson(const design::Design& d) {
  return {{"branching", d.branching},
          {"listened", d.listened},
          {"formation_tdma", d.formation_tdma},
          {"compact", d.compact},
          {"estimator", LeaderInputPolicyName(d.estimator)}};
}

design::Design DesignFrom(const json& j) {
  design::Design d;
  d.branching = GetAs<int>(j, "branching");
  d.listened = GetAs<bool>(j, "listened");
  d.formation_tdma = GetAs<bool>(j, "formation_tdma");
  d.compact = GetAs<bool>(j, "compact");
  d.estimator = PolicyFrom(j, "estimator");
  return d;
}

/// The scenario as a task carries it: the dump without its provenance (the client's paths of
/// the scenario and vehicle files, comments that ParseScenario does not read), so the same
/// scenario named by another path is the same sweep.
std::string TaskScenarioText(Scenario sc) {
  sc.source_file.clear();
  sc.vehicle_file.clear();
  return DumpScenario(sc);
}

double ThreadCpuS() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace

std::string_view KindName(Kind kind) {
  switch (kind) {
    case Kind::kSweep:
      return "sweep";
    case Kind::kMedium:
      return "medium";
    case Kind::kDesign:
      return "design";
  }
  return "sweep";
}

Kind ParseKind(std::string_view name) {
  for (const Kind k : {Kind::kSweep, Kind::kMedium, Kind::kDesign}) {
    if (KindName(k) == name) return k;
  }
  throw TaskError("key 'kind': '" + std::string(name) + "' is not sweep, medium or design");
}

json Num(double v) {
  if (std::isfinite(v)) return v;  // nlohmann writes the shortest form that reads back exactly
  if (std::isnan(v)) return std::signbit(v) ? "-nan" : "nan";
  return v > 0 ? "inf" : "-inf";
}

double NumFrom(const json& j, const char* key) {
  if (j.is_number()) return j.get<double>();
  if (j.is_string()) {
    const std::string& s = j.get_ref<const std::string&>();
    if (s == "nan") return std::nan("");
    if (s == "-nan") return -std::nan("");
    if (s == "inf") return HUGE_VAL;
    if (s == "-inf") return -HUGE_VAL;
  }
  throw TaskError(std::string("key '") + key + "': not a number");
}

std::string TaskText(const TaskSet& set, std::size_t i) {
  return json{{"kind", KindName(set.kind)}, {"common", set.common}, {"run", set.runs.at(i)}}.dump();
}

// --- sweep ----------------------------------------------------------------------------------

TaskSet SweepTasks(const sweep::Baseline& base, const sweep::SweepSpec& spec,
                   const std::vector<sweep::SweepPoint>& points,
                   const std::vector<sweep::Job>& jobs) {
  TaskSet set;
  set.kind = Kind::kSweep;
  set.common = {{"scenario", TaskScenarioText(base.scenario)},
                {"profile", channel::LinkProfileToYaml(base.profile)},
                {"burst_loss", Num(spec.burst_loss)}};
  set.runs.reserve(jobs.size());
  for (const sweep::Job& job : jobs) {
    set.runs.push_back({{"params", PointParamsJson(points.at(job.point).params)},
                        {"policy", sweep::PolicyName(spec.policies.at(job.policy))},
                        {"seed_offset", job.seed_offset}});
  }
  return set;
}

json SweepRecord(const sweep::RunResult& r) {
  return {{"seed", r.seed},
          {"worst_pair_rms", Num(r.worst_pair_rms)},
          {"worst_pair_p95", Num(r.worst_pair_p95)},
          {"worst_pair_max", Num(r.worst_pair_max)},
          {"settle_time_s", Opt(r.settle_time_s)},
          {"diverged", r.diverged},
          {"converged", r.converged},
          {"error", r.error}};
}

sweep::RunResult SweepResult(const json& j) {
  sweep::RunResult r;
  r.seed = GetAs<std::uint64_t>(j, "seed");
  r.worst_pair_rms = NumFrom(Get(j, "worst_pair_rms"), "worst_pair_rms");
  r.worst_pair_p95 = NumFrom(Get(j, "worst_pair_p95"), "worst_pair_p95");
  r.worst_pair_max = NumFrom(Get(j, "worst_pair_max"), "worst_pair_max");
  r.settle_time_s = OptFrom(j, "settle_time_s");
  r.diverged = GetAs<bool>(j, "diverged");
  r.converged = GetAs<bool>(j, "converged");
  r.error = GetAs<std::string>(j, "error");
  return r;
}

namespace {
json RunSweepTask(const json& common, const json& run) {
  sweep::Baseline base;
  base.scenario = CachedScenario(common);
  base.profile = ProfileFrom(Get(common, "profile"), "profile");
  sweep::SweepSpec spec;
  spec.burst_loss = NumFrom(Get(common, "burst_loss"), "burst_loss");
  spec.policies = {PolicyFrom(run, "policy")};
  sweep::SweepPoint point;
  point.params = PointParamsFrom(Get(run, "params"));
  const sweep::Job job{0, 0, GetAs<int>(run, "seed_offset")};
  return SweepRecord(sweep::RunOne(base, spec, {point}, job));
}
}  // namespace

// --- medium ---------------------------------------------------------------------------------

TaskSet MediumTasks(const Scenario& base, const medium_sweep::Spec& spec,
                    const std::vector<channel::LinkProfile>& profiles,
                    const std::vector<medium_sweep::Case>& cases) {
  TaskSet set;
  set.kind = Kind::kMedium;
  json texts = json::array();
  for (const channel::LinkProfile& p : profiles) texts.push_back(channel::LinkProfileToYaml(p));
  set.common = {{"scenario", TaskScenarioText(base)},
                {"duration_s", Num(spec.duration_s)},
                {"profile_names", spec.profiles},
                {"profiles", texts}};
  for (const medium_sweep::Case& c : cases) {
    const auto it = std::find(spec.profiles.begin(), spec.profiles.end(), c.profile_name);
    set.runs.push_back({{"profile", it - spec.profiles.begin()},
                        {"slot_s", Num(c.slot_s)},
                        {"vehicles", c.vehicles},
                        {"policy", sweep::PolicyName(c.policy)},
                        {"seed_offset", c.seed_offset}});
  }
  return set;
}

json MediumRecord(const Scenario& base, const medium_sweep::Case& c, double duration_s) {
  medium_sweep::Result r;
  std::string error;
  try {
    r = medium_sweep::RunCase(base, c, duration_s);
  } catch (const std::exception& e) {
    error = e.what();
  }
  return {{"mac", r.mac},
          {"airtime_s", Num(r.airtime_s)},
          {"cycle_s", Num(r.cycle_s)},
          {"update_interval_mean_s", Num(r.update_interval_mean_s)},
          {"update_interval_max_s", Num(r.update_interval_max_s)},
          {"collision_rate", Num(r.collision_rate)},
          {"loss_rate", Num(r.loss_rate)},
          {"worst_pair_rms_m", Num(r.worst_pair_rms_m)},
          {"worst_pair_max_m", Num(r.worst_pair_max_m)},
          {"shape_rms_m", Num(r.shape_rms_m)},
          {"diverged", r.diverged},
          {"converged", r.converged},
          {"error", error}};
}

medium_sweep::Result MediumResult(const json& j, const medium_sweep::Case& c, std::string* error) {
  medium_sweep::Result r;
  *error = GetAs<std::string>(j, "error");
  if (!error->empty()) return r;  // as the local pool leaves it: a default result
  r.c = c;
  r.mac = GetAs<std::string>(j, "mac");
  r.airtime_s = NumFrom(Get(j, "airtime_s"), "airtime_s");
  r.cycle_s = NumFrom(Get(j, "cycle_s"), "cycle_s");
  r.update_interval_mean_s = NumFrom(Get(j, "update_interval_mean_s"), "update_interval_mean_s");
  r.update_interval_max_s = NumFrom(Get(j, "update_interval_max_s"), "update_interval_max_s");
  r.collision_rate = NumFrom(Get(j, "collision_rate"), "collision_rate");
  r.loss_rate = NumFrom(Get(j, "loss_rate"), "loss_rate");
  r.worst_pair_rms_m = NumFrom(Get(j, "worst_pair_rms_m"), "worst_pair_rms_m");
  r.worst_pair_max_m = NumFrom(Get(j, "worst_pair_max_m"), "worst_pair_max_m");
  r.shape_rms_m = NumFrom(Get(j, "shape_rms_m"), "shape_rms_m");
  r.diverged = GetAs<bool>(j, "diverged");
  r.converged = GetAs<bool>(j, "converged");
  return r;
}

namespace {
json RunMediumTask(const json& common, const json& run) {
  const Scenario& base = CachedScenario(common);
  const json& texts = Get(common, "profiles");
  const json& names = Get(common, "profile_names");
  const auto k = GetAs<std::size_t>(run, "profile");
  if (!texts.is_array() || !names.is_array() || k >= texts.size() || k >= names.size()) {
    throw TaskError("key 'profile': no profile " + std::to_string(k));
  }
  medium_sweep::Case c;
  c.profile_name = names[k].get<std::string>();
  c.slot_s = NumFrom(Get(run, "slot_s"), "slot_s");
  c.vehicles = GetAs<int>(run, "vehicles");
  c.policy = PolicyFrom(run, "policy");
  c.seed_offset = GetAs<int>(run, "seed_offset");
  const double duration_s = NumFrom(Get(common, "duration_s"), "duration_s");
  try {
    c.profile = medium_sweep::WithSlot(ProfileFrom(texts[k], "profiles"), c.slot_s);
  } catch (const channel::ProfileError& e) {
    throw TaskError(std::string("key 'slot_s': ") + e.what());
  }
  return MediumRecord(base, c, duration_s);
}
}  // namespace

// --- design ---------------------------------------------------------------------------------

design::Point RunDesignPoint(const Scenario& base, const std::string& modem_name,
                             const channel::LinkProfile& modem, const design::Design& d, int n,
                             int seeds) {
  design::Point p;
  p.modem = modem_name;
  p.design = d.Name();
  p.vehicles = n;
  p.seeds = seeds;
  const double cpu0 = ThreadCpuS();
  for (int k = 0; k < seeds; ++k) {
    const Scenario sc = design::MakeDesignScenario(base, n, d, k);
    design::CaseResult r;
    try {
      r = design::RunCase(sc, design::MakeDesignProfile(modem, sc, d));
    } catch (const std::exception& e) {
      r.error = e.what();
    }
    p.held += r.holds ? 1 : 0;
    p.worst_pair_max_m = std::max(p.worst_pair_max_m, r.worst_pair_max_m);
    p.update_interval_s += r.update_interval_s;  // summed here, a mean over the seeds run below
    p.airtime_share += r.airtime_share;
    p.cycle_s = r.cycle_s;
    p.payload_bits = r.payload_bits;
    if (!r.error.empty()) {
      p.error = r.error;
      p.seeds = k + 1;
      break;  // refused designs fail the same way on every seed
    }
    if (!r.holds) {
      p.seeds = k + 1;
      break;  // one seed that fails is enough
    }
  }
  p.update_interval_s /= p.seeds;
  p.airtime_share /= p.seeds;
  p.cpu_s = ThreadCpuS() - cpu0;
  return p;
}

json DesignCommon(const Scenario& base, int seeds, const std::vector<std::string>& modem_names,
                  const std::vector<channel::LinkProfile>& modems) {
  json texts = json::object();
  for (std::size_t m = 0; m < modems.size() && m < modem_names.size(); ++m) {
    texts[modem_names[m]] = channel::LinkProfileToYaml(modems[m]);
  }
  return {{"scenario", TaskScenarioText(base)}, {"seeds", seeds}, {"modems", texts}};
}

json DesignRun(const std::string& modem_name, const design::Design& d, int n) {
  return {{"modem", modem_name}, {"design", DesignJson(d)}, {"vehicles", n}};
}

json DesignRecord(const design::Point& p) { return {{"point", design::PointCsv(p)}}; }

design::Point DesignResult(const json& record) {
  design::Point p;
  if (!design::ParsePointCsv(GetAs<std::string>(record, "point"), &p)) {
    throw TaskError("key 'point': not a points.csv line");
  }
  return p;
}

namespace {
json RunDesignTask(const json& common, const json& run) {
  const Scenario& base = CachedScenario(common);
  const std::string modem = GetAs<std::string>(run, "modem");
  const json& modems = Get(common, "modems");
  if (!modems.is_object() || !modems.contains(modem)) {
    throw TaskError("key 'modem': no modem '" + modem + "' in the common part");
  }
  const channel::LinkProfile profile = ProfileFrom(modems.at(modem), "modems." + modem);
  return DesignRecord(RunDesignPoint(base, modem, profile, DesignFrom(Get(run, "design")),
                                     GetAs<int>(run, "vehicles"), GetAs<int>(common, "seeds")));
}
}  // namespace

json RunTask(const json& task) {
  const Kind kind = ParseKind(GetAs<std::string>(task, "kind"));
  const json& common = Get(task, "common");
  const json& run = Get(task, "run");
  switch (kind) {
    case Kind::kSweep:
      return RunSweepTask(common, run);
    case Kind::kMedium:
      return RunMediumTask(common, run);
    case Kind::kDesign:
      return RunDesignTask(common, run);
  }
  throw TaskError("unknown kind");
}

}  // namespace auvsim::cli::tasks
