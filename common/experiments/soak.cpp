#include "common/experiments/soak.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <utility>

#include "common/experiments/metrics.hpp"

namespace auvsim {

double SoakThresholds::Rms(const std::string& p) const {
  const auto it = phase_rms_m.find(p);
  return it != phase_rms_m.end() ? it->second : phase_rms_m.at("default");
}

double SoakThresholds::Max(const std::string& p) const {
  const auto it = phase_max_m.find(p);
  return it != phase_max_m.end() ? it->second : phase_max_m.at("default");
}

std::vector<SoakPhase> ExpandSchedule(const SoakSchedule& s, double duration_s,
                                      const std::string& base_profile) {
  std::vector<SoakPhase> phases;
  const auto add = [&](double a, double b, const std::string& profile) {
    if (b <= a) return;
    const bool baseline = profile == "baseline" || profile == base_profile;
    const std::string name = baseline ? "baseline" : profile;
    if (!phases.empty() && phases.back().profile == name) {
      phases.back().end_s = b;  // merge consecutive baseline steps
      return;
    }
    phases.push_back({a, b, name, !baseline, ""});
  };
  double t = std::min(s.start_s, duration_s);
  add(0.0, t, "baseline");
  double cycle_len = 0.0;
  for (const auto& st : s.cycle) cycle_len += st.duration_s;
  if (cycle_len <= 0.0) {
    add(t, duration_s, "baseline");
    return phases;
  }
  while (t < duration_s) {
    for (const auto& st : s.cycle) {
      const double end = std::min(duration_s, t + st.duration_s);
      add(t, end, st.profile);
      t = end;
      if (t >= duration_s) break;
    }
  }
  return phases;
}

namespace {

/// A stretch of one link on another profile than its first.
struct Stretch {
  double start_s;
  double end_s;
  std::string profile;
  std::string link;
};

std::vector<Stretch> DegradedStretches(const std::vector<RunEvent>& events, double t_end) {
  std::vector<const RunEvent*> switches;
  for (const RunEvent& e : events) {
    if (e.kind == "link_profile" && !e.link.empty()) switches.push_back(&e);
  }
  std::stable_sort(switches.begin(), switches.end(),
                   [](const RunEvent* a, const RunEvent* b) { return a->t < b->t; });
  std::map<std::string, std::string> first;                    // link -> its first profile
  std::map<std::string, std::pair<double, std::string>> open;  // link -> (start, profile)
  std::vector<Stretch> out;
  for (const RunEvent* e : switches) {
    const std::string& base = first.try_emplace(e->link, e->from).first->second;
    if (const auto it = open.find(e->link); it != open.end()) {
      out.push_back({it->second.first, e->t, it->second.second, e->link});
      open.erase(it);
    }
    if (e->to != base) open[e->link] = {e->t, e->to};
  }
  for (const auto& [link, o] : open) out.push_back({o.first, t_end, o.second, link});
  std::stable_sort(out.begin(), out.end(),
                   [](const Stretch& a, const Stretch& b) { return a.start_s < b.start_s; });
  return out;
}

void AddToList(std::string& list, const std::string& item) {
  if (list.empty()) {
    list = item;
  } else if ((", " + list + ", ").find(", " + item + ", ") == std::string::npos) {
    list += ", " + item;
  }
}

}  // namespace

std::vector<SoakPhase> PhasesFromEvents(const std::vector<RunEvent>& events, double t_end) {
  std::vector<SoakPhase> phases;
  double t = 0.0;
  for (const Stretch& s : DegradedStretches(events, t_end)) {
    const double a = std::clamp(s.start_s, 0.0, t_end);
    const double b = std::min(s.end_s, t_end);
    if (b <= a) continue;
    if (!phases.empty() && phases.back().degraded && a < phases.back().end_s) {
      SoakPhase& p = phases.back();  // overlaps the previous degradation: one phase
      p.end_s = std::max(p.end_s, b);
      AddToList(p.profile, s.profile);
      AddToList(p.links, s.link);
      t = p.end_s;
      continue;
    }
    if (a > t) phases.push_back({t, a, "baseline", false, ""});
    phases.push_back({a, b, s.profile, true, s.link});
    t = b;
  }
  if (t < t_end) phases.push_back({t, t_end, "baseline", false, ""});
  return phases;
}

std::vector<PhaseResult> EvaluatePhases(const Scenario& sc, const RunRecord& rec,
                                        const std::vector<SoakPhase>& phases) {
  // Worst pair error norm at every recorded sample.
  std::vector<double> worst(rec.t.size(), 0.0);
  std::vector<bool> valid(rec.t.size(), false);
  for (std::size_t i = 0; i < rec.ids.size(); ++i) {
    const VehicleSpec* v = sc.Find(rec.ids[i]);
    if (v == nullptr || !v->leader) continue;
    const int li = rec.IndexOf(*v->leader);
    const std::vector<Vec3> e = PairErrorSeries(sc, rec, i);
    for (std::size_t k = 0; k < rec.t.size(); ++k) {
      if (!rec.rows[k][i].valid || li < 0 || !rec.rows[k][static_cast<std::size_t>(li)].valid) {
        continue;
      }
      worst[k] = std::max(worst[k], e[k].norm());
      valid[k] = true;
    }
  }
  std::vector<PhaseResult> out;
  for (const SoakPhase& ph : phases) {
    PhaseResult r;
    r.phase = ph;
    out.push_back(r);
  }
  const auto stats = [&](PhaseResult& r, double from) {
    double sq = 0.0;
    r.samples = 0;
    r.worst_pair_max_m = 0.0;
    for (std::size_t k = 0; k < rec.t.size(); ++k) {
      const double t = rec.t[k];
      if (!valid[k] || t < from || t >= r.phase.end_s || t < sc.metrics.transient_s) continue;
      sq += worst[k] * worst[k];
      r.worst_pair_max_m = std::max(r.worst_pair_max_m, worst[k]);
      ++r.samples;
    }
    r.worst_pair_rms_m = r.samples > 0 ? std::sqrt(sq / static_cast<double>(r.samples)) : 0.0;
  };
  // The reference level: the first baseline phase (before any degradation).
  double baseline_rms = -1.0;
  for (PhaseResult& r : out) {
    if (r.phase.degraded) break;
    stats(r, r.phase.start_s);
    if (r.samples > 0) baseline_rms = r.worst_pair_rms_m;
  }
  const double level = std::max(sc.metrics.settle_threshold_m, 1.25 * std::max(0.0, baseline_rms));
  const double hold_s = 5.0;
  for (PhaseResult& r : out) {
    if (!r.phase.degraded) continue;
    r.recovered = false;
    std::optional<double> below_since;
    for (std::size_t k = 0; k < rec.t.size(); ++k) {
      const double t = rec.t[k];
      if (t < r.phase.end_s || !valid[k]) continue;
      if (worst[k] <= level) {
        if (!below_since) below_since = t;
        if (t - *below_since >= hold_s) {
          r.recovery_s = *below_since - r.phase.end_s;
          r.recovered = true;
          break;
        }
      } else {
        below_since.reset();
      }
    }
  }
  // Every phase's statistics; a baseline phase right after a degraded one is measured from
  // the moment the formation recovered (the recovery itself is judged by recovery_s).
  for (std::size_t i = 0; i < out.size(); ++i) {
    double from = out[i].phase.start_s;
    if (!out[i].phase.degraded && i > 0 && out[i - 1].phase.degraded) {
      from = out[i - 1].recovery_s ? out[i].phase.start_s + *out[i - 1].recovery_s
                                   : out[i].phase.end_s;
    }
    stats(out[i], from);
  }
  return out;
}

}  // namespace auvsim

namespace auvsim {
namespace {

void JudgePhase(const PhaseResult& r, const SoakThresholds& thr, double duration,
                std::vector<std::string>& fails) {
  const double rms_limit = thr.Rms(r.phase.profile), max_limit = thr.Max(r.phase.profile);
  const std::string name =
      fmt::format("{} [{:.0f}, {:.0f}) s", r.phase.profile, r.phase.start_s, r.phase.end_s);
  if (r.samples > 0 && r.worst_pair_rms_m > rms_limit) {
    fails.push_back(
        fmt::format("{}: worst pair RMS {:.2f} m > {:.2f}", name, r.worst_pair_rms_m, rms_limit));
  }
  if (r.samples > 0 && r.worst_pair_max_m > max_limit) {
    fails.push_back(
        fmt::format("{}: worst pair max {:.2f} m > {:.2f}", name, r.worst_pair_max_m, max_limit));
  }
  if (r.phase.degraded && r.phase.end_s < duration - thr.recovery_time_s &&
      (!r.recovered || !r.recovery_s || *r.recovery_s > thr.recovery_time_s)) {
    const std::string took = r.recovery_s ? fmt::format("{:.1f} s", *r.recovery_s) : "never";
    fails.push_back(fmt::format("{}: recovery {} > {:.0f} s", name, took, thr.recovery_time_s));
  }
}

}  // namespace

SoakVerdict JudgeSoak(const Scenario& sc, const RunRecord& rec,
                      const std::vector<SoakPhase>& phases, const SoakThresholds& thr,
                      const SoakRunFacts& facts) {
  SoakVerdict v;
  v.phases = EvaluatePhases(sc, rec, phases);
  for (const PhaseResult& r : v.phases) {
    JudgePhase(r, thr, sc.duration_s, v.failures);
    // Outside degradations the formation must hold, by the criterion of every run.
    if (!r.phase.degraded && r.samples > 0 &&
        !FormationHolds(rec.diverged, r.worst_pair_max_m, sc.metrics)) {
      v.failures.push_back(fmt::format("{} [{:.0f}, {:.0f}) s: the formation does not hold ({})",
                                       r.phase.profile, r.phase.start_s, r.phase.end_s,
                                       HoldCriterionText(sc.metrics)));
    }
  }
  if (facts.unintended_losses > thr.unintended_losses) {
    v.failures.push_back("unintended losses: " + std::to_string(facts.unintended_losses));
  }
  if (facts.dead_processes.size() > static_cast<std::size_t>(std::max(0, thr.processes_died))) {
    for (const std::string& p : facts.dead_processes) v.failures.push_back("process " + p);
  }
  if (facts.worst_memory_growth_kb_per_hour > thr.memory_growth_kb_per_hour) {
    v.failures.push_back(
        fmt::format("memory growth of {}: {:.0f} kB/h > {:.0f}", facts.worst_memory_growth_process,
                    facts.worst_memory_growth_kb_per_hour, thr.memory_growth_kb_per_hour));
  }
  const std::uint64_t all = facts.ticks + facts.overruns;
  v.deadline_miss_rate =
      all > 0 ? static_cast<double>(facts.overruns) / static_cast<double>(all) : 0.0;
  if (v.deadline_miss_rate > thr.deadline_miss_rate) {
    v.failures.push_back(fmt::format("deadline-miss rate {:.4f} > {:.4f}", v.deadline_miss_rate,
                                     thr.deadline_miss_rate));
  }
  if ((facts.run_failed || rec.diverged) && facts.dead_processes.empty()) {
    v.failures.push_back(rec.diverged ? "the run diverged: " + rec.failure
                                      : "the run itself failed (see summary.json)");
  }
  return v;
}

}  // namespace auvsim
