// Online formation metrics for the live status line (no DDS, no clock): docs/design.md "Metrics".
//   leader error  |eta1_gl - eta1_gld|   from the leader's own p_desired
//   pair error    |eta1_f - eta1_l - d|  with the leader's truth sample nearest in time
// The final summaries come from common/metrics.hpp over the whole recording.
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <utility>

#include "common/scenario.hpp"
#include "idl/bridge/samples.hpp"

namespace auvsim {

struct FormationStatus {
  double t = 0.0;                    // newest truth time seen (sim s)
  std::optional<double> leader_err;  // m
  std::optional<double> worst_pair;  // m
  int worst_pair_id = 0;
  std::optional<double> delivery;     // delivered / sent over all links, 0..1
  std::uint64_t overruns = 0;         // sum over vehicles
  std::uint64_t unintended_gaps = 0;  // sum over links
  std::uint64_t truth_gaps = 0;       // truth samples missing (by monitor period)
};

class FormationTracker {
 public:
  /// monitor_hz: the truth rate, for matching leader samples (within one period) and gaps.
  FormationTracker(const Scenario& scenario, double monitor_hz);

  /// Returns the number of truth samples that seem to be missing before this one.
  std::uint64_t Add(const VehicleTruth& v);
  void Add(const LinkStatsSample& s);
  [[nodiscard]] FormationStatus Status() const;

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
};

}  // namespace auvsim
