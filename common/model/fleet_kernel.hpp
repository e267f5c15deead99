// The closed loop of several vehicles evaluated at once, one vehicle per SIMD lane: the
// in-process engine's fast path for the paper's law.
//
// VehicleAgent::Evaluate is the reference: readable Eigen, one vehicle at a time, and what the
// agent process steps. For the vehicles it supports (FleetKernel::Supports: the paper's
// tracker with the exact nu_dot_d, no actuators, current or navigation error), FleetKernel
// computes the same slope x_dot for up to kFleetLanes vehicles in one pass of vector
// instructions, with the same doubles bit for bit: every sum is formed in the order Eigen
// forms it (a 3-row product sums rows 0 and 1 left to right and row 2 as a0 + (a1 + a2), as
// Eigen's packet and reduction paths do; tests/unit/fleet_kernel_test.cpp checks each slope),
// no multiply-add is fused (the core is compiled with -ffp-contract=off), and tanh's exp is
// ExpForTanh (common/base/fast_math.hpp), plain arithmetic a vector computes to the same bits.
// So a run of the engine is the same with or without it; it is only cheaper
// (docs/benchmarks.md "One run as a whole process").
#pragma once

#include <memory>
#include <vector>

#include "common/model/agent.hpp"

namespace auvsim {

/// Vehicles per batch: eight doubles, two AVX2 registers (or one AVX-512 one).
constexpr int kFleetLanes = 8;

struct FleetLanes;

class FleetKernel {
 public:
  /// Whether `agent` can be evaluated here: the paper's law with the exact nu_dot_d, and
  /// none of the scenario's effects (actuators, current, navigation error).
  [[nodiscard]] static bool Supports(const VehicleAgent& agent);

  /// One to kFleetLanes agents, each of which Supports (std::invalid_argument otherwise).
  /// They must outlive the kernel.
  explicit FleetKernel(std::vector<const VehicleAgent*> agents);
  ~FleetKernel();
  FleetKernel(FleetKernel&&) noexcept;
  FleetKernel& operator=(FleetKernel&&) noexcept;

  [[nodiscard]] std::size_t size() const { return agents_.size(); }

  /// slope[i] = agents[i]->Evaluate(t, *y[i], p_leader[i]).x_dot for i < size(), bit for bit.
  void Slopes(double t, const AgentVector* const* y, const Vec3* p_leader,
              AgentVector* const* slope);

  /// A whole RK4 step of a fleet that is only this batch, in the continuous exchange:
  /// Rk4Stage for stages 0..3 with each follower seeing its leader's stage position (the
  /// leader of agents[i] is agents[leader_lane[i]]; the global leader's entry is not read),
  /// then CommitStep, bit for bit; x[i] advanced from t to t + dt. Returns false when no
  /// x[i] can have diverged (Divergence would find nothing), true when Divergence must look.
  bool Step(double t, double dt, AgentVector* const* x, const int* leader_lane);

  /// Evaluate(t, *y[i], p_leader[i]).control.u and .desired.p for every i, bit for bit
  /// (between steps: the kept slopes are not touched).
  void Outputs(double t, const AgentVector* const* y, const Vec3* p_leader, Vec3* u,
               Vec3* p_desired);

  /// Rk4Stage(*agents[i], s, t, dt, *y[i], p_leader[i], ..., *x[i], *next[i]) for every i at
  /// once, bit for bit: the slopes at (Rk4StageTime(s, t, dt), y), then next (s < 3) or x
  /// advanced over the step (s == 3). The slopes of a step's stages are kept here, so a
  /// step's stages come in order 0..3, with x unchanged between them.
  void Stage(int s, double t, double dt, const AgentVector* const* y, const Vec3* p_leader,
             AgentVector* const* x, AgentVector* const* next);

 private:
  /// The states y and leader positions into the lanes, and the global leader's desired point.
  void Load(double t, const AgentVector* const* y, const Vec3* p_leader);
  /// The global leader's desired point at t into its lane.
  void LoadDesired(double t);

  std::vector<const VehicleAgent*> agents_;
  std::unique_ptr<FleetLanes> lanes_;
};

}  // namespace auvsim
