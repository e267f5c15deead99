// Scaling scenarios: one global leader and N - 1 followers in a tree (each vehicle's leader is
// its parent in a complete `branching`-ary tree, in id order), laid out on a horizontal grid
// behind the leader. Each follower starts at its place in the formation (its chain of offsets
// from the leader's start) plus a small deterministic displacement, so nothing has to close a
// large gap at t = 0 and the run is valid in-process at any N. Pure: builds the structs;
// DumpScenario (config.hpp) writes them as a self-contained scenario file.
#pragma once

#include <string>

#include "common/model/scenario.hpp"
#include "common/model/vehicle_params.hpp"

namespace auvsim {

struct ScaleSpec {
  int vehicles = 48;           // N, the global leader included (1..kMaxVehicleId)
  int branching = 3;           // children per vehicle in the tree (depth ~ log_b N)
  double spacing_m = 8.0;      // grid pitch, along and across the track
  double exchange_hz = 100.0;  // communication.rate_hz (sampled)
  double truth_hz = 10.0;      // monitor_hz (distributed truth publication)
  double duration_s = 60.0;
  double jitter_m = 0.5;  // amplitude of the start displacement from the exact place
};

/// The scenario (name scale_<N>). Throws std::invalid_argument naming the bad field.
Scenario MakeScaleScenario(const ScaleSpec& spec, const VehicleParams& vehicle);

}  // namespace auvsim
