// A scenario: everything one run needs, as plain structs. Loaded strictly from YAML by
// config.hpp (every key read, unknown keys are errors); nothing here knows about YAML or DDS.
#pragma once

#include <cstdint>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "common/base/types.hpp"
#include "common/model/actuators.hpp"
#include "common/model/navigation.hpp"
#include "common/model/ocean_current.hpp"
#include "common/model/trajectory.hpp"
#include "common/model/vehicle_params.hpp"

namespace auvsim {

/// How the desired-velocity derivative nu_dot_d in (18)/(31) is obtained (docs/paper.md 6).
enum class NuDotDMode {
  kExact,               // closes the algebraic loop through M^-1 exactly (default)
  kBackwardDifference,  // finite difference of the desired [u q r] over the last step
  kZero,                // nu_dot_d = 0 (measurably worse; for comparison only)
};

/// Gains of the tracking controller (6)-(18), used by the global leader and, for its inner
/// loop (31), by every follower. Section IV values are the defaults.
struct TrackingGains {
  double rho_x_m = 0.1;  // rho = [rho_x, 0, 0] (6). Printed as +delta; -delta = look-ahead
  double k = 0.5;        // K = k I (10)
  Mat36 h = (Mat36() << 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 1).finished();  // (13)
  double xi = 50.0;    // reaching-law gain (17)
  double kappa = 0.5;  // reaching-law boundary layer (17)
  NuDotDMode nu_dot_d = NuDotDMode::kExact;
};

/// Which law turns the desired point into [tauX, tauM, tauN] (common/model/autopilot.hpp).
enum class ControlLaw {
  kPaper,      // the paper's backstepping + sliding-mode tracker, eqs. (6)-(18), (31)
  kAutopilot,  // pursuit guidance over speed, heading and pitch loops within the actuators
};

/// Gains and limits of the autopilot (scenario: controller.autopilot). Defaults tuned for the
/// REMUS 100 of deploy/vehicles/remus100.yaml (docs/realism/README.md).
struct AutopilotGains {
  // Guidance.
  double closing_time_s = 5.0;  // T_c: a position error is closed at |e| / T_c
  double catch_up_mps = 0.6;    // v_catch: the most the correction adds to the desired speed
  double speed_margin = 0.2;    // fraction of the top speed kept in reserve (0 <= x < 1)
  double min_speed_mps = 0.5;   // u_min: never commanded slower (the fins need flow)
  double max_pitch = 20.0 * std::numbers::pi / 180.0;  // |theta_d| limit (file: max_pitch_deg)
  // Integral of the horizontal position error into the guidance's velocity (m/s per m s): an
  // estimate of the velocity a current adds over the ground (integral line-of-sight guidance).
  // 0: none.
  double drift_ki = 0.0;
  // Surge: thrust (N) from the speed error.
  double speed_kp = 20.0;  // N per m/s
  double speed_ki = 2.0;   // N per m
  // Heading: rudder angle from the heading error (rad per rad, rad per rad/s, rad per rad s).
  double heading_kp = 2.0;
  double heading_kd = 1.5;
  double heading_ki = 0.05;
  // Pitch: stern-plane angle from the pitch error; depth error into the pitch command.
  double pitch_kp = 1.5;
  double pitch_kd = 1.5;
  double depth_ki = 0.002;  // rad of pitch per m s
  // The desired velocity fed forward through a first-order filter of this time constant (s;
  // 0: unfiltered). Smooths a follower's virtual point under a sampled leader.
  double velocity_filter_s = 0.5;

  bool operator==(const AutopilotGains&) const = default;
};

/// Gains of the follower's virtual trajectory (19)-(22).
struct VirtualTrajectoryGains {
  Vec3 lambda = Vec3(2.0, 1.0, 0.1);  // (21)
  Vec3 mu = Vec3(2.0, 1.0, 0.1);      // (22)
  Vec3 K = Vec3(50.0, 45.0, 40.0);    // diag K (21)
};

/// What a follower does with the leader samples it receives (docs/design.md "agent's loop").
enum class LeaderInputPolicy {
  kHold,     // use the newest received position (the paper's assumption)
  kPredict,  // constant-velocity extrapolation from the two newest samples to now
  // Estimators (leader_estimator.hpp):
  kAlphaBeta,  // alpha-beta tracker, gains from the update interval (Kalata's index)
  kTurnRate,   // constant speed and turn rate from the three newest samples, along the arc
};

/// Where the virtual trajectory starts, eta1v(0) (docs/paper.md 5; the paper is silent).
enum class VirtualInit { kFollowerPosition, kZero };

struct InitialState {
  Vec3 position_m = Vec3::Zero();  // eta1(0), NED
  Vec3 euler_rad = Vec3::Zero();   // phi, theta, psi at t = 0 (the file holds degrees)
  Vec6 nu = Vec6::Zero();          // u v w p q r at t = 0
};

struct VehicleSpec {
  int id = 0;                    // small positive integer, unique
  std::optional<int> leader;     // empty: the global leader
  Vec3 offset_m = Vec3::Zero();  // d_eta: desired position w.r.t. its leader, NED (m)
  InitialState initial;
  TrackingGains tracking;  // per-vehicle copy of the scenario's gains (overridable)
  ControlLaw law = ControlLaw::kPaper;
  AutopilotGains autopilot;  // used when law is kAutopilot
  VirtualTrajectoryGains virtual_gains;
  VirtualInit virtual_init = VirtualInit::kFollowerPosition;
  LeaderInputPolicy leader_input = LeaderInputPolicy::kHold;
};

/// How leader positions reach followers.
struct CommunicationSpec {
  // kContinuous: the follower sees its leader's position at every integrator stage (the
  // paper's continuous-time analysis; in-process only). kSampled: the leader publishes a
  // sample every 1/rate_hz seconds, which the link delivers (or not) and the follower holds
  // or predicts. Distributed runs are always sampled.
  enum class Mode { kContinuous, kSampled };
  Mode mode = Mode::kSampled;
  double rate_hz = 100.0;
  // The sim time of the first sample (sampled mode): before it the followers have no
  // information and hold their virtual point; then every 1/rate_hz.
  double first_send_s = 0.0;
  std::string link_profile = "ideal";  // a name in deploy/profiles/ or a path to a profile file
};

/// Metric definitions (docs/design.md "Metrics").
struct MetricsSpec {
  double transient_s = 30.0;        // summaries exclude t < transient_s
  double settle_threshold_m = 0.5;  // for settle time of each error norm
  double tolerance_m = 1.0;         // for "fraction of time within tolerance"
  // The formation holds (metrics.hpp FormationHolds): no divergence and the worst pair error
  // max over t >= transient_s below this.
  double hold_limit_m = 2.0;
};

/// One entry of the scenario's `link_schedule:` (the same semantics as a link_command; see
/// common/channel/link_schedule.hpp): from at_s on, the selected links run another profile, for
/// duration_s (empty: until the end of the run).
struct LinkScheduleEntry {
  double at_s = 0.0;
  std::optional<double> duration_s;
  std::string links = "all";  // "all" | "S-D" (one directed link) | "vehicle:N"
  std::string profile_ref;    // the name or path as written; empty for an inline mapping
  std::string profile_yaml;   // the resolved profile (LinkProfileToYaml): what runs, and what
                              // the dump writes (inline, so a dumped scenario is self-contained)
  int line = 0;               // where the entry is in the scenario file (0: unknown)
};

struct Scenario {
  std::string name;
  std::string source_file;  // the file it was loaded from (for messages and the dump)
  std::uint64_t seed = 1;
  double duration_s = 100.0;
  double step_s = 0.01;      // integrator / agent tick period (file: step_ms)
  double record_hz = 10.0;   // trajectory.csv rate
  double monitor_hz = 10.0;  // truth publication rate (distributed)
  std::string vehicle_file;  // as written in the scenario (resolved relative to it)
  VehicleParams vehicle;     // the loaded vehicle file
  TrajectorySpec leader_trajectory;
  std::vector<VehicleSpec> vehicles;  // in file order
  CommunicationSpec communication;
  MetricsSpec metrics;
  std::vector<LinkScheduleEntry> link_schedule;  // in file order
  // Beyond the paper (all off by default: the paper's idealisations): actuators between the
  // controller and the plant, an ocean current in the plant, dead-reckoning navigation.
  ActuatorSpec actuators;
  CurrentSpec current;
  NavigationSpec navigation;

  [[nodiscard]] const VehicleSpec* Find(int id) const {
    for (const auto& v : vehicles) {
      if (v.id == id) return &v;
    }
    return nullptr;
  }
  [[nodiscard]] const VehicleSpec& GlobalLeader() const {
    for (const auto& v : vehicles) {
      if (!v.leader) return v;
    }
    return vehicles.front();
  }
};

}  // namespace auvsim
