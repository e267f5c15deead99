// Navigation error: what a vehicle believes its position is. The `truth` model knows it
// exactly (the paper). `dead_reckoning` integrates a velocity measurement (a DVL / inertial
// solution) with a constant bias b (body frame, drawn once per vehicle: each horizontal
// component normal with sd bias_sigma_mps) and white noise of density q (m/s per sqrt(Hz)):
//   e_dot = [R_NB (b + n(t))]_horizontal,   p_hat = p + e,
// so the error drifts at |b| and spreads as a random walk (var = q^2 t per axis). Depth comes
// from a pressure sensor, so e has no vertical part. An optional fix every fix_period_s (a
// USBL / GPS surfacing) resets e to a normal draw of sd fix_sigma_m per horizontal axis. With
// fix_blend_s > 0 the estimate is not reset at once: the correction c = f - e a fix asks for is
// applied over the following steps as c (1 - exp(-t / fix_blend_s)), as a navigation filter's
// complementary fusion of a position fix with the velocity solution does (Fossen 2011,
// ch. 11; the drift goes on meanwhile), so a controller flying the estimate sees it slide to
// the fix instead of a step of the fix's size. 0: the jump.
//
// The controller of a vehicle works on p_hat, and a leader broadcasts p_hat; the metrics stay
// on the truth. The error is advanced once per integration step, seeded per vehicle from the
// scenario seed, so both engines draw the same sequence.
#pragma once

#include <cstdint>

#include "common/base/rng.hpp"
#include "common/base/types.hpp"

namespace auvsim {

struct NavigationSpec {
  enum class Model { kTruth, kDeadReckoning };
  Model model = Model::kTruth;
  double bias_sigma_mps = 0.0;  // sd of each horizontal body component of b (m/s)
  double noise_mps_rthz = 0.0;  // q (m/s/sqrt(Hz) = m/sqrt(s)): random-walk density
  double fix_period_s = 0.0;    // 0: no fixes
  double fix_sigma_m = 0.0;     // sd of a fix per horizontal axis (m)
  double fix_blend_s = 0.0;     // time constant a fix is blended in over (s); 0: a jump
};

class DeadReckoning {
 public:
  DeadReckoning(const NavigationSpec& spec, std::uint64_t seed, int vehicle_id);

  [[nodiscard]] bool enabled() const { return spec_.model != NavigationSpec::Model::kTruth; }
  /// p_hat - p, NED (m); zero for the truth model.
  [[nodiscard]] const Vec3& error() const { return e_; }
  /// The vehicle's velocity bias, body frame (m/s).
  [[nodiscard]] const Vec3& bias_B() const { return b_; }

  /// Integrates the error over one more step of dt, with the attitude R_NB at the step's end;
  /// a fix is taken at the first step ending at or after each multiple of fix_period_s.
  void Advance(double dt, const Mat3& R_NB);

  /// The seed of vehicle `id`'s navigation stream in a run seeded with `seed`.
  static std::uint64_t StreamSeed(std::uint64_t seed, int vehicle_id);

 private:
  NavigationSpec spec_;
  channel::Rng rng_;
  Vec3 b_ = Vec3::Zero();
  Vec3 e_ = Vec3::Zero();
  Vec3 pending_ = Vec3::Zero();  // the part of the last fix's correction not yet applied
  long steps_ = 0;               // steps integrated so far
  long fixes_ = 0;               // fixes taken so far
};

}  // namespace auvsim
