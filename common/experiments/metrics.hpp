// Formation metrics (docs/design.md "Metrics"), computed the same way for every run:
//   leader tracking error  e_gl(t) = eta1_gl - eta1_gld(t)
//   pair error             e_i(t)  = eta1_fi - eta1_l(i) - d_i   (leader at the same instant)
//   shape error            eta1_fi - eta1_gl - D_i               (D_i: offsets along the chain)
// Summaries exclude t < transient_s.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "common/base/run_record.hpp"
#include "common/model/scenario.hpp"

namespace auvsim {

/// Statistics of one error-norm time series.
struct ErrorStats {
  double rms = 0.0, p95 = 0.0, max = 0.0, mean = 0.0, final = 0.0;
  std::optional<double> settle_time_s;  // first t after which |e| stays below the threshold
  double within_tolerance = 0.0;        // fraction of the window with |e| <= tolerance
  Vec3 mean_vector = Vec3::Zero();      // mean error vector over the window (NED)
  std::size_t samples = 0;
};

struct VehicleMetrics {
  int id = 0;
  std::optional<int> leader;
  Vec3 offset_m = Vec3::Zero();
  Vec3 offset_to_global_leader_m = Vec3::Zero();
  double mean_u_mps = 0.0;       // mean surge speed over the window
  std::string travel;            // "forward" or "tail_first" (the sign of u)
  ErrorStats tracking;           // global leader: e_gl; follower: pair error e_i
  ErrorStats shape;              // followers: shape error against the global leader
  double mean_info_age_s = 0.0;  // followers, sampled links
  double max_info_age_s = 0.0;
};

struct RunMetrics {
  std::vector<VehicleMetrics> vehicles;  // scenario order
  double worst_pair_rms = 0.0;
  double worst_pair_max = 0.0;
  int worst_pair_id = 0;
  double shape_rms = 0.0;  // RMS over followers and window of the shape error norm
  double shape_max = 0.0;
  double leader_rms = 0.0;
  // The one verdict (FormationHolds): no divergence, worst pair max after the transient below
  // metrics.hold_limit_m. Written as `converged` everywhere (summary.json, sweeps, soak).
  bool converged = false;
  bool settled = false;  // every pair error settled below settle_threshold_m (a diagnostic)
};

/// "The formation holds": the run did not diverge, and the worst pair error max over
/// t >= metrics.transient_s is finite and below metrics.hold_limit_m. The single criterion
/// behind every `converged` of summary.json, sweeps, soak and the design search.
bool FormationHolds(bool diverged, double worst_pair_max_m, const MetricsSpec& spec);
/// The criterion in words, for command output and summary.json.
std::string HoldCriterionText(const MetricsSpec& spec);

/// Error vector series: for vehicle index i, the pair (or leader) error at every sample.
std::vector<Vec3> PairErrorSeries(const Scenario& sc, const RunRecord& rec, std::size_t i);
std::vector<Vec3> ShapeErrorSeries(const Scenario& sc, const RunRecord& rec, std::size_t i);

ErrorStats Summarise(const std::vector<double>& t, const std::vector<Vec3>& e,
                     const std::vector<bool>& valid, const MetricsSpec& spec);

RunMetrics ComputeMetrics(const Scenario& sc, const RunRecord& rec);

}  // namespace auvsim
