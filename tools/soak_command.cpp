#include "tools/soak_command.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "common/channel/link_profile.hpp"
#include "common/channel/link_schedule.hpp"
#include "common/config/config.hpp"
#include "common/engine/engine.hpp"
#include "common/experiments/run_output.hpp"
#include "common/experiments/soak.hpp"
#include "launcher/programs.hpp"
#include "recording/recording.hpp"
#include "tools/report_command.hpp"
#include "tools/run_command.hpp"

namespace auvsim::cli {

namespace fs = std::filesystem;

double ParseDuration(const std::string& text) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    throw std::invalid_argument("--duration '" + text + "': not a duration (e.g. 3600, 60m, 2h)");
  }
  const std::string unit = text.substr(used);
  double scale = 1.0;
  if (unit == "h") {
    scale = 3600.0;
  } else if (unit == "m" || unit == "min") {
    scale = 60.0;
  } else if (!unit.empty() && unit != "s") {
    throw std::invalid_argument("--duration '" + text + "': unknown unit '" + unit +
                                "' (use s, m or h)");
  }
  if (!(v > 0.0) || !std::isfinite(v)) {
    throw std::invalid_argument("--duration '" + text + "': must be positive");
  }
  return v * scale;
}

namespace {

std::string ShippedOr(const std::string& given, const std::string& rel) {
  if (!given.empty()) return given;
  const std::string shipped = FindShared(rel);
  return shipped.empty() ? rel : shipped;
}

/// What a soak runs and how it is judged, checked before anything starts.
struct SoakPlan {
  Scenario sc;
  SoakThresholds thresholds;
  std::vector<SoakPhase> phases;
  std::string dir;
};

/// Loads and checks everything; throws ConfigError, channel::ProfileError or std::invalid_argument.
SoakPlan MakePlan(const SoakOptions& o) {
  SoakPlan p;
  const double duration = ParseDuration(o.duration);
  p.sc = LoadScenario(o.scenario);
  const SoakSchedule schedule = LoadSoakSchedule(ShippedOr(o.schedule, "schedules/mixed.yaml"));
  p.thresholds = LoadSoakThresholds(ShippedOr(o.thresholds, "thresholds/default.yaml"));
  p.sc.duration_s = duration;
  p.sc.communication.mode = CommunicationSpec::Mode::kSampled;
  p.phases = ExpandSchedule(schedule, duration, p.sc.communication.link_profile);
  const auto profile_dirs = ProfileSearchDirs(o.scenario);
  for (const SoakPhase& ph : p.phases) {
    if (!ph.degraded) continue;
    LinkScheduleEntry e;
    e.at_s = ph.start_s;
    e.duration_s = ph.end_s - ph.start_s;
    e.links = "all";
    e.profile_ref = ph.profile;
    e.profile_yaml = channel::LinkProfileToYaml(LoadProfileRef(ph.profile, profile_dirs));
    p.sc.link_schedule.push_back(e);
  }
  p.dir = o.out.empty() ? "runs/" + DefaultRunDirectory(p.sc).substr(5) +
                              (o.in_process ? "-soak-in-process" : "-soak")
                        : o.out;
  return p;
}

void ShowProgress(const std::vector<SoakPhase>& phases, double t, double d, double left_s) {
  std::string phase = "baseline";
  for (const SoakPhase& ph : phases) {
    if (t >= ph.start_s && t < ph.end_s) phase = ph.profile;
  }
  const int left = static_cast<int>(std::max(0.0, left_s));
  std::fprintf(stderr, "\rsoak: t = %7.0f / %.0f s (%3.0f%%)  phase %-14s  ETA %02d:%02d ", t, d,
               100.0 * std::clamp(t / d, 0.0, 1.0), phase.c_str(), left / 60, left % 60);
}

/// The soak in the in-process engine: fills `rec`, returns the run's status.
int RunInProcess(const SoakPlan& p, RunRecord& rec) {
  const double duration = p.sc.duration_s;
  std::printf("soak %s (in-process engine): %.0f s of sim time, %zu phases\n", p.sc.name.c_str(),
              duration, p.phases.size());
  EngineOptions eo;
  const auto t0 = std::chrono::steady_clock::now();
  eo.on_progress = [&](double t) {
    if (std::fmod(t, 60.0) > 1e-6) return;
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ShowProgress(p.phases, t, duration, t > 0.0 ? wall * (duration - t) / t : 0.0);
  };
  try {
    eo.profile = ResolveScenarioChannel(p.sc);
    Engine engine(p.sc, eo);
    rec = engine.Run();
    WriteRunDirectory(p.dir, p.sc, rec);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "\nauvsim soak: %s\n", e.what());
    return kExitRunFailed;
  }
  std::fprintf(stderr, "\n");
  return rec.diverged ? kExitRunFailed : kExitOk;
}

/// The soak as a distributed run; `rec` from its recording (which survives a killed monitor),
/// `judged` false if there is none to judge.
int RunDistributedSoak(const SoakOptions& o, const SoakPlan& p, RunRecord& rec, bool& judged) {
  RunOptions ro;
  ro.scenario = o.scenario;
  ro.preloaded = &p.sc;
  ro.time_scale = o.time_scale;
  ro.duration = p.sc.duration_s;
  ro.transport = o.transport;
  ro.quiet = true;
  ro.event_log = o.event_log;
  ro.insecure = o.insecure;
  ro.out = p.dir;
  ro.on_progress = [&](double t, double d) {
    ShowProgress(p.phases, t, d, (d - t) / o.time_scale);
  };
  std::printf("soak %s: %.0f s of sim time at x%.0f (about %.0f min), %zu phases\n",
              p.sc.name.c_str(), p.sc.duration_s, o.time_scale,
              p.sc.duration_s / o.time_scale / 60.0, p.phases.size());
  const int rc = RunDistributed(ro);
  std::fprintf(stderr, "\n");
  if (rc == kExitBadInput || rc == kExitMiddleware) return rc;
  try {
    rec = ToRunRecord(ReadRecording(p.dir + "/recording.sqlite"), p.sc, p.sc.record_hz);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "auvsim soak: %s\n", e.what());
    judged = false;
  }
  return rc;
}

/// What the launcher and the agents measured: summary.json's links and processes, the agents'
/// stats files. Memory growth is per hour of wall time (what a long run feels).
SoakRunFacts CollectFacts(const std::string& dir, const Scenario& sc, double time_scale,
                          int run_rc) {
  SoakRunFacts f;
  f.run_failed = run_rc != kExitOk;
  nlohmann::json summary;
  if (std::ifstream in(dir + "/summary.json"); in) {
    summary = nlohmann::json::parse(in, nullptr, false);
  }
  if (!summary.is_object()) summary = nlohmann::json::object();
  for (const auto& l : summary.value("links", nlohmann::json::array())) {
    f.unintended_losses += l.value("unintended_gaps", 0ULL);
  }
  for (const auto& p : summary.value("processes", nlohmann::json::array())) {
    const std::string name = p.value("name", std::string("?"));
    if (p.value("failed", false)) f.dead_processes.push_back(name + " " + p.value("status", "?"));
    const double g = p.contains("rss_kb") ? p["rss_kb"].value("growth_kb_per_sim_hour", 0.0) : 0.0;
    if (g * time_scale > f.worst_memory_growth_kb_per_hour) {
      f.worst_memory_growth_kb_per_hour = g * time_scale;
      f.worst_memory_growth_process = name;
    }
  }
  for (const VehicleSpec& v : sc.vehicles) {
    std::ifstream in(dir + "/logs/agent_" + std::to_string(v.id) + "_stats.json");
    const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
    if (j.is_discarded()) continue;
    f.ticks += j.value("ticks", 0ULL);
    f.overruns += j.value("overruns", 0ULL);
  }
  return f;
}

nlohmann::json SoakJson(const SoakOptions& o, const SoakPlan& p, const SoakVerdict& v,
                        const SoakRunFacts& f) {
  nlohmann::json phases = nlohmann::json::array();
  for (const PhaseResult& r : v.phases) {
    phases.push_back({{"profile", r.phase.profile},
                      {"start_s", r.phase.start_s},
                      {"end_s", r.phase.end_s},
                      {"degraded", r.phase.degraded},
                      {"worst_pair_rms_m", r.worst_pair_rms_m},
                      {"worst_pair_max_m", r.worst_pair_max_m},
                      {"samples", r.samples},
                      {"recovery_s", r.recovery_s ? nlohmann::json(*r.recovery_s) : nullptr}});
  }
  return {{"pass", v.pass()},
          {"failures", v.failures},
          {"mode", o.in_process ? "in_process" : "distributed"},
          {"seed", p.sc.seed},
          {"duration_s", p.sc.duration_s},
          {"time_scale", o.in_process ? nlohmann::json(nullptr) : nlohmann::json(o.time_scale)},
          {"phases", phases},
          {"unintended_losses", f.unintended_losses},
          {"deadline_miss_rate", v.deadline_miss_rate},
          {"ticks", f.ticks},
          {"overruns", f.overruns},
          {"processes_died", f.dead_processes.size()},
          {"worst_memory_growth_kb_per_hour", f.worst_memory_growth_kb_per_hour},
          {"worst_memory_growth_process", f.worst_memory_growth_process}};
}

std::string SoakMarkdown(const SoakOptions& o, const SoakPlan& p, const SoakVerdict& v,
                         const SoakRunFacts& f) {
  std::string md = fmt::format("# Soak: {} — {}\n\n", p.sc.name, v.pass() ? "PASS" : "FAIL");
  if (o.in_process) {
    md += fmt::format(
        "{} s of sim time in the in-process engine (seed {}): the reference for a distributed "
        "soak of the same schedule and seed. Process, deadline and memory checks do not apply",
        p.sc.duration_s, p.sc.seed);
  } else {
    md += fmt::format(
        "{} s of sim time at time scale {} (seed {}). Deadline-miss rate {:.5f} ({} of {} "
        "ticks), unintended losses {}, processes died {}, worst memory growth {:.0f} kB/h ({})",
        p.sc.duration_s, o.time_scale, p.sc.seed, v.deadline_miss_rate, f.overruns,
        f.ticks + f.overruns, f.unintended_losses, f.dead_processes.size(),
        f.worst_memory_growth_kb_per_hour, f.worst_memory_growth_process);
  }
  md +=
      ".\n\n| phase | from (s) | to (s) | worst pair RMS (m) | worst pair max (m) | recovery "
      "(s) |\n|---|---|---|---|---|---|\n";
  for (const PhaseResult& r : v.phases) {
    const std::string rec = !r.phase.degraded ? ""
                            : r.recovery_s    ? fmt::format("{:.1f}", *r.recovery_s)
                                              : "never";
    md += fmt::format("| {} | {} | {} | {:.3f} | {:.3f} | {} |\n", r.phase.profile, r.phase.start_s,
                      r.phase.end_s, r.worst_pair_rms_m, r.worst_pair_max_m, rec);
  }
  if (!v.failures.empty()) {
    md += "\n## Failures\n\n";
    for (const auto& line : v.failures) md += "* " + line + "\n";
  }
  return md;
}

}  // namespace

void AddSoakCommand(CLI::App& app, SoakOptions& o) {
  CLI::App* c = app.add_subcommand(
      "soak",
      "A long distributed run under a cycle of link degradations, judged against "
      "thresholds (exit 0 pass, 1 fail, 2 bad input)");
  c->add_option("scenario", o.scenario, "Scenario file (YAML)")->required();
  c->add_option("--duration", o.duration, "Sim time: 3600, 60m, 2h (default 600 s)");
  c->add_option("--schedule", o.schedule,
                "Degradation cycle (default deploy/schedules/mixed.yaml)");
  c->add_option("--thresholds", o.thresholds,
                "Pass/fail thresholds (default deploy/thresholds/default.yaml)");
  c->add_option("--time-scale", o.time_scale, "Sim seconds per real second (default 10)")
      ->check(CLI::Range(0.01, 1000.0));
  c->add_option("--out", o.out, "Run directory (default runs/<timestamp>-soak-<scenario>)");
  c->add_option("--transport", o.transport, "shm | loopback | udp")
      ->check(CLI::IsMember({"shm", "loopback", "udp"}));
  c->add_flag("--event-log", o.event_log,
              "Record every sample's fate per link in recording.sqlite (table link_events)");
  c->add_flag("--insecure,!--secure", o.insecure,
              "No DDS-Security (as auvsim run --insecure; default: secure)");
  c->add_flag("--in-process", o.in_process,
              "Run the same schedule in the in-process engine instead (seconds, not hours): "
              "the reference a distributed soak is compared with; process, deadline and "
              "memory checks do not apply");
}

int RunSoak(const SoakOptions& o) {
  SoakPlan plan;
  try {
    plan = MakePlan(o);
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "auvsim soak: %s\n", e.what());
    return kExitBadInput;
  }
  RunRecord rec;
  bool judged = true;
  const int run_rc =
      o.in_process ? RunInProcess(plan, rec) : RunDistributedSoak(o, plan, rec, judged);
  if (run_rc == kExitBadInput || run_rc == kExitMiddleware) return run_rc;
  if (!judged) return kExitRunFailed;
  const SoakRunFacts facts = CollectFacts(plan.dir, plan.sc, o.time_scale, run_rc);
  const SoakVerdict verdict = JudgeSoak(plan.sc, rec, plan.phases, plan.thresholds, facts);
  std::ofstream(plan.dir + "/soak.json") << SoakJson(o, plan, verdict, facts).dump(2) << '\n';
  const std::string md = SoakMarkdown(o, plan, verdict, facts);
  std::ofstream(plan.dir + "/soak_report.md") << md;
  ReportOptions rep;
  rep.run_dir = plan.dir;
  RunReport(rep);
  std::printf("%s\nsoak report: %s/soak_report.md, %s/report.html\n", md.c_str(), plan.dir.c_str(),
              plan.dir.c_str());
  return verdict.pass() ? kExitOk : kExitRunFailed;
}

}  // namespace auvsim::cli
