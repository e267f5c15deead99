#include "common/model/navigation.hpp"

#include <cmath>

namespace auvsim {

std::uint64_t DeadReckoning::StreamSeed(std::uint64_t seed, int vehicle_id) {
  constexpr std::uint64_t kNavTag = 0x6e61766967ULL;  // "navig"
  return channel::Mix64(channel::Mix64(seed ^ kNavTag) ^
                        static_cast<std::uint64_t>(static_cast<std::uint32_t>(vehicle_id)));
}

DeadReckoning::DeadReckoning(const NavigationSpec& spec, std::uint64_t seed, int vehicle_id)
    : spec_(spec), rng_(StreamSeed(seed, vehicle_id)) {
  if (!enabled()) return;
  b_ = Vec3(channel::StandardNormal(rng_), channel::StandardNormal(rng_), 0.0) *
       spec_.bias_sigma_mps;
}

void DeadReckoning::Advance(double dt, const Mat3& R_NB) {
  if (!enabled()) return;
  ++steps_;
  const double t_new = static_cast<double>(steps_) * dt;
  // White noise of density q averaged over dt has sd q / sqrt(dt); its integral, q sqrt(dt).
  const double sd = spec_.noise_mps_rthz / std::sqrt(dt);
  const Vec3 n(channel::StandardNormal(rng_) * sd, channel::StandardNormal(rng_) * sd,
               channel::StandardNormal(rng_) * sd);
  Vec3 de = R_NB * (b_ + n) * dt;
  de.z() = 0.0;  // depth is measured
  e_ += de;
  if (spec_.fix_blend_s > 0.0) {  // exact for a correction held over the step
    const Vec3 applied = pending_ * -std::expm1(-dt / spec_.fix_blend_s);
    e_ += applied;
    pending_ -= applied;
  }
  if (spec_.fix_period_s > 0.0) {
    const auto due = static_cast<long>(std::floor(t_new / spec_.fix_period_s + 1e-9));
    if (due > fixes_) {
      fixes_ = due;
      const Vec3 fix = Vec3(channel::StandardNormal(rng_), channel::StandardNormal(rng_), 0.0) *
                       spec_.fix_sigma_m;
      if (spec_.fix_blend_s > 0.0) {
        pending_ = fix - e_;  // a newer fix replaces what is left of the older one
      } else {
        e_ = fix;
      }
    }
  }
}

}  // namespace auvsim
