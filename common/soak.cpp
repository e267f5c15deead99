#include "common/soak.hpp"

#include <algorithm>
#include <cmath>

#include "common/metrics.hpp"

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
    phases.push_back({a, b, name, !baseline});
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
