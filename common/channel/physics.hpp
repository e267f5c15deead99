// Pure acoustic-channel physics: Thorp absorption, spreading loss, ambient noise, SNR, bit and
// packet error rates (docs/design.md "The link emulator's channel model"; Stojanovic 2007, the ns-3
// UAN module). Frequencies are in kHz (the formulas' unit), ranges in metres, levels in dB.
#pragma once

namespace auvsim::channel {

enum class Modulation {
  kBpsk,  // coherent BPSK: BER = 0.5 erfc(sqrt(Eb/N0))
  kQpsk,  // coherent (Gray) QPSK: same BER per bit as BPSK
  kBfsk,  // non-coherent binary FSK: BER = 0.5 exp(-Eb/N0 / 2)
};

/// Parameters of the physics loss model of one link (the `physics:` block of a profile).
struct PhysicsSpec {
  double source_level_db = 185.0;  // SL, dB re 1 uPa at 1 m
  double frequency_khz = 25.0;     // carrier (centre) frequency f
  double bandwidth_khz = 5.0;      // receiver noise bandwidth B
  double spreading_k = 1.5;        // spreading factor k ("practical" spreading)
  double shipping = 0.5;           // shipping activity s in [0, 1]
  double wind_mps = 0.0;           // wind speed w
  Modulation modulation = Modulation::kBfsk;

  bool operator==(const PhysicsSpec&) const = default;
};

/// Thorp absorption a(f) in dB/km: 0.11 f^2/(1+f^2) + 44 f^2/(4100+f^2) + 2.75e-4 f^2 + 0.003
/// for f >= 0.4 kHz, 0.002 + 0.11 f^2/(1+f^2) + 0.011 f^2 below.
double ThorpDbPerKm(double f_khz);

/// Ambient-noise PSD components, dB re 1 uPa^2/Hz (f in kHz, log = log10).
double TurbulenceNoiseDb(double f_khz);                 // 17 - 30 log f
double ShippingNoiseDb(double f_khz, double shipping);  // 40 + 20(s-0.5) + 26 log f - 60 log(f+.03)
double WindNoiseDb(double f_khz, double wind_mps);  // 50 + 7.5 sqrt(w) + 20 log f - 40 log(f+.4)
double ThermalNoiseDb(double f_khz);                // -15 + 20 log f

/// Total ambient-noise PSD NL(f), the four components summed in linear power.
double AmbientNoiseDb(double f_khz, double shipping, double wind_mps);

/// Transmission loss TL = 10 k log10(l_m) + l_km a(f), in dB. Ranges below the 1 m reference
/// distance of the source level are taken as 1 m (no spreading loss, 1 m of absorption).
double TransmissionLossDb(double range_m, double f_khz, double k = 1.5);

/// Signal-to-noise ratio at the receiver, dB: SL - TL(l, f) - (NL(f) + 10 log10(B_Hz)).
double SnrDb(const PhysicsSpec& phy, double range_m);

/// Eb/N0 (linear) from the SNR: SNR * B / bit_rate.
double EbN0(double snr_db, double bandwidth_khz, double bit_rate_bps);

/// Bit error rate for an Eb/N0 given as a linear ratio.
double BitErrorRate(Modulation modulation, double eb_n0);

/// PER = 1 - (1 - BER)^bits (independent bit errors, no coding).
double PacketErrorRate(double ber, int packet_bits);

/// PER of a packet of `packet_bits` sent at `bit_rate_bps` over `range_m`.
double PacketErrorRate(const PhysicsSpec& phy, double bit_rate_bps, int packet_bits,
                       double range_m);

/// The range (m) at which the PER equals `per`, by bisection in log-range on [1 m, 1000 km]
/// (PER grows monotonically with range). Returns 1 m if PER >= per already at 1 m, and
/// 1e6 m if PER < per still at 1000 km.
double RangeAtPer(const PhysicsSpec& phy, double bit_rate_bps, int packet_bits, double per = 0.5);

}  // namespace auvsim::channel
