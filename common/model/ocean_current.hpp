// The ocean current, in the plant only (the controller does not know it): a constant NED
// velocity plus a first-order Gauss-Markov component on the two horizontal axes,
//   c_dot = -c / T + w(t),  stationary standard deviation sigma, correlation time T,
// sampled exactly on the integration grid (c_(k+1) = a c_k + sigma sqrt(1 - a^2) n_k,
// a = exp(-dt / T), n_k standard normal) and interpolated linearly within a step. The field is
// uniform in space: every vehicle sees the same current, each computing it from the scenario
// seed, so the in-process engine and the distributed agents see the same one.
//
// The plant's nu is the velocity relative to the water: hydrodynamics (C, D) act on it and the
// kinematics are p_dot = R_NB nu + c. This is exact for a constant irrotational current
// (Fossen 2011, Handbook of Marine Craft Hydrodynamics and Motion Control, Sec. 10.3); for the
// Gauss-Markov part it neglects the inertial force of the water's acceleration, M_RB R^T c_dot,
// which is at most m sigma / T (0.05 N for 30 kg, 0.1 m/s and 60 s).
#pragma once

#include <cstdint>

#include "common/base/rng.hpp"
#include "common/base/types.hpp"

namespace auvsim {

struct CurrentSpec {
  Vec3 velocity_mps = Vec3::Zero();  // constant part, NED (m/s)
  double gm_sigma_mps = 0.0;         // Gauss-Markov standard deviation per horizontal axis
  double gm_time_constant_s = 60.0;  // its correlation time T (s)
  [[nodiscard]] bool enabled() const { return !velocity_mps.isZero(0.0) || gm_sigma_mps > 0.0; }
};

class OceanCurrent {
 public:
  /// The current of a run with `seed`, on the grid t = k dt from t = 0.
  OceanCurrent(const CurrentSpec& spec, std::uint64_t seed, double dt);

  /// The current at t within the current step [t0, t0 + dt] (clamped to it).
  [[nodiscard]] Vec3 At(double t) const;
  /// The Gauss-Markov part at the step's start.
  [[nodiscard]] const Vec3& gauss_markov() const { return c0_; }
  /// Moves on by one step. The step's start is kept as k dt (not as a sum of steps), the
  /// time both engines give their stages, so every vehicle interpolates the same values.
  void Advance();

  /// The seed of the current's random stream in a run seeded with `seed`.
  static std::uint64_t StreamSeed(std::uint64_t seed);

 private:
  Vec3 Draw();

  CurrentSpec spec_;
  double dt_;
  double a_ = 0.0;      // exp(-dt / T)
  double scale_ = 0.0;  // sigma sqrt(1 - a^2)
  channel::Rng rng_;
  long k_ = 0;  // steps done; the current step starts at t0 = k dt
  double t0_ = 0.0;
  Vec3 c0_ = Vec3::Zero();  // Gauss-Markov part at t0
  Vec3 c1_ = Vec3::Zero();  // at t0 + dt
};

}  // namespace auvsim
