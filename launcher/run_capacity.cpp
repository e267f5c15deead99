#include "launcher/run_capacity.hpp"

#include <algorithm>
#include <cstdio>

namespace auvsim::cli {
namespace {

// The cost model, in fractions of one core of this 2-core machine. A process's CPU is an idle
// participant, plus a cost per wake-up of its loop, plus a cost per DDS sample it sends or
// receives. From the middleware floor (bench/dds_floor: a bare Fast DDS process pair with the
// project's QoS over shared memory, 100 Hz loop; `deploy/bench.sh floor`, docs/benchmarks.md),
// 40 s each under a load average of 7-8 from other jobs: the floor's agent side used 0.73 % /
// 0.99 % / 3.98 % of a core at 1 / 10 / 100 samples/s out and in (truth 1 / 10 / 10 Hz),
// i.e. 1.66e-4 of a core per sample/s between 10 and 100; an idle participant is 0.2 % (bare Fast
// DDS pair, issue notes), the rest of the intercept the loop.
constexpr double kIdleCore = 0.002;         // an idle participant (discovery, timers)
constexpr double kPerWakeupCore = 4.8e-5;   // one loop wake-up per second
constexpr double kPerSampleCore = 1.66e-4;  // one sample sent or received per second (agent)
// The agent against the floor side by side at the same rates: 1.07x / 0.98x / 1.02x at 1 / 10
// / 100 samples/s (docs/benchmarks.md).
constexpr double kAgentOverFloor = 1.0;
// The link emulator and the monitor take many samples per wake-up of their listener threads:
// the emulator used 6.27 s over 30 s for 2 300 positions in, 2 300 deliveries out and 240
// truth samples per second (24 agents at 100 Hz, docs/benchmarks.md): 4.1e-5 per sample/s.
constexpr double kRelayPerSampleCore = 4.1e-5;
// The share of the cores a run may use before the agents' wake-ups come late enough to miss
// deadlines: 24 agents at 100 Hz (about 1 core busy) missed 0.09 %, 48 agents (1.9 cores)
// missed 3.6 % (docs/benchmarks.md).
constexpr double kUsableShare = 0.75;
// The shared medium's cost per emission grows with the nodes that hear it: 1.2 / 14.2 / 106 us
// per emission at 6 / 50 / 250 nodes (bench/medium_bench, docs/medium/README.md), about
// 0.42 us per node. Counted as if every position sample became a frame (an upper bound: a MAC
// sends fewer).
constexpr double kMediumPerEmissionNodeCore = 0.42e-6;

}  // namespace

CapacityEstimate EstimateCapacity(const Scenario& sc, double time_scale, unsigned cores,
                                  bool shared_medium) {
  CapacityEstimate e;
  const double rate = sc.communication.rate_hz * time_scale;  // per wall second
  const double truth = sc.monitor_hz * time_scale;
  const double ticks = time_scale / sc.step_s;
  double relayed = 0.0;  // deliveries the emulator sends per wall second
  double sent = 0.0;     // positions it takes in per wall second
  for (const VehicleSpec& v : sc.vehicles) {
    const bool leads = std::any_of(sc.vehicles.begin(), sc.vehicles.end(),
                                   [&](const VehicleSpec& f) { return f.leader == v.id; });
    const bool sends = leads || shared_medium;
    const double samples = truth + (sends ? rate : 0.0) + (v.leader ? rate : 0.0);
    e.agents_cores +=
        kAgentOverFloor * (kIdleCore + kPerWakeupCore * ticks + kPerSampleCore * samples);
    if (v.leader) relayed += rate;
    if (sends) sent += rate;
    e.samples_per_s += samples;
    e.wakeups_per_s += ticks;
  }
  const double n = static_cast<double>(sc.vehicles.size());
  // The emulator takes each position and truth sample and sends each delivery (over pipes as
  // many in as out: counted as the deliveries twice, as calibrated); the monitor takes every
  // truth sample. On a shared medium every position is a frame heard by every other node.
  const double in = shared_medium ? sent : relayed;
  e.relay_cores = 2.0 * kIdleCore + kRelayPerSampleCore * (relayed + in + 2.0 * n * truth);
  if (shared_medium) e.relay_cores += kMediumPerEmissionNodeCore * sent * (n - 1.0);
  e.demand_cores = e.agents_cores + e.relay_cores;
  e.budget_cores = kUsableShare * static_cast<double>(std::max(1u, cores));
  return e;
}

std::string CapacityWarning(const Scenario& sc, double time_scale, unsigned cores,
                            bool shared_medium) {
  const CapacityEstimate e = EstimateCapacity(sc, time_scale, cores, shared_medium);
  if (e.demand_cores <= e.budget_cores) return "";
  char text[640];
  std::snprintf(text, sizeof text,
                "warning: %zu agents at %g Hz exchange, %g Hz truth, %g Hz ticks and time scale "
                "%g need about %.2f cores of CPU (agents %.2f, emulator and monitor %.2f), more "
                "than the %.2f this machine's %u core(s) carry without late ticks (the "
                "middleware floor, docs/benchmarks.md): expect deadline misses; fewer agents, "
                "lower rates or a smaller time scale fit",
                sc.vehicles.size(), sc.communication.rate_hz, sc.monitor_hz, 1.0 / sc.step_s,
                time_scale, e.demand_cores, e.agents_cores, e.relay_cores, e.budget_cores,
                std::max(1u, cores));
  return text;
}

}  // namespace auvsim::cli
