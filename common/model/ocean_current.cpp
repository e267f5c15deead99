#include "common/model/ocean_current.hpp"

#include <algorithm>
#include <cmath>

namespace auvsim {

std::uint64_t OceanCurrent::StreamSeed(std::uint64_t seed) {
  constexpr std::uint64_t kCurrentTag = 0x63757272656e74ULL;  // "current"
  return channel::Mix64(channel::Mix64(seed) ^ kCurrentTag);
}

OceanCurrent::OceanCurrent(const CurrentSpec& spec, std::uint64_t seed, double dt)
    : spec_(spec), dt_(dt), rng_(StreamSeed(seed)) {
  if (spec_.gm_sigma_mps > 0.0) {
    a_ = std::exp(-dt_ / spec_.gm_time_constant_s);
    scale_ = spec_.gm_sigma_mps * std::sqrt(-std::expm1(-2.0 * dt_ / spec_.gm_time_constant_s));
    // Start in the stationary distribution, so the statistics hold from t = 0.
    c0_ = Vec3(channel::StandardNormal(rng_), channel::StandardNormal(rng_), 0.0) *
          spec_.gm_sigma_mps;
    c1_ = Draw();
  }
}

Vec3 OceanCurrent::Draw() {
  const double n1 = channel::StandardNormal(rng_);
  const double n2 = channel::StandardNormal(rng_);
  return a_ * c0_ + scale_ * Vec3(n1, n2, 0.0);
}

Vec3 OceanCurrent::At(double t) const {
  if (spec_.gm_sigma_mps <= 0.0) return spec_.velocity_mps;
  const double s = std::clamp((t - t0_) / dt_, 0.0, 1.0);
  return spec_.velocity_mps + c0_ + s * (c1_ - c0_);
}

void OceanCurrent::Advance() {
  ++k_;
  t0_ = static_cast<double>(k_) * dt_;
  if (spec_.gm_sigma_mps <= 0.0) return;
  c0_ = c1_;
  c1_ = Draw();
}

}  // namespace auvsim
