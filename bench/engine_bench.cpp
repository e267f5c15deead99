// Speed of the paper core. Targets (issue "Paper core"): the whole Section IV scenario
// (6 AUVs, 100 s at 10 ms = 10^4 steps x 4 stages x 6 vehicles) in under 50 ms on 2 cores.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "common/base/fast_math.hpp"
#include "common/config/config.hpp"
#include "common/engine/engine.hpp"
#include "common/experiments/scale_scenario.hpp"
#include "tools/stage_pool.hpp"

namespace {

auvsim::Scenario Paper() {
  return auvsim::LoadScenario(AUVSIM_SOURCE_DIR "/deploy/scenarios/paper_prism.yaml");
}

// One RK4 step (4 evaluations of plant + controller) of one follower AUV.
void BM_FollowerRk4Step(benchmark::State& state) {
  const auvsim::Scenario sc = Paper();
  auto traj = std::shared_ptr<const auvsim::DesiredTrajectory>(
      auvsim::MakeTrajectory(sc.leader_trajectory));
  auvsim::VehicleAgent agent(sc, sc.vehicles[1], traj);
  auvsim::AgentVector x = agent.InitialState();
  double t = 0.0;
  const double dt = sc.step_s;
  for (auto _ : state) {
    auvsim::Rk4Step(agent, t, dt, x, [t](double s) { return auvsim::Vec3(s, 0.5 * s, 5.0); });
    t += dt;
    if (t > 100.0) {  // keep the state in the operating range
      t = 0.0;
      x = agent.InitialState();
    }
    benchmark::DoNotOptimize(x.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_FollowerRk4Step);

// One RK4 step of the global leader (trajectory + tracker, no virtual trajectory).
void BM_LeaderRk4Step(benchmark::State& state) {
  const auvsim::Scenario sc = Paper();
  auto traj = std::shared_ptr<const auvsim::DesiredTrajectory>(
      auvsim::MakeTrajectory(sc.leader_trajectory));
  auvsim::VehicleAgent agent(sc, sc.vehicles[0], traj);
  auvsim::AgentVector x = agent.InitialState();
  double t = 0.0;
  for (auto _ : state) {
    auvsim::Rk4Step(agent, t, sc.step_s, x, [](double) { return auvsim::Vec3::Zero(); });
    t += sc.step_s;
    if (t > 100.0) {
      t = 0.0;
      x = agent.InitialState();
    }
    benchmark::DoNotOptimize(x.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_LeaderRk4Step);

// The whole paper scenario, with and without recording the 10 Hz trajectory.
void BM_PaperScenario(benchmark::State& state) {
  const auvsim::Scenario sc = Paper();
  auvsim::EngineOptions o;
  o.record = state.range(0) != 0;
  for (auto _ : state) {
    auvsim::Engine e(sc, o);
    auvsim::RunRecord r = e.Run();
    benchmark::DoNotOptimize(r.t.data());
  }
  state.counters["real_time_factor"] = benchmark::Counter(
      sc.duration_s * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PaperScenario)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// Scale: 1000 AUVs (auvsim scenario scale 1000 --duration 100: a tree on a grid, 100 Hz
// sampled exchange over ideal links), 100 s at 10 ms, without recording; Arg = threads (1, 2).
// Target (issue "Distributed runtime at scale"): real-time factor >= 10.
void BM_Scale1000(benchmark::State& state) {
  auvsim::ScaleSpec spec;
  spec.vehicles = 1000;
  spec.duration_s = 100.0;
  const auvsim::Scenario sc = auvsim::MakeScaleScenario(
      spec, auvsim::LoadVehicle(AUVSIM_SOURCE_DIR "/deploy/vehicles/remus100.yaml"));
  auvsim::cli::StagePool pool;
  auvsim::EngineOptions o;
  o.record = false;
  if (state.range(0) == 2) o.parallel_for = pool.AsParallelFor();
  bool diverged = false;
  for (auto _ : state) {
    auvsim::Engine e(sc, o);
    auvsim::RunRecord r = e.Run();
    diverged = diverged || r.diverged;
    benchmark::DoNotOptimize(r.t.data());
  }
  if (diverged) state.SkipWithError("the 1000-vehicle scenario diverged");
  state.counters["real_time_factor"] = benchmark::Counter(
      sc.duration_s * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Scale1000)->Arg(1)->Arg(2)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

// tanh: glibc's against the exp-based FastTanh the control laws use (common/base/fast_math.hpp).
std::vector<double> TanhArguments() {
  std::vector<double> xs(1024);
  for (std::size_t i = 0; i < xs.size(); ++i) xs[i] = 3.0 * std::sin(0.37 * static_cast<double>(i));
  return xs;
}
double StdTanh(double x) { return std::tanh(x); }
template <double (*Tanh)(double)>
void BM_Tanh(benchmark::State& state) {
  const std::vector<double> xs = TanhArguments();
  for (auto _ : state) {
    for (double x : xs) benchmark::DoNotOptimize(Tanh(x));
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(xs.size()));
}
BENCHMARK(BM_Tanh<StdTanh>)->Name("BM_TanhStd");
BENCHMARK(BM_Tanh<auvsim::FastTanh>)->Name("BM_TanhFast");

}  // namespace

BENCHMARK_MAIN();
