#include "common/channel/physics.hpp"

#include <algorithm>
#include <cmath>

namespace auvsim::channel {

double ThorpDbPerKm(double f_khz) {
  const double f2 = f_khz * f_khz;
  if (f_khz >= 0.4) {
    return 0.11 * f2 / (1.0 + f2) + 44.0 * f2 / (4100.0 + f2) + 2.75e-4 * f2 + 0.003;
  }
  return 0.002 + 0.11 * f2 / (1.0 + f2) + 0.011 * f2;
}

double TurbulenceNoiseDb(double f_khz) { return 17.0 - 30.0 * std::log10(f_khz); }

double ShippingNoiseDb(double f_khz, double shipping) {
  return 40.0 + 20.0 * (shipping - 0.5) + 26.0 * std::log10(f_khz) -
         60.0 * std::log10(f_khz + 0.03);
}

double WindNoiseDb(double f_khz, double wind_mps) {
  return 50.0 + 7.5 * std::sqrt(wind_mps) + 20.0 * std::log10(f_khz) -
         40.0 * std::log10(f_khz + 0.4);
}

double ThermalNoiseDb(double f_khz) { return -15.0 + 20.0 * std::log10(f_khz); }

double AmbientNoiseDb(double f_khz, double shipping, double wind_mps) {
  const auto lin = [](double db) { return std::pow(10.0, db / 10.0); };
  const double total = lin(TurbulenceNoiseDb(f_khz)) + lin(ShippingNoiseDb(f_khz, shipping)) +
                       lin(WindNoiseDb(f_khz, wind_mps)) + lin(ThermalNoiseDb(f_khz));
  return 10.0 * std::log10(total);
}

double TransmissionLossDb(double range_m, double f_khz, double k) {
  const double l_m = std::max(range_m, 1.0);
  return 10.0 * k * std::log10(l_m) + (l_m / 1000.0) * ThorpDbPerKm(f_khz);
}

double SnrDb(const PhysicsSpec& phy, double range_m) {
  const double noise_db = AmbientNoiseDb(phy.frequency_khz, phy.shipping, phy.wind_mps) +
                          10.0 * std::log10(phy.bandwidth_khz * 1000.0);
  return phy.source_level_db - TransmissionLossDb(range_m, phy.frequency_khz, phy.spreading_k) -
         noise_db;
}

double EbN0(double snr_db, double bandwidth_khz, double bit_rate_bps) {
  return std::pow(10.0, snr_db / 10.0) * bandwidth_khz * 1000.0 / bit_rate_bps;
}

double BitErrorRate(Modulation modulation, double eb_n0) {
  const double x = std::max(eb_n0, 0.0);
  switch (modulation) {
    case Modulation::kBpsk:
    case Modulation::kQpsk:
      return 0.5 * std::erfc(std::sqrt(x));
    case Modulation::kBfsk:
      return 0.5 * std::exp(-0.5 * x);
  }
  return 0.5;
}

double PacketErrorRate(double ber, int packet_bits) {
  const double b = std::clamp(ber, 0.0, 1.0);
  if (b >= 1.0) return packet_bits > 0 ? 1.0 : 0.0;
  // 1 - (1 - b)^n, computed without cancellation for tiny b.
  return -std::expm1(static_cast<double>(packet_bits) * std::log1p(-b));
}

double PacketErrorRate(const PhysicsSpec& phy, double bit_rate_bps, int packet_bits,
                       double range_m) {
  const double eb_n0 = EbN0(SnrDb(phy, range_m), phy.bandwidth_khz, bit_rate_bps);
  return PacketErrorRate(BitErrorRate(phy.modulation, eb_n0), packet_bits);
}

double RangeAtPer(const PhysicsSpec& phy, double bit_rate_bps, int packet_bits, double per) {
  constexpr double kMinRange = 1.0;
  constexpr double kMaxRange = 1.0e6;
  const auto f = [&](double r) { return PacketErrorRate(phy, bit_rate_bps, packet_bits, r); };
  if (f(kMinRange) >= per) return kMinRange;
  if (f(kMaxRange) < per) return kMaxRange;
  double lo = std::log(kMinRange);  // PER(lo) < per
  double hi = std::log(kMaxRange);  // PER(hi) >= per
  for (int i = 0; i < 200 && hi - lo > 1e-12; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (f(std::exp(mid)) < per) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return std::exp(0.5 * (lo + hi));
}

}  // namespace auvsim::channel
