#include "common/experiments/scale_scenario.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "common/model/formation.hpp"

namespace auvsim {
namespace {

void Require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

}  // namespace

Scenario MakeScaleScenario(const ScaleSpec& spec, const VehicleParams& vehicle) {
  Require(spec.vehicles >= 1 && spec.vehicles <= kMaxVehicleId,
          "vehicles: must be in 1.." + std::to_string(kMaxVehicleId));
  Require(spec.branching >= 1, "branching: must be >= 1");
  Require(std::isfinite(spec.spacing_m) && spec.spacing_m > 0.0, "spacing_m: must be > 0");
  Require(std::isfinite(spec.duration_s) && spec.duration_s > 0.0, "duration_s: must be > 0");
  Require(std::isfinite(spec.jitter_m) && spec.jitter_m >= 0.0, "jitter_m: must be >= 0");
  Scenario s;
  s.name = "scale_" + std::to_string(spec.vehicles);
  s.duration_s = spec.duration_s;
  s.step_s = 0.01;
  // Rates are checked by the loader against the step (a file that does not load is refused).
  s.monitor_hz = spec.truth_hz;
  // A distributed run's trajectory.csv has a vehicle at a row only where its truth came in:
  // no faster than truth, so no row has empty cells, in-process sampled the same.
  s.record_hz = std::min(10.0, spec.truth_hz);
  // Summaries after the transient (30 s, as the paper scenario), or the second half of a
  // shorter run.
  s.metrics.transient_s = std::min(s.metrics.transient_s, 0.5 * spec.duration_s);
  // The controller lags its place by 0.69 m on an ideal link (12 vehicles, star, seed 1): a
  // settle threshold of 1 m is one it can meet; the verdict is metrics.hold_limit_m (2 m).
  s.metrics.settle_threshold_m = 1.0;
  s.vehicle = vehicle;
  s.leader_trajectory.type = TrajectorySpec::Type::kLine;  // eq. (36), as the paper scenario
  s.leader_trajectory.origin_m = Vec3(0.0, 0.0, 5.0);
  s.leader_trajectory.velocity_mps = Vec3(1.0, 0.5, 0.0);
  s.communication.mode = CommunicationSpec::Mode::kSampled;
  s.communication.rate_hz = spec.exchange_hz;
  s.communication.link_profile = "ideal";
  // Grid: vehicle k (0-based, 0 = the leader) in row k / columns (rows behind the leader,
  // -x) and column k % columns, columns alternating right and left of the leader's (+y, -y).
  const int columns = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(spec.vehicles))));
  const auto place = [&](int k) {
    const int row = k / columns;
    const int col = k % columns;
    const int across = (col + 1) / 2 * (col % 2 == 1 ? 1 : -1);
    return Vec3(-spec.spacing_m * row, spec.spacing_m * across, 0.0);
  };
  for (int k = 0; k < spec.vehicles; ++k) {
    VehicleSpec v;
    v.id = k + 1;
    // rho = [-delta, 0, 0] (prism_forward.yaml): the vehicles travel forward.
    v.tracking.rho_x_m = -0.1;
    v.initial.position_m = place(k);
    if (k > 0) {
      const int parent = (k - 1) / spec.branching;
      v.leader = parent + 1;
      v.offset_m = place(k) - place(parent);
      const double a = 2.399963 * k;  // golden angle: displacements spread around the circle
      v.initial.position_m += spec.jitter_m * Vec3(std::cos(a), std::sin(a), 0.0);
    }
    s.vehicles.push_back(v);
  }
  return s;
}

}  // namespace auvsim
