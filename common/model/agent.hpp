// One AUV: its plant (vehicle.hpp) and its controller (controller.hpp), as one ODE
//   x = [p_N (3), q_NB (4: w x y z), nu (6), eps (3), p_NV (3)]   (19 states)
// where eps and p_NV (the virtual trajectory, eqs. 19-21) exist for followers only.
// Both the in-process engine and the auv_agent process step exactly this code.
#pragma once

#include <cmath>
#include <memory>
#include <optional>
#include <string>

#include "common/model/actuators.hpp"
#include "common/model/autopilot.hpp"
#include "common/model/controller.hpp"
#include "common/model/navigation.hpp"
#include "common/model/ocean_current.hpp"
#include "common/model/scenario.hpp"
#include "common/model/trajectory.hpp"
#include "common/model/vehicle.hpp"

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
  [[nodiscard]] const TrackingController& controller() const { return controller_; }
  /// The global leader's desired trajectory (null for a follower).
  [[nodiscard]] const DesiredTrajectory* leader_trajectory() const { return trajectory_.get(); }
  /// Whether actuators, current or navigation error act on this vehicle (otherwise Evaluate
  /// takes the paper's path).
  [[nodiscard]] bool has_effects() const { return effects_; }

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

/// The one way both engines integrate a vehicle: classical RK4, the control law evaluated at
/// every stage. Stage s (0..3) is evaluated at Rk4StageTime(s) and at the state y_s, with
/// y_0 = x, y_1 = x + dt/2 k1, y_2 = x + dt/2 k2, y_3 = x + dt k3. The in-process engine runs
/// each stage over all vehicles before the next (a follower may read its leader's stage
/// state, the continuous exchange); the agent process runs the four stages of its one vehicle
/// (Rk4Step). Both go through Rk4Stage, so they compute the same numbers bit for bit.
struct Rk4Slopes {
  AgentVector k1 = AgentVector::Zero();
  AgentVector k2 = AgentVector::Zero();
  AgentVector k3 = AgentVector::Zero();
  AgentVector k4 = AgentVector::Zero();
};

/// The time of stage s of the step that starts at t.
inline double Rk4StageTime(int s, double t, double dt) {
  return s == 0 ? t : (s == 3 ? t + dt : t + 0.5 * dt);
}

/// The slot of stage s's slope (k1..k4).
inline AgentVector& Rk4Slope(int s, Rk4Slopes& k) {
  return s == 0 ? k.k1 : (s == 1 ? k.k2 : (s == 2 ? k.k3 : k.k4));
}

/// The second half of Rk4Stage, once stage s's slope is in its slot: the next stage's state
/// (s < 3) or x advanced over the whole step (s == 3).
inline void Rk4Advance(int s, double dt, const Rk4Slopes& k, AgentVector& x, AgentVector& next) {
  switch (s) {
    case 0:
      next = x + 0.5 * dt * k.k1;
      break;
    case 1:
      next = x + 0.5 * dt * k.k2;
      break;
    case 2:
      next = x + dt * k.k3;
      break;
    default:
      x += (dt / 6.0) * (k.k1 + 2.0 * k.k2 + 2.0 * k.k3 + k.k4);
      break;
  }
}

/// Stage s: the slope at (Rk4StageTime(s), y), then the next stage's state into `next`
/// (s < 3), or x advanced over the whole step (s == 3; `next` is not written).
inline void Rk4Stage(const VehicleAgent& agent, int s, double t, double dt, const AgentVector& y,
                     const Vec3& p_leader, Rk4Slopes& k, AgentVector& x, AgentVector& next) {
  Rk4Slope(s, k) = agent.Evaluate(Rk4StageTime(s, t, dt), y, p_leader).x_dot;
  Rk4Advance(s, dt, k, x, next);
}

/// The end time of the step that starts at t, as the engine counts it ((k + 1) dt rather than
/// k dt + dt), so that what is evaluated there (the actuators' next command) is the same in
/// both engines.
inline double Rk4EndTime(double t, double dt) {
  return static_cast<double>(std::lround(t / dt) + 1) * dt;
}

/// One RK4 step of a single agent (the agent process's path) and its CommitStep.
/// `leader_at(t)` gives the follower's leader position at a stage time.
template <typename LeaderAt>
void Rk4Step(VehicleAgent& agent, double t, double dt, AgentVector& x, LeaderAt&& leader_at) {
  Rk4Slopes k;
  AgentVector a = x;
  AgentVector b = x;
  Rk4Stage(agent, 0, t, dt, x, leader_at(Rk4StageTime(0, t, dt)), k, x, a);
  Rk4Stage(agent, 1, t, dt, a, leader_at(Rk4StageTime(1, t, dt)), k, x, b);
  Rk4Stage(agent, 2, t, dt, b, leader_at(Rk4StageTime(2, t, dt)), k, x, a);
  Rk4Stage(agent, 3, t, dt, a, leader_at(Rk4StageTime(3, t, dt)), k, x, b);
  const double t_new = Rk4EndTime(t, dt);
  agent.CommitStep(t_new, x, leader_at(t_new));
}

/// The divergence rule of both engines: a state that is not finite, or a speed through the
/// water |nu_1| above kDivergedSpeedMps (a REMUS 100 does 2.5 m/s at most; far beyond it the
/// integration has blown up). Empty while the vehicle is fine; otherwise what happened.
constexpr double kDivergedSpeedMps = 100.0;
std::optional<std::string> Divergence(const AgentVector& x);

}  // namespace auvsim
