// The shared medium's cost (common/channel/medium.hpp): per emission with 6, 50 and 250 nodes
// (every emission reaches every other node: N - 1 arrivals, each a start and an end event), in
// physics and protocol mode, alone on the channel and under ALOHA contention; and the paper
// scenario in-process on a shared TDMA medium next to today's pipe model.
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "common/base/rng.hpp"
#include "common/channel/medium.hpp"
#include "common/config/config.hpp"
#include "common/engine/engine.hpp"

namespace auvsim::channel {
namespace {

const std::string kRoot = AUVSIM_SOURCE_DIR;

/// Physics mode: the EvoLogics-class ALOHA preset (0.5 s frames, BPSK, Thorp, ambient noise).
LinkProfile PhysicsProfile() {
  return LoadLinkProfile(kRoot + "/deploy/profiles/medium_aloha_evologics.yaml");
}

LinkProfile ProtocolProfile() {
  return ParseLinkProfile(
      "name: p\nmodem:\n  bit_rate_bps: 512\n  packet_bytes: 32\nmedium:\n  mode: protocol\n"
      "  communication_range_m: 3000\n  interference_range_m: 4000\nmac:\n  type: aloha\n",
      "bench");
}

std::vector<Vec3> Box(std::size_t n, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<Vec3> p;
  for (std::size_t i = 0; i < n; ++i) {
    p.emplace_back(Uniform(rng, 0, 2000), Uniform(rng, 0, 2000), Uniform(rng, 0, 100));
  }
  return p;
}

std::vector<int> Ids(std::size_t n) {
  std::vector<int> ids;
  for (std::size_t i = 1; i <= n; ++i) ids.push_back(static_cast<int>(i));
  return ids;
}

/// One emission at a time, nodes in turn: the cost of one broadcast and its N - 1 arrivals.
void Emission(benchmark::State& state, const LinkProfile& profile) {
  const auto n = static_cast<std::size_t>(state.range(0));
  Medium m(profile, Ids(n), {{1, 2}}, 1);
  const std::vector<Vec3> pos = Box(n, 3);
  double t = 0.0;
  std::uint32_t seq = 0;
  std::size_t k = 0;
  for (auto _ : state) {
    PositionSample s;
    s.src = static_cast<int>(k % n) + 1;
    s.seq = ++seq;
    s.t_tx = t;
    m.Offer(s.src, s, t);
    t += 5.0;  // > airtime + the largest delay: the channel is clear again
    benchmark::DoNotOptimize(m.Advance(t, pos));
    ++k;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
  state.counters["arrivals_per_emission"] = static_cast<double>(n - 1);
}

void BM_EmissionPhysics(benchmark::State& state) { Emission(state, PhysicsProfile()); }
void BM_EmissionProtocol(benchmark::State& state) { Emission(state, ProtocolProfile()); }
BENCHMARK(BM_EmissionPhysics)->Arg(6)->Arg(50)->Arg(250);
BENCHMARK(BM_EmissionProtocol)->Arg(6)->Arg(50)->Arg(250);

/// Every node offers every 0.1 s under pure ALOHA with a 2 s mean pause: overlapping frames,
/// interference stretches, collisions. Cost per emission.
void BM_EmissionAlohaContention(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  Medium m(PhysicsProfile(), Ids(n), {}, 1);
  const std::vector<Vec3> pos = Box(n, 3);
  double t = 0.0;
  std::uint32_t seq = 0;
  std::uint64_t emissions_before = 0;
  for (auto _ : state) {
    t += 0.1;
    for (std::size_t i = 1; i <= n; ++i) {
      PositionSample s;
      s.src = static_cast<int>(i);
      s.seq = ++seq;
      s.t_tx = t;
      m.Offer(s.src, s, t);
    }
    benchmark::DoNotOptimize(m.Advance(t, pos));
  }
  for (std::size_t i = 1; i <= n; ++i) emissions_before += m.node(static_cast<int>(i)).emissions;
  state.SetItemsProcessed(static_cast<std::int64_t>(emissions_before));
}
BENCHMARK(BM_EmissionAlohaContention)->Arg(6)->Arg(50)->Arg(250);

/// The paper scenario, 100 s sampled at 100 Hz, in-process: the shared TDMA medium
/// (medium_tdma_evologics) against the pipe model of the same modem (evologics_s2c).
void PaperScenario(benchmark::State& state, const std::string& profile) {
  Scenario sc = LoadScenario(kRoot + "/deploy/scenarios/paper_prism.yaml");
  sc.communication.mode = CommunicationSpec::Mode::kSampled;
  const LinkProfile p = LoadLinkProfile(kRoot + "/deploy/profiles/" + profile + ".yaml");
  for (auto _ : state) {
    EngineOptions eo;
    eo.profile = p;
    eo.record = false;
    Engine engine(sc, eo);
    benchmark::DoNotOptimize(engine.Run());
  }
}
void BM_PaperScenarioMediumTdma(benchmark::State& state) {
  PaperScenario(state, "medium_tdma_evologics");
}
void BM_PaperScenarioPipe(benchmark::State& state) { PaperScenario(state, "evologics_s2c"); }
BENCHMARK(BM_PaperScenarioMediumTdma)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PaperScenarioPipe)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace auvsim::channel

BENCHMARK_MAIN();
