#include "common/experiments/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <sstream>

#include "common/model/formation.hpp"

namespace auvsim {
namespace {

std::vector<bool> Validity(const RunRecord& rec, std::size_t i, int other) {
  std::vector<bool> ok(rec.t.size());
  for (std::size_t k = 0; k < rec.t.size(); ++k) {
    ok[k] =
        rec.rows[k][i].valid && (other < 0 || rec.rows[k][static_cast<std::size_t>(other)].valid);
  }
  return ok;
}

}  // namespace

std::vector<Vec3> PairErrorSeries(const Scenario& sc, const RunRecord& rec, std::size_t i) {
  const VehicleSpec* spec = sc.Find(rec.ids[i]);
  std::vector<Vec3> e(rec.t.size(), Vec3::Zero());
  if (spec == nullptr) return e;
  const int li = spec->leader ? rec.IndexOf(*spec->leader) : -1;
  for (std::size_t k = 0; k < rec.t.size(); ++k) {
    const TruthRow& r = rec.rows[k][i];
    if (li < 0) {
      e[k] = r.p_N - r.p_desired;  // e_gl = eta1_gl - eta1_gld(t)
    } else {
      e[k] = r.p_N - rec.rows[k][static_cast<std::size_t>(li)].p_N - spec->offset_m;
    }
  }
  return e;
}

std::vector<Vec3> ShapeErrorSeries(const Scenario& sc, const RunRecord& rec, std::size_t i) {
  const int gi = rec.IndexOf(sc.GlobalLeader().id);
  const Vec3 D = Formation(sc).OffsetToGlobalLeader(rec.ids[i]);
  std::vector<Vec3> e(rec.t.size(), Vec3::Zero());
  if (gi < 0) return e;
  for (std::size_t k = 0; k < rec.t.size(); ++k) {
    e[k] = rec.rows[k][i].p_N - rec.rows[k][static_cast<std::size_t>(gi)].p_N - D;
  }
  return e;
}

ErrorStats Summarise(const std::vector<double>& t, const std::vector<Vec3>& e,
                     const std::vector<bool>& valid, const MetricsSpec& spec) {
  ErrorStats s;
  std::vector<double> norms;
  double sum_sq = 0.0, sum = 0.0;
  std::size_t within = 0;
  std::optional<double> last_above;
  bool any = false;
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (!valid[k]) continue;
    const double n = e[k].norm();
    if (!std::isfinite(n) || n > spec.settle_threshold_m) last_above = t[k];
    any = true;
    s.final = n;
    if (t[k] < spec.transient_s) continue;
    norms.push_back(n);
    sum_sq += n * n;
    sum += n;
    s.mean_vector += e[k];
    if (n <= spec.tolerance_m) ++within;
  }
  if (any) {
    if (!last_above) {
      s.settle_time_s = 0.0;
    } else if (*last_above < t.back() - std::max(1.0, 0.05 * (t.back() - t.front()))) {
      // settled, and stayed settled for a meaningful stretch at the end of the run
      // settled at the first sample after the last excursion
      for (std::size_t k = 0; k < t.size(); ++k) {
        if (t[k] > *last_above) {
          s.settle_time_s = t[k];
          break;
        }
      }
    }
  }
  s.samples = norms.size();
  if (norms.empty()) return s;
  const auto count = static_cast<double>(norms.size());
  s.rms = std::sqrt(sum_sq / count);
  s.mean = sum / count;
  s.mean_vector /= count;
  s.within_tolerance = static_cast<double>(within) / count;
  s.max = *std::max_element(norms.begin(), norms.end());
  const auto idx =
      std::min(static_cast<std::size_t>(std::ceil(0.95 * count)) - 1, norms.size() - 1);
  // The element a sort would put at idx, without sorting the rest (linear instead of
  // n log n). A NaN (a diverged run) has no place in an order, so there the sort decides, as
  // it always did.
  if (std::any_of(norms.begin(), norms.end(), [](double n) { return std::isnan(n); })) {
    std::sort(norms.begin(), norms.end());
  } else {
    std::nth_element(norms.begin(), norms.begin() + static_cast<std::ptrdiff_t>(idx), norms.end());
  }
  s.p95 = norms[idx];
  return s;
}

RunMetrics ComputeMetrics(const Scenario& sc, const RunRecord& rec) {
  RunMetrics m;
  const Formation formation(sc);
  m.settled = !rec.diverged;
  double shape_sq = 0.0;
  std::size_t shape_n = 0;
  for (std::size_t i = 0; i < rec.ids.size(); ++i) {
    const VehicleSpec* spec = sc.Find(rec.ids[i]);
    if (spec == nullptr) continue;
    VehicleMetrics vm;
    vm.id = spec->id;
    vm.leader = spec->leader;
    vm.offset_m = spec->offset_m;
    vm.offset_to_global_leader_m = formation.OffsetToGlobalLeader(spec->id);
    const int li = spec->leader ? rec.IndexOf(*spec->leader) : -1;
    const std::vector<bool> valid = Validity(rec, i, li);
    vm.tracking = Summarise(rec.t, PairErrorSeries(sc, rec, i), valid, sc.metrics);
    double su = 0.0, age_sum = 0.0, age_max = 0.0;
    std::size_t nu = 0;
    for (std::size_t k = 0; k < rec.t.size(); ++k) {
      if (!rec.rows[k][i].valid || rec.t[k] < sc.metrics.transient_s) continue;
      su += rec.rows[k][i].nu(0);
      age_sum += rec.rows[k][i].info_age_s;
      age_max = std::max(age_max, rec.rows[k][i].info_age_s);
      ++nu;
    }
    if (nu > 0) {
      vm.mean_u_mps = su / static_cast<double>(nu);
      vm.mean_info_age_s = age_sum / static_cast<double>(nu);
      vm.max_info_age_s = age_max;
    }
    vm.travel = vm.mean_u_mps >= 0.0 ? "forward" : "tail_first";
    if (spec->leader) {
      const int gi = rec.IndexOf(sc.GlobalLeader().id);
      vm.shape = Summarise(rec.t, ShapeErrorSeries(sc, rec, i), Validity(rec, i, gi), sc.metrics);
      shape_sq += vm.shape.rms * vm.shape.rms * static_cast<double>(vm.shape.samples);
      shape_n += vm.shape.samples;
      m.shape_max = std::max(m.shape_max, vm.shape.max);
      if (vm.tracking.rms >= m.worst_pair_rms) {
        m.worst_pair_rms = vm.tracking.rms;
        m.worst_pair_id = vm.id;
      }
      m.worst_pair_max = std::max(m.worst_pair_max, vm.tracking.max);
      if (!vm.tracking.settle_time_s) m.settled = false;
    } else {
      m.leader_rms = vm.tracking.rms;
    }
    m.vehicles.push_back(vm);
  }
  if (shape_n > 0) m.shape_rms = std::sqrt(shape_sq / static_cast<double>(shape_n));
  m.converged = FormationHolds(rec.diverged, m.worst_pair_max, sc.metrics);
  return m;
}

bool FormationHolds(bool diverged, double worst_pair_max_m, const MetricsSpec& spec) {
  return !diverged && std::isfinite(worst_pair_max_m) && worst_pair_max_m < spec.hold_limit_m;
}

std::string HoldCriterionText(const MetricsSpec& spec) {
  std::ostringstream o;
  o << "the formation holds: not diverged and worst pair error max < " << spec.hold_limit_m
    << " m over t >= " << spec.transient_s << " s";
  return o.str();
}

}  // namespace auvsim
