// Whether a distributed run fits this machine, before it starts: the CPU the requested agents,
// rates and time scale need, from the middleware floor this machine was measured at
// (bench/dds_floor, deploy/bench.sh floor; docs/benchmarks.md), against its cores.
#pragma once

#include <string>

#include "common/model/scenario.hpp"

namespace auvsim::cli {

/// The CPU a run needs, in cores (1.0: one core busy all the time), and the budget.
struct CapacityEstimate {
  double agents_cores = 0.0;   // every agent
  double relay_cores = 0.0;    // the link emulator and the formation monitor
  double demand_cores = 0.0;   // the sum
  double budget_cores = 0.0;   // kUsableShare of the machine's cores
  double samples_per_s = 0.0;  // DDS samples per wall second over all processes
  double wakeups_per_s = 0.0;  // agent ticks per wall second over all agents
};

/// What the run needs by the cost model in run_capacity.cpp (its constants and their source).
/// On a shared medium (`shared_medium`: the scenario's link profile has a `medium:` block)
/// every vehicle's modem transmits, also a vehicle that leads no one, and the emulator decides
/// each frame's fate at every other node.
CapacityEstimate EstimateCapacity(const Scenario& sc, double time_scale, unsigned cores,
                                  bool shared_medium = false);

/// The warning `auvsim run` prints before starting when the estimate exceeds the budget, or
/// "" when the run fits.
std::string CapacityWarning(const Scenario& sc, double time_scale, unsigned cores,
                            bool shared_medium = false);

}  // namespace auvsim::cli
