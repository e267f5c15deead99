// One AUV: its plant (vehicle.hpp) and its controller (controller.hpp), as one ODE
//   x = [p_N (3), q_NB (4: w x y z), nu (6), eps (3), p_NV (3)]   (19 states)
// where eps and p_NV (the virtual trajectory, eqs. 19-21) exist for followers only.
// Both the in-process engine and the auv_agent process step exactly this code.
#pragma once

#include <cmath>
#include <memory>

#include "common/actuators.hpp"
#include "common/autopilot.hpp"
#include "common/controller.hpp"
#include "common/navigation.hpp"
#include "common/ocean_current.hpp"
#include "common/scenario.hpp"
#include "common/trajectory.hpp"
#include "common/vehicle.hpp"

namespace auvsim {

constexpr int kAgentStateSize = 19;
using AgentVector = Eigen::Matrix<double, kAgentStateSize, 1>;

/// Views of the flat state vector.
PlantState UnpackPlant(const AgentVector& x);  // normalises the quaternion
VirtualTrajectoryState UnpackVirtual(const AgentVector& x);

/// The result of one evaluation of the closed loop at (t, x).
struct AgentEval {
  AgentVector x_dot = AgentVector::Zero();
  TrackingOutput control;
  TrajectoryPoint desired;  // what the tracker followed: eta1_gld or the virtual trajectory
  Vec6 tau_delivered = Vec6::Zero();  // what the actuators gave the plant (= control.tau ideal)
};

class VehicleAgent {
 public:
  /// `leader_trajectory` is used by the global leader only (may be null for a follower).
  VehicleAgent(const Scenario& scenario, const VehicleSpec& spec,
               std::shared_ptr<const DesiredTrajectory> leader_trajectory);

  [[nodiscard]] int id() const { return spec_.id; }
  [[nodiscard]] bool is_global_leader() const { return !spec_.leader.has_value(); }
  [[nodiscard]] const VehicleSpec& spec() const { return spec_; }
  [[nodiscard]] const VehicleModel& model() const { return model_; }

  /// Closed-loop derivative; p_leader is the follower's leader position (ignored for the
  /// global leader).
  [[nodiscard]] AgentEval Evaluate(double t, const AgentVector& x, const Vec3& p_leader) const;

  /// The initial state of the scenario, with eta1v(0) by spec.virtual_init (docs/paper.md item 5).
  [[nodiscard]] AgentVector InitialState() const;

  /// Leader position to use before any sample has arrived: the one that makes the virtual
  /// error zero (p_NV - d), so the follower holds its virtual point instead of chasing 0.
  [[nodiscard]] Vec3 NoInformationLeader(const AgentVector& x) const;

  /// Called once per completed step (not per stage): re-normalises the quaternion and updates
  /// the backward-difference memory of nu_dot_d; with the scenario's effects on, advances the
  /// navigation error, the current and the actuators (once per step, so both engines draw
  /// the same random sequences).
  void CommitStep(double t_new, AgentVector& x, const Vec3& p_leader);

  /// The position this vehicle believes it is at (the truth plus its navigation error): what
  /// its controller uses and what it broadcasts as a leader.
  [[nodiscard]] Vec3 PositionEstimate(const AgentVector& x) const {
    return nav_.enabled() ? Vec3(x.segment<3>(0) + nav_.error()) : Vec3(x.segment<3>(0));
  }

  [[nodiscard]] const DesiredRateMemory& memory() const { return memory_; }
  /// The autopilot's integrators (all zero under the paper's law).
  [[nodiscard]] const AutopilotMemory& autopilot_memory() const { return autopilot_memory_; }
  /// The autopilot of a vehicle flying ControlLaw::kAutopilot (null under the paper's law).
  [[nodiscard]] const Autopilot* autopilot() const { return autopilot_.get(); }
  [[nodiscard]] const ActuatorModel& actuators() const { return actuators_; }
  [[nodiscard]] const OceanCurrent& current() const { return current_; }
  [[nodiscard]] const DeadReckoning& navigation() const { return nav_; }

 private:
  /// The point the tracker follows at (t, x): eta1_gld(t), or the virtual trajectory.
  [[nodiscard]] TrajectoryPoint DesiredAt(double t, const AgentVector& x,
                                          const Vec3& p_leader) const;

  VehicleSpec spec_;
  VehicleModel model_;
  TrackingController controller_;
  std::shared_ptr<const DesiredTrajectory> trajectory_;
  DesiredRateMemory memory_;
  std::unique_ptr<const Autopilot> autopilot_;  // ControlLaw::kAutopilot only
  AutopilotMemory autopilot_memory_;
  double step_s_;
  ActuatorModel actuators_;
  OceanCurrent current_;
  DeadReckoning nav_;
  bool effects_;  // any of the three is on (otherwise the paper's path, bit for bit)
};

/// One classical RK4 step of a single agent, the control law evaluated at every stage.
/// `leader_at(t)` gives the follower's leader position at a stage time.
template <typename LeaderAt>
void Rk4Step(VehicleAgent& agent, double t, double dt, AgentVector& x, LeaderAt&& leader_at) {
  const AgentVector k1 = agent.Evaluate(t, x, leader_at(t)).x_dot;
  const AgentVector k2 =
      agent.Evaluate(t + 0.5 * dt, x + 0.5 * dt * k1, leader_at(t + 0.5 * dt)).x_dot;
  const AgentVector k3 =
      agent.Evaluate(t + 0.5 * dt, x + 0.5 * dt * k2, leader_at(t + 0.5 * dt)).x_dot;
  const AgentVector k4 = agent.Evaluate(t + dt, x + dt * k3, leader_at(t + dt)).x_dot;
  x += (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  // The step's end as the engine computes it, (k + 1) dt rather than k dt + dt, so that what
  // is evaluated there (the actuators' next command) is the same in both engines.
  const double t_new = static_cast<double>(std::lround(t / dt) + 1) * dt;
  agent.CommitStep(t_new, x, leader_at(t_new));
}

}  // namespace auvsim
