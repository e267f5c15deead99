// A small deterministic, portable random number generator and the distributions the channel
// model draws from. std:: distributions are not used because their algorithms differ between
// standard libraries, and the same seed must give the same fates everywhere.
//
// * SplitMix64 (Steele, Lea & Flood 2014) expands seeds and mixes hashes.
// * xoshiro256** (Blackman & Vigna 2018) is the stream generator.
// * Uniform, normal (Box-Muller), Pareto (inverse CDF) and Bernoulli are written here.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>

namespace auvsim::channel {

/// One SplitMix64 step: advances `state` and returns the next output.
constexpr std::uint64_t SplitMix64Next(std::uint64_t& state) {
  state += 0x9E3779B97F4A7C15ULL;
  std::uint64_t z = state;
  z = (z ^ (z >> 30U)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27U)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31U);
}

/// A bijective 64-bit mix (the first SplitMix64 output for state x).
constexpr std::uint64_t Mix64(std::uint64_t x) { return SplitMix64Next(x); }

/// Seed of the directed link src -> dst in a run seeded with `seed`. Order matters:
/// LinkSeed(s, 1, 2) != LinkSeed(s, 2, 1). For a fixed seed, distinct (src, dst) pairs give
/// distinct link seeds (Mix64 is a bijection).
constexpr std::uint64_t LinkSeed(std::uint64_t seed, int src, int dst) {
  const std::uint64_t key = (static_cast<std::uint64_t>(static_cast<std::uint32_t>(src)) << 32U) |
                            static_cast<std::uint64_t>(static_cast<std::uint32_t>(dst));
  return Mix64(Mix64(seed) ^ key);
}

/// xoshiro256**: 256-bit state, period 2^256 - 1, seeded through SplitMix64 (so any seed,
/// including 0, gives a valid non-zero state).
class Xoshiro256ss {
 public:
  using result_type = std::uint64_t;

  explicit constexpr Xoshiro256ss(std::uint64_t seed) {
    std::uint64_t sm = seed;
    for (auto& word : s_) word = SplitMix64Next(sm);
  }

  constexpr std::uint64_t operator()() {
    const std::uint64_t result = Rotl(s_[1] * 5U, 7) * 9U;
    const std::uint64_t t = s_[1] << 17U;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = Rotl(s_[3], 45);
    return result;
  }

  static constexpr std::uint64_t min() { return 0; }
  static constexpr std::uint64_t max() { return ~std::uint64_t{0}; }

  bool operator==(const Xoshiro256ss&) const = default;

 private:
  static constexpr std::uint64_t Rotl(std::uint64_t x, int k) {
    return (x << static_cast<unsigned>(k)) | (x >> static_cast<unsigned>(64 - k));
  }
  std::array<std::uint64_t, 4> s_{};
};

using Rng = Xoshiro256ss;

/// Uniform on [0, 1) with 53 random bits.
inline double Uniform01(Rng& g) { return static_cast<double>(g() >> 11U) * 0x1.0p-53; }

/// Uniform on [a, b).
inline double Uniform(Rng& g, double a, double b) { return a + (b - a) * Uniform01(g); }

/// True with probability p (p <= 0: never, p >= 1: always).
inline bool Bernoulli(Rng& g, double p) { return Uniform01(g) < p; }

/// Standard normal by Box-Muller (the cosine branch; two uniforms per draw, no cached state).
inline double StandardNormal(Rng& g) {
  const double u1 = 1.0 - Uniform01(g);  // (0, 1]: log is finite
  const double u2 = Uniform01(g);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

/// Normal with the given mean and standard deviation.
inline double Normal(Rng& g, double mean, double sd) { return mean + sd * StandardNormal(g); }

/// Pareto type I: support [scale, inf), P(X > x) = (scale / x)^shape. Mean shape*scale/(shape-1)
/// for shape > 1, median scale * 2^(1/shape).
inline double Pareto(Rng& g, double scale, double shape) {
  return scale / std::pow(1.0 - Uniform01(g), 1.0 / shape);  // 1 - U in (0, 1]
}

/// Standard normal CDF, Phi(z).
inline double StandardNormalCdf(double z) { return 0.5 * std::erfc(-z / std::numbers::sqrt2); }

}  // namespace auvsim::channel
