// Cost of one sample into the project's histogram (common/base/histogram.hpp): an agent adds two
// per tick (wake-up lateness and tick duration, agents/agent_node.cpp), a link one per delivery.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstddef>
#include <random>
#include <vector>

#include "common/base/histogram.hpp"

namespace {

/// Values spread log-uniformly over [10^lo, 10^hi] (seeded: the same values every run).
std::vector<double> LogUniform(double lo, double hi) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(lo, hi);
  std::vector<double> v(4096);
  for (double& x : v) x = std::pow(10.0, u(rng));
  return v;
}

template <class H>
void AddAll(benchmark::State& state, const std::vector<double>& values) {
  H h;
  std::size_t i = 0;
  for (auto _ : state) {
    h.Add(values[i]);
    i = (i + 1) & (values.size() - 1);
  }
  benchmark::DoNotOptimize(h.count());
  state.SetItemsProcessed(state.iterations());
}

// Wake-up lateness and tick times of an agent: 1 us .. 10 ms, inside TickHistogram's range.
void BM_TickHistogramAdd(benchmark::State& state) {
  AddAll<auvsim::TickHistogram>(state, LogUniform(-6.0, -2.0));
}
BENCHMARK(BM_TickHistogramAdd);

// Link delays over the whole of DelayHistogram's range and beyond both ends.
void BM_DelayHistogramAdd(benchmark::State& state) {
  AddAll<auvsim::DelayHistogram>(state, LogUniform(-5.0, 5.0));
}
BENCHMARK(BM_DelayHistogramAdd);

}  // namespace

BENCHMARK_MAIN();
