#include "common/model/agent.hpp"

namespace auvsim {

PlantState UnpackPlant(const AgentVector& x) {
  PlantState p;
  p.p_N = x.segment<3>(0);
  p.q_NB = Quat(x(3), x(4), x(5), x(6)).normalized();
  p.nu = x.segment<6>(7);
  return p;
}

VirtualTrajectoryState UnpackVirtual(const AgentVector& x) {
  VirtualTrajectoryState v;
  v.eps = x.segment<3>(13);
  v.p_NV = x.segment<3>(16);
  return v;
}

std::optional<std::string> Divergence(const AgentVector& x) {
  // Every component times zero: +-0 for a finite one, NaN for an infinite or NaN one, so the
  // sum is NaN exactly when x is not all finite (one pass, no Eigen reduction: this runs for
  // every vehicle at every step).
  double probe = 0.0;
  for (int j = 0; j < kAgentStateSize; ++j) probe += x(j) * 0.0;
  if (std::isnan(probe)) return "non-finite state";
  const double speed = x.segment<3>(7).norm();
  if (speed > kDivergedSpeedMps) return "speed " + std::to_string(speed) + " m/s";
  return std::nullopt;
}

VehicleAgent::VehicleAgent(const Scenario& scenario, const VehicleSpec& spec,
                           std::shared_ptr<const DesiredTrajectory> leader_trajectory)
    : spec_(spec),
      model_(scenario.vehicle),
      controller_(model_, spec.tracking),
      trajectory_(std::move(leader_trajectory)),
      autopilot_(spec.law == ControlLaw::kAutopilot
                     ? std::make_unique<const Autopilot>(model_, spec.autopilot)
                     : nullptr),
      step_s_(scenario.step_s),
      actuators_(scenario.actuators, scenario.vehicle.actuators),
      current_(scenario.current, scenario.seed, scenario.step_s),
      nav_(scenario.navigation, scenario.seed, spec.id),
      effects_(!actuators_.ideal() || scenario.current.enabled() || nav_.enabled()) {
  if (is_global_leader() && !trajectory_) {
    throw std::invalid_argument("the global leader needs a desired trajectory");
  }
}

AgentVector VehicleAgent::InitialState() const {
  AgentVector x = AgentVector::Zero();
  x.segment<3>(0) = spec_.initial.position_m;
  const Quat q(RotationFromEuler(spec_.initial.euler_rad));
  x(3) = q.w();
  x(4) = q.x();
  x(5) = q.y();
  x(6) = q.z();
  x.segment<6>(7) = spec_.initial.nu;
  // eps(0) = 0 (eq. 21); eta1v(0) explicit (docs/paper.md item 5).
  if (!is_global_leader() && spec_.virtual_init == VirtualInit::kFollowerPosition) {
    x.segment<3>(16) = spec_.initial.position_m;
  }
  return x;
}

Vec3 VehicleAgent::NoInformationLeader(const AgentVector& x) const {
  return Vec3(x.segment<3>(16)) - spec_.offset_m;
}

namespace {
/// What the controller measures: the plant with its estimated position.
PlantState Sensed(PlantState plant, const DeadReckoning& nav) {
  if (nav.enabled()) plant.p_N += nav.error();
  return plant;
}
}  // namespace

AgentEval VehicleAgent::Evaluate(double t, const AgentVector& x, const Vec3& p_leader) const {
  AgentEval e;
  const PlantState plant = UnpackPlant(x);
  const Mat3 R_NB = plant.q_NB.toRotationMatrix();  // J1(eta2), eq. (3)
  if (is_global_leader()) {
    e.desired = trajectory_->Eval(t);
  } else {
    const VirtualTrajectoryState vt = UnpackVirtual(x);
    const VirtualTrajectoryRates r =
        VirtualTrajectoryDot(spec_.virtual_gains, vt, p_leader, spec_.offset_m);
    e.desired.p = vt.p_NV;  // the follower tracks its virtual trajectory, eq. (31)
    e.desired.v = r.v_v;
    e.desired.a = r.v_v_dot;
    e.x_dot.segment<3>(13) = r.eps_dot;
    e.x_dot.segment<3>(16) = r.v_v;  // eq. (19)
  }
  if (autopilot_) {
    e.control = autopilot_->Track(Sensed(plant, nav_), R_NB, e.desired, autopilot_memory_);
    e.tau_delivered =
        actuators_.ideal() ? e.control.tau : actuators_.Delivered(e.control.u, plant.nu(0));
  } else if (!effects_) {  // the paper's path
    controller_.ControlInto(t, plant, R_NB, e.desired, memory_, e.control);
    e.tau_delivered = e.control.tau;
  } else {
    controller_.ControlInto(t, Sensed(plant, nav_), R_NB, e.desired, memory_, e.control);
    e.tau_delivered =
        actuators_.ideal() ? e.control.tau : actuators_.Delivered(e.control.u, plant.nu(0));
  }
  PlantRates pr = model_.Rates(plant, R_NB, e.control.N, e.tau_delivered);
  if (effects_) pr.p_dot += current_.At(t);  // nu is relative to the water
  e.x_dot.segment<3>(0) = pr.p_dot;
  e.x_dot.segment<4>(3) = pr.q_dot;
  e.x_dot.segment<6>(7) = pr.nu_dot;
  return e;
}

TrajectoryPoint VehicleAgent::DesiredAt(double t, const AgentVector& x,
                                        const Vec3& p_leader) const {
  if (is_global_leader()) return trajectory_->Eval(t);
  const VirtualTrajectoryState vt = UnpackVirtual(x);
  const VirtualTrajectoryRates r =
      VirtualTrajectoryDot(spec_.virtual_gains, vt, p_leader, spec_.offset_m);
  return {vt.p_NV, r.v_v, r.v_v_dot};
}

void VehicleAgent::CommitStep(double t_new, AgentVector& x, const Vec3& p_leader) {
  x.segment<4>(3).normalize();
  const bool backward = spec_.tracking.nu_dot_d == NuDotDMode::kBackwardDifference && !autopilot_;
  if (!backward && !effects_ && !autopilot_) return;  // the paper's path: nothing to advance
  const PlantState plant = UnpackPlant(x);
  const Mat3 R_NB = plant.q_NB.toRotationMatrix();
  if (backward) {
    memory_.Push(controller_.DesiredRates(Sensed(plant, nav_), R_NB, DesiredAt(t_new, x, p_leader)),
                 t_new);
  }
  if (!effects_ && !autopilot_) return;
  if (effects_) {
    nav_.Advance(step_s_, R_NB);
    current_.Advance();
  }
  if (autopilot_) {
    // The command at the step's end drives the actuators over the next step; then the
    // integrators take the step's errors.
    const AutopilotOutput o = autopilot_->Control(Sensed(plant, nav_), R_NB,
                                                  DesiredAt(t_new, x, p_leader), autopilot_memory_);
    if (!actuators_.ideal()) actuators_.Update(o.u, plant.nu(0), step_s_);
    autopilot_->Update(o, step_s_, &autopilot_memory_);
  } else if (!actuators_.ideal()) {
    actuators_.Update(Evaluate(t_new, x, p_leader).control.u, plant.nu(0), step_s_);
  }
}

}  // namespace auvsim
