// Soak-test judgement (pure): a long run is split into phases by its link schedule, each phase
// is summarised (formation RMS / max of the worst pair), recovery after each degraded phase is
// timed, and the whole is judged against thresholds.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "common/run_record.hpp"
#include "common/scenario.hpp"

namespace auvsim {

struct SoakPhase {
  double start_s = 0.0;
  double end_s = 0.0;
  std::string profile;  // "baseline" for the scenario's own profile
  bool degraded = false;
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

/// Expands a cycle schedule into phases covering [0, duration): a baseline phase first, then
/// the cycle repeated (steps whose profile is "baseline" or the scenario's own are baseline).
std::vector<SoakPhase> ExpandSchedule(const SoakSchedule& s, double duration_s,
                                      const std::string& base_profile);

/// Per-phase formation statistics. Recovery after a degraded phase: the first time after its
/// end at which the worst pair error is back within max(settle threshold, 1.25 x the
/// first baseline phase's RMS) and stays there for 5 s. A baseline phase that follows a
/// degraded one is measured from that recovery on; the start-up transient is excluded.
std::vector<PhaseResult> EvaluatePhases(const Scenario& sc, const RunRecord& rec,
                                        const std::vector<SoakPhase>& phases);

}  // namespace auvsim
