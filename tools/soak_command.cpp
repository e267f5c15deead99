#include "tools/soak_command.hpp"

#include <yaml-cpp/yaml.h>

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
#include "common/config.hpp"
#include "common/engine.hpp"
#include "common/run_output.hpp"
#include "common/soak.hpp"
#include "tools/cli_common.hpp"
#include "tools/formation_monitor/recording.hpp"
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

struct FileError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::string Where(const std::string& file, const YAML::Node& n, const std::string& key) {
  return file + ":" + std::to_string(n.Mark().line + 1) + ": " + key + ": ";
}

double Number(const std::string& file, const YAML::Node& n, const std::string& key, double lo) {
  double v = 0.0;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    throw FileError(Where(file, n, key) + "expected a number");
  }
  if (!std::isfinite(v) || v < lo) {
    throw FileError(Where(file, n, key) + "must be a finite number >= " + std::to_string(lo));
  }
  return v;
}

YAML::Node LoadYaml(const std::string& file) {
  try {
    return YAML::LoadFile(file);
  } catch (const YAML::BadFile&) {
    throw FileError(file + ": cannot read the file");
  } catch (const YAML::ParserException& e) {
    throw FileError(file + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax: " + e.msg);
  }
}

SoakSchedule LoadSchedule(const std::string& file) {
  const YAML::Node root = LoadYaml(file);
  if (!root.IsMap()) throw FileError(file + ": expected a mapping with start_s and cycle");
  SoakSchedule s;
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    if (key == "start_s") {
      s.start_s = Number(file, kv.second, key, 0.0);
    } else if (key == "cycle") {
      if (!kv.second.IsSequence() || kv.second.size() == 0) {
        throw FileError(Where(file, kv.second, key) + "expected a non-empty list of steps");
      }
      for (std::size_t i = 0; i < kv.second.size(); ++i) {
        const YAML::Node st = kv.second[i];
        const std::string path = "cycle[" + std::to_string(i) + "]";
        if (!st.IsMap()) throw FileError(Where(file, st, path) + "expected {profile, duration_s}");
        SoakSchedule::Step step;
        for (const auto& f : st) {
          const std::string k = f.first.as<std::string>();
          if (k == "profile") {
            step.profile = f.second.as<std::string>();
          } else if (k == "duration_s") {
            step.duration_s = Number(file, f.second, path + ".duration_s", 1e-3);
          } else {
            throw FileError(Where(file, f.first, path + "." + k) +
                            "unknown key (allowed: profile, duration_s)");
          }
        }
        if (step.profile.empty() || step.duration_s <= 0.0) {
          throw FileError(Where(file, st, path) + "needs both profile and duration_s");
        }
        s.cycle.push_back(step);
      }
    } else {
      throw FileError(Where(file, kv.first, key) + "unknown key (allowed: start_s, cycle)");
    }
  }
  return s;
}

SoakThresholds LoadThresholds(const std::string& file) {
  const YAML::Node root = LoadYaml(file);
  if (!root.IsMap()) throw FileError(file + ": expected a mapping of thresholds");
  SoakThresholds t;
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    const YAML::Node& v = kv.second;
    if (key == "phase_rms_m" || key == "phase_max_m") {
      if (!v.IsMap()) throw FileError(Where(file, v, key) + "expected {default: m, <profile>: m}");
      auto& m = key == "phase_rms_m" ? t.phase_rms_m : t.phase_max_m;
      for (const auto& p : v) {
        m[p.first.as<std::string>()] =
            Number(file, p.second, key + "." + p.first.as<std::string>(), 0.0);
      }
      if (m.count("default") == 0) throw FileError(Where(file, v, key) + "needs a 'default'");
    } else if (key == "recovery_time_s") {
      t.recovery_time_s = Number(file, v, key, 0.0);
    } else if (key == "unintended_losses") {
      t.unintended_losses = static_cast<std::uint64_t>(Number(file, v, key, 0.0));
    } else if (key == "deadline_miss_rate") {
      t.deadline_miss_rate = Number(file, v, key, 0.0);
      if (t.deadline_miss_rate > 1.0) throw FileError(Where(file, v, key) + "must be <= 1");
    } else if (key == "processes_died") {
      t.processes_died = static_cast<int>(Number(file, v, key, 0.0));
    } else if (key == "memory_growth_kb_per_hour") {
      t.memory_growth_kb_per_hour = Number(file, v, key, 0.0);
    } else {
      throw FileError(Where(file, kv.first, key) +
                      "unknown key (allowed: phase_rms_m, phase_max_m, recovery_time_s, "
                      "unintended_losses, deadline_miss_rate, processes_died, "
                      "memory_growth_kb_per_hour)");
    }
  }
  return t;
}

std::string ShippedOr(const std::string& given, const std::string& rel) {
  if (!given.empty()) return given;
  const std::string shipped = FindShared(rel);
  return shipped.empty() ? rel : shipped;
}

std::string Fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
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
  c->add_flag("--in-process", o.in_process,
              "Run the same schedule in the in-process engine instead (seconds, not hours): "
              "the reference a distributed soak is compared with; process, deadline and "
              "memory checks do not apply");
}

int RunSoak(const SoakOptions& o) {
  // Everything is checked before anything starts.
  Scenario sc;
  SoakSchedule schedule;
  SoakThresholds thr;
  double duration = 0.0;
  std::vector<SoakPhase> phases;
  try {
    duration = ParseDuration(o.duration);
    sc = LoadScenario(o.scenario);
    const std::string schedule_file = ShippedOr(o.schedule, "schedules/mixed.yaml");
    schedule = LoadSchedule(schedule_file);
    thr = LoadThresholds(ShippedOr(o.thresholds, "thresholds/default.yaml"));
    sc.duration_s = duration;
    sc.communication.mode = CommunicationSpec::Mode::kSampled;
    phases = ExpandSchedule(schedule, duration, sc.communication.link_profile);
    const std::string profiles = FindShared("profiles");
    for (const SoakPhase& ph : phases) {
      if (!ph.degraded) continue;
      fs::path p = ph.profile;
      if (!p.has_extension()) p = channel::ResolveProfile(ph.profile, profiles);
      LinkScheduleEntry e;
      e.at_s = ph.start_s;
      e.duration_s = ph.end_s - ph.start_s;
      e.links = "all";
      e.profile_ref = ph.profile;
      e.profile_yaml = channel::LinkProfileToYaml(channel::LoadLinkProfile(p));
      sc.link_schedule.push_back(e);
    }
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "auvsim soak: %s\n", e.what());
    return kExitBadInput;
  }
  const std::string dir = o.out.empty() ? "runs/" + DefaultRunDirectory(sc).substr(5) +
                                              (o.in_process ? "-soak-in-process" : "-soak")
                                        : o.out;
  const auto show_progress = [&](double t, double d, double left_s) {
    std::string phase = "baseline";
    for (const SoakPhase& ph : phases) {
      if (t >= ph.start_s && t < ph.end_s) phase = ph.profile;
    }
    const int left = static_cast<int>(std::max(0.0, left_s));
    std::fprintf(stderr, "\rsoak: t = %7.0f / %.0f s (%3.0f%%)  phase %-14s  ETA %02d:%02d ", t, d,
                 100.0 * std::clamp(t / d, 0.0, 1.0), phase.c_str(), left / 60, left % 60);
  };
  RunRecord rec;
  int run_rc = kExitOk;
  if (o.in_process) {
    std::printf("soak %s (in-process engine): %.0f s of sim time, %zu phases\n", sc.name.c_str(),
                duration, phases.size());
    EngineOptions eo;
    const auto t0 = std::chrono::steady_clock::now();
    eo.on_progress = [&](double t) {
      if (std::fmod(t, 60.0) > 1e-6) return;
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      show_progress(t, duration, t > 0.0 ? wall * (duration - t) / t : 0.0);
    };
    try {
      Engine engine(sc, eo);
      rec = engine.Run();
      WriteRunDirectory(dir, sc, rec);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "\nauvsim soak: %s\n", e.what());
      return kExitRunFailed;
    }
    std::fprintf(stderr, "\n");
    if (rec.diverged) run_rc = kExitRunFailed;
  } else {
    RunOptions ro;
    ro.scenario = o.scenario;
    ro.preloaded = &sc;
    ro.time_scale = o.time_scale;
    ro.duration = duration;
    ro.transport = o.transport;
    ro.quiet = true;
    ro.event_log = o.event_log;
    ro.out = dir;
    ro.on_progress = [&](double t, double d) { show_progress(t, d, (d - t) / o.time_scale); };
    std::printf("soak %s: %.0f s of sim time at x%.0f (about %.0f min), %zu phases\n",
                sc.name.c_str(), duration, o.time_scale, duration / o.time_scale / 60.0,
                phases.size());
    run_rc = RunDistributed(ro);
    std::fprintf(stderr, "\n");
    if (run_rc == kExitBadInput || run_rc == kExitMiddleware) return run_rc;
    // Judge from the recording (which survives a killed monitor) and the summary.
    try {
      rec = ToRunRecord(ReadRecording(dir + "/recording.sqlite"), sc, sc.record_hz);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "auvsim soak: %s\n", e.what());
      return kExitRunFailed;
    }
  }

  std::vector<std::string> fails;
  nlohmann::json summary;
  if (std::ifstream f(dir + "/summary.json"); f) summary = nlohmann::json::parse(f, nullptr, false);
  const std::vector<PhaseResult> results = EvaluatePhases(sc, rec, phases);
  nlohmann::json jphases = nlohmann::json::array();
  for (const PhaseResult& r : results) {
    const double rms_limit = thr.Rms(r.phase.profile), max_limit = thr.Max(r.phase.profile);
    const std::string name = r.phase.profile + " [" + Fmt("%.0f", r.phase.start_s) + ", " +
                             Fmt("%.0f", r.phase.end_s) + ") s";
    if (r.samples > 0 && r.worst_pair_rms_m > rms_limit) {
      fails.push_back(name + ": worst pair RMS " + Fmt("%.2f", r.worst_pair_rms_m) + " m > " +
                      Fmt("%.2f", rms_limit));
    }
    if (r.samples > 0 && r.worst_pair_max_m > max_limit) {
      fails.push_back(name + ": worst pair max " + Fmt("%.2f", r.worst_pair_max_m) + " m > " +
                      Fmt("%.2f", max_limit));
    }
    if (r.phase.degraded && r.phase.end_s < duration - thr.recovery_time_s &&
        (!r.recovered || *r.recovery_s > thr.recovery_time_s)) {
      fails.push_back(name + ": recovery " +
                      (r.recovery_s ? Fmt("%.1f s", *r.recovery_s) : std::string("never")) + " > " +
                      Fmt("%.0f s", thr.recovery_time_s));
    }
    jphases.push_back({{"profile", r.phase.profile},
                       {"start_s", r.phase.start_s},
                       {"end_s", r.phase.end_s},
                       {"degraded", r.phase.degraded},
                       {"worst_pair_rms_m", r.worst_pair_rms_m},
                       {"worst_pair_max_m", r.worst_pair_max_m},
                       {"samples", r.samples},
                       {"recovery_s", r.recovery_s ? nlohmann::json(*r.recovery_s) : nullptr}});
  }
  std::uint64_t gaps = 0;
  for (const auto& l : summary.value("links", nlohmann::json::array())) {
    gaps += l.value("unintended_gaps", 0ULL);
  }
  if (gaps > thr.unintended_losses) fails.push_back("unintended losses: " + std::to_string(gaps));
  int died = 0;
  double worst_growth = 0.0;
  std::string worst_growth_name;
  for (const auto& p : summary.value("processes", nlohmann::json::array())) {
    if (p.value("failed", false)) {
      ++died;
      fails.push_back("process " + p.value("name", std::string("?")) + " " +
                      p.value("status", std::string("?")));
    }
    const double g = p.contains("rss_kb") ? p["rss_kb"].value("growth_kb_per_sim_hour", 0.0) : 0.0;
    if (g > worst_growth) {
      worst_growth = g;
      worst_growth_name = p.value("name", std::string("?"));
    }
  }
  // Memory growth per hour of wall time (what a long run feels).
  const double growth_wall = worst_growth * o.time_scale;
  if (growth_wall > thr.memory_growth_kb_per_hour) {
    fails.push_back("memory growth of " + worst_growth_name + ": " + Fmt("%.0f", growth_wall) +
                    " kB/h > " + Fmt("%.0f", thr.memory_growth_kb_per_hour));
  }
  std::uint64_t ticks = 0, overruns = 0;
  for (const VehicleSpec& v : sc.vehicles) {
    std::ifstream f(dir + "/logs/agent_" + std::to_string(v.id) + "_stats.json");
    const nlohmann::json j = nlohmann::json::parse(f, nullptr, false);
    if (j.is_discarded()) continue;
    ticks += j.value("ticks", 0ULL);
    overruns += j.value("overruns", 0ULL);
  }
  const double miss_rate =
      ticks + overruns > 0 ? static_cast<double>(overruns) / static_cast<double>(ticks + overruns)
                           : 0.0;
  if (miss_rate > thr.deadline_miss_rate) {
    fails.push_back("deadline-miss rate " + Fmt("%.4f", miss_rate) + " > " +
                    Fmt("%.4f", thr.deadline_miss_rate));
  }
  if (run_rc != kExitOk && died == 0) {
    fails.push_back(rec.diverged ? "the run diverged: " + rec.failure
                                 : "the run itself failed (see summary.json)");
  }

  nlohmann::json soak{
      {"pass", fails.empty()},
      {"failures", fails},
      {"mode", o.in_process ? "in_process" : "distributed"},
      {"seed", sc.seed},
      {"duration_s", duration},
      {"time_scale", o.in_process ? nlohmann::json(nullptr) : nlohmann::json(o.time_scale)},
      {"phases", jphases},
      {"unintended_losses", gaps},
      {"deadline_miss_rate", miss_rate},
      {"ticks", ticks},
      {"overruns", overruns},
      {"processes_died", died},
      {"worst_memory_growth_kb_per_hour", growth_wall},
      {"worst_memory_growth_process", worst_growth_name}};
  std::ofstream(dir + "/soak.json") << soak.dump(2) << '\n';
  std::ostringstream md;
  md << "# Soak: " << sc.name << " — " << (fails.empty() ? "PASS" : "FAIL") << "\n\n";
  if (o.in_process) {
    md << duration << " s of sim time in the in-process engine (seed " << sc.seed
       << "): the reference for a distributed soak of the same schedule and seed. Process, "
          "deadline and memory checks do not apply";
  } else {
    md << duration << " s of sim time at time scale " << o.time_scale << " (seed " << sc.seed
       << "). Deadline-miss rate " << Fmt("%.5f", miss_rate) << " (" << overruns << " of "
       << ticks + overruns << " ticks), unintended losses " << gaps << ", processes died " << died
       << ", worst memory growth " << Fmt("%.0f", growth_wall) << " kB/h (" << worst_growth_name
       << ")";
  }
  md << ".\n\n| phase | from (s) | to (s) | worst pair RMS (m) | worst pair max (m) | recovery "
        "(s) |\n"
     << "|---|---|---|---|---|---|\n";
  for (const PhaseResult& r : results) {
    md << "| " << r.phase.profile << " | " << r.phase.start_s << " | " << r.phase.end_s << " | "
       << Fmt("%.3f", r.worst_pair_rms_m) << " | " << Fmt("%.3f", r.worst_pair_max_m) << " | "
       << (r.phase.degraded ? (r.recovery_s ? Fmt("%.1f", *r.recovery_s) : "never") : "") << " |\n";
  }
  if (!fails.empty()) {
    md << "\n## Failures\n\n";
    for (const auto& f : fails) md << "* " << f << "\n";
  }
  std::ofstream(dir + "/soak_report.md") << md.str();
  ReportOptions rep;
  rep.run_dir = dir;
  RunReport(rep);
  std::printf("%s", md.str().c_str());
  std::printf("\nsoak report: %s/soak_report.md, %s/report.html\n", dir.c_str(), dir.c_str());
  return fails.empty() ? kExitOk : kExitRunFailed;
}

}  // namespace auvsim::cli
