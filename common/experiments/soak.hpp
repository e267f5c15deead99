// Soak-test judgement (pure): a long run is split into phases by its link schedule, each phase
// is summarised (formation RMS / max of the worst pair), recovery after each degraded phase is
// timed, and the whole is judged against thresholds.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "common/base/run_record.hpp"
#include "common/model/scenario.hpp"

namespace auvsim {

struct SoakPhase {
  double start_s = 0.0;
  double end_s = 0.0;
  std::string profile;  // "baseline" for the scenario's own profile
  bool degraded = false;
  std::string links;  // the degraded links ("1-2, 2-3"); empty: all (a soak schedule)
};

/// A repeating cycle of link profiles applied to all links, from `start_s` on.
struct SoakSchedule {
  double start_s = 60.0;
  struct Step {
    std::string profile;  // a profile name or path
    double duration_s = 0.0;
  };
  std::vector<Step> cycle;
};

struct SoakThresholds {
  std::map<std::string, double> phase_rms_m{{"default", 2.0}};  // per profile, or "default"
  std::map<std::string, double> phase_max_m{{"default", 5.0}};
  double recovery_time_s = 60.0;
  std::uint64_t unintended_losses = 0;
  double deadline_miss_rate = 0.001;
  int processes_died = 0;
  double memory_growth_kb_per_hour = 16384.0;
  [[nodiscard]] double Rms(const std::string& p) const;
  [[nodiscard]] double Max(const std::string& p) const;
};

struct PhaseResult {
  SoakPhase phase;
  double worst_pair_rms_m = 0.0;
  double worst_pair_max_m = 0.0;
  std::size_t samples = 0;
  std::optional<double> recovery_s;  // degraded phases: time after the end until recovered
  bool recovered = true;
};

/// Loads a soak schedule file (deploy/schedules/*.yaml): `start_s` (>= 0, default 60) and
/// `cycle`, a non-empty list of {profile, duration_s > 0}. Loads a thresholds file
/// (deploy/thresholds/*.yaml): the keys of SoakThresholds, `phase_rms_m` / `phase_max_m` as
/// {default: m, <profile>: m}. Both read with the strict reader (common/base/yaml_reader.hpp) and
/// throw ConfigError holding every problem, each with file, line and key path.
SoakSchedule LoadSoakSchedule(const std::string& path);
SoakThresholds LoadSoakThresholds(const std::string& path);

/// Expands a cycle schedule into phases covering [0, duration): a baseline phase first, then
/// the cycle repeated (steps whose profile is "baseline" or the scenario's own are baseline).
std::vector<SoakPhase> ExpandSchedule(const SoakSchedule& s, double duration_s,
                                      const std::string& base_profile);

/// The phases of a run from its link_profile events (RunEvent): a degraded phase while some
/// link runs another profile than the one it started with, baseline phases in between,
/// together covering [0, t_end). Degraded stretches of several links that overlap are one
/// phase (their profiles and links listed, comma-separated).
std::vector<SoakPhase> PhasesFromEvents(const std::vector<RunEvent>& events, double t_end);

/// Per-phase formation statistics. Recovery after a degraded phase: the first time after its
/// end at which the worst pair error is back within max(settle threshold, 1.25 x the
/// first baseline phase's RMS) and stays there for 5 s. A baseline phase that follows a
/// degraded one is measured from that recovery on; the start-up transient is excluded.
std::vector<PhaseResult> EvaluatePhases(const Scenario& sc, const RunRecord& rec,
                                        const std::vector<SoakPhase>& phases);

/// What a distributed soak measured besides its recording (from summary.json and the agents'
/// stats files). An in-process soak leaves it empty: those checks then pass trivially.
struct SoakRunFacts {
  std::uint64_t unintended_losses = 0;           // the links' unintended gaps, summed
  std::vector<std::string> dead_processes;       // "<name> <status>" of every process that failed
  double worst_memory_growth_kb_per_hour = 0.0;  // per hour of wall time
  std::string worst_memory_growth_process;
  std::uint64_t ticks = 0;     // over all agents
  std::uint64_t overruns = 0;  // deadline misses, over all agents
  bool run_failed = false;     // the run's own exit status was not ok
};

struct SoakVerdict {
  std::vector<PhaseResult> phases;
  std::vector<std::string> failures;  // one line per threshold missed; empty: pass
  double deadline_miss_rate = 0.0;    // overruns / (ticks + overruns)
  [[nodiscard]] bool pass() const { return failures.empty(); }
};

/// Judges a soak of sc.duration_s: every phase's worst pair RMS and max against the
/// thresholds of its profile, every phase outside degradations against FormationHolds, every
/// degraded phase's recovery time (unless it ends within recovery_time_s of the end of the run),
/// unintended losses, processes that died, memory growth, the deadline-miss rate, and the run's own
/// failure (divergence).
SoakVerdict JudgeSoak(const Scenario& sc, const RunRecord& rec,
                      const std::vector<SoakPhase>& phases, const SoakThresholds& thresholds,
                      const SoakRunFacts& facts);

}  // namespace auvsim
