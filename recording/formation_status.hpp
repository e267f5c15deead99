// Online formation metrics for the live status line (no DDS, no clock): docs/design.md "Metrics".
//   leader error  |eta1_gl - eta1_gld|   from the leader's own p_desired
//   pair error    |eta1_f - eta1_l - d|  with the leader's truth sample nearest in time
// The final summaries come from common/experiments/metrics.hpp over the whole recording.
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <utility>

#include "common/base/messages.hpp"
#include "common/model/scenario.hpp"

namespace auvsim {

struct FormationStatus {
  double t = 0.0;                    // newest truth time seen (sim s)
  std::optional<double> leader_err;  // m
  std::optional<double> worst_pair;  // m
  int worst_pair_id = 0;
  std::optional<double> delivery;   // delivered / sent over all links, 0..1
  std::uint64_t overruns = 0;       // sum over vehicles
  std::uint64_t ticks = 0;          // sum over vehicles (ticks run on time)
  std::optional<double> miss_rate;  // overruns / (ticks + overruns), over all vehicles
  int slowest_id = 0;               // the vehicle with the highest miss rate (0: none missed)
  double slowest_miss_rate = 0.0;
  std::uint64_t unintended_gaps = 0;  // sum over links
  std::uint64_t truth_gaps = 0;       // truth samples missing (by monitor period)
};

/// The truth samples one vehicle's recording misses (by the monitor period), summarised.
struct TruthGapSummary {
  std::uint64_t missing = 0;  // samples missing in all
  std::uint64_t gaps = 0;     // runs of missing samples
  double first_t = 0.0;       // sim time of the sample after the first gap (s)
  double longest_s = 0.0;     // longest time between two samples received (s)
};

/// Deadline-miss rate of a vehicle's loop: missed / (on time + missed); 0 before any tick.
double MissRate(std::uint64_t ticks, std::uint64_t overruns);

class FormationTracker {
 public:
  /// monitor_hz: the truth rate, for matching leader samples (within one period) and gaps.
  FormationTracker(const Scenario& scenario, double monitor_hz);

  /// Returns the number of truth samples that seem to be missing before this one.
  std::uint64_t Add(const VehicleTruth& v);
  void Add(const LinkStatsSample& s);
  [[nodiscard]] FormationStatus Status() const;
  /// Per vehicle with at least one gap.
  [[nodiscard]] const std::map<int, TruthGapSummary>& truth_gaps() const { return gaps_; }

 private:
  struct Track {
    std::deque<std::pair<double, Vec3>> history;  // (t, eta1), newest last, bounded
    std::optional<VehicleTruth> latest;
  };
  [[nodiscard]] std::optional<Vec3> PositionAt(int id, double t) const;

  const Scenario& scenario_;
  double period_;
  std::map<int, Track> tracks_;
  std::map<std::pair<int, int>, LinkStatsSample> links_;
  std::uint64_t truth_gaps_ = 0;
  std::map<int, TruthGapSummary> gaps_;
};

}  // namespace auvsim
