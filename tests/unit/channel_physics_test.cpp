// Acoustic physics of the channel model: golden values from docs/design.md (Stojanovic 2007,
// ns-3 UAN) and monotonicity; the 50 % PER range of every modem preset is printed.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <string>

#include "common/channel/link_profile.hpp"
#include "common/channel/physics.hpp"

namespace auvsim::channel {
namespace {

const std::filesystem::path kProfiles =
    std::filesystem::path(AUVSIM_SOURCE_DIR) / "deploy" / "profiles";

// docs/design.md quotes the golden values to 3 decimals (dB/km) and 2 decimals (dB): the tolerances
// are half a unit of the last printed digit, rounded up.
TEST(ChannelPhysics, ThorpGoldenValues) {
  EXPECT_NEAR(ThorpDbPerKm(10.0), 1.187, 0.001);
  EXPECT_NEAR(ThorpDbPerKm(25.0), 6.105, 0.001);
}

TEST(ChannelPhysics, ThorpLowFrequencyBranch) {
  // Below 0.4 kHz: 0.002 + 0.11 f^2/(1+f^2) + 0.011 f^2.
  const double f = 0.2;
  EXPECT_DOUBLE_EQ(ThorpDbPerKm(f), 0.002 + 0.11 * 0.04 / 1.04 + 0.011 * 0.04);
  // The two branches nearly meet at 0.4 kHz (within 0.01 dB/km).
  EXPECT_NEAR(ThorpDbPerKm(0.3999999), ThorpDbPerKm(0.4), 0.01);
}

TEST(ChannelPhysics, ThorpGrowsWithFrequency) {
  double prev = ThorpDbPerKm(0.5);
  for (double f = 1.0; f <= 100.0; f += 1.0) {
    const double a = ThorpDbPerKm(f);
    EXPECT_GT(a, prev) << "f = " << f;
    prev = a;
  }
}

TEST(ChannelPhysics, AmbientNoiseGoldenValue) {
  EXPECT_NEAR(AmbientNoiseDb(10.0, 0.5, 0.0), 29.35, 0.01);
}

TEST(ChannelPhysics, AmbientNoiseIsPowerSumOfComponents) {
  const double f = 5.0, s = 0.8, w = 6.0;
  const double sum =
      std::pow(10.0, TurbulenceNoiseDb(f) / 10) + std::pow(10.0, ShippingNoiseDb(f, s) / 10) +
      std::pow(10.0, WindNoiseDb(f, w) / 10) + std::pow(10.0, ThermalNoiseDb(f) / 10);
  EXPECT_NEAR(AmbientNoiseDb(f, s, w), 10.0 * std::log10(sum), 1e-12);
  // Each component is below the total, and more shipping / wind means more noise.
  EXPECT_LT(WindNoiseDb(f, w), AmbientNoiseDb(f, s, w));
  EXPECT_GT(AmbientNoiseDb(f, 1.0, w), AmbientNoiseDb(f, 0.0, w));
  EXPECT_GT(AmbientNoiseDb(f, s, 15.0), AmbientNoiseDb(f, s, 0.0));
}

TEST(ChannelPhysics, TransmissionLoss) {
  // 1 km at 10 kHz, k = 1.5: 15 log10(1000) + 1 km * a(10) = 45 + 1.187 dB.
  EXPECT_NEAR(TransmissionLossDb(1000.0, 10.0, 1.5), 45.0 + ThorpDbPerKm(10.0), 1e-12);
  // Spherical spreading (k = 2) at 100 m.
  EXPECT_NEAR(TransmissionLossDb(100.0, 10.0, 2.0), 40.0 + 0.1 * ThorpDbPerKm(10.0), 1e-12);
  // Below the 1 m reference distance: no spreading loss, the absorption of 1 m.
  EXPECT_DOUBLE_EQ(TransmissionLossDb(0.0, 10.0, 1.5), 1e-3 * ThorpDbPerKm(10.0));
  EXPECT_DOUBLE_EQ(TransmissionLossDb(0.5, 10.0, 1.5), TransmissionLossDb(1.0, 10.0, 1.5));
}

TEST(ChannelPhysics, SnrFormula) {
  PhysicsSpec phy;
  phy.source_level_db = 180.0;
  phy.frequency_khz = 10.0;
  phy.bandwidth_khz = 2.0;
  phy.shipping = 0.5;
  phy.wind_mps = 0.0;
  const double expected = 180.0 - TransmissionLossDb(2000.0, 10.0, 1.5) -
                          (AmbientNoiseDb(10.0, 0.5, 0.0) + 10.0 * std::log10(2000.0));
  EXPECT_NEAR(SnrDb(phy, 2000.0), expected, 1e-12);
  // Eb/N0 = SNR * B / R: 0 dB SNR, B = 2 kHz, R = 500 bit/s -> 4.
  EXPECT_NEAR(EbN0(0.0, 2.0, 500.0), 4.0, 1e-12);
}

TEST(ChannelPhysics, BitErrorRates) {
  // Textbook anchor: coherent BPSK reaches BER 1e-5 near Eb/N0 = 9.6 dB (within 10 %).
  const double eb_n0 = std::pow(10.0, 0.96);
  EXPECT_NEAR(BitErrorRate(Modulation::kBpsk, eb_n0), 1e-5, 1e-6);
  EXPECT_DOUBLE_EQ(BitErrorRate(Modulation::kQpsk, eb_n0), BitErrorRate(Modulation::kBpsk, eb_n0));
  EXPECT_DOUBLE_EQ(BitErrorRate(Modulation::kBfsk, 4.0), 0.5 * std::exp(-2.0));
  // No signal: a coin toss.
  EXPECT_DOUBLE_EQ(BitErrorRate(Modulation::kBpsk, 0.0), 0.5);
  EXPECT_DOUBLE_EQ(BitErrorRate(Modulation::kBfsk, 0.0), 0.5);
  // Non-coherent FSK needs more energy per bit than coherent PSK.
  EXPECT_GT(BitErrorRate(Modulation::kBfsk, 10.0), BitErrorRate(Modulation::kBpsk, 10.0));
}

TEST(ChannelPhysics, PacketErrorRate) {
  EXPECT_DOUBLE_EQ(PacketErrorRate(0.0, 256), 0.0);
  EXPECT_DOUBLE_EQ(PacketErrorRate(1.0, 256), 1.0);
  EXPECT_NEAR(PacketErrorRate(0.01, 1), 0.01, 1e-15);
  EXPECT_NEAR(PacketErrorRate(0.01, 256), 1.0 - std::pow(0.99, 256), 1e-12);
  // Small BER: PER ~ n BER (relative error ~ n BER / 2).
  EXPECT_NEAR(PacketErrorRate(1e-9, 256), 256e-9, 1e-12);
}

void ExpectPerMonotone(const PhysicsSpec& phy, double bit_rate, int bits) {
  double prev = -1.0;
  for (double r = 1.0; r <= 1e5; r *= 1.05) {
    const double per = PacketErrorRate(phy, bit_rate, bits, r);
    ASSERT_GE(per, prev) << "range " << r << " m";
    ASSERT_GE(per, 0.0);
    ASSERT_LE(per, 1.0);
    prev = per;
  }
  EXPECT_GT(prev, 0.99) << "at 100 km every packet should be lost";
}

TEST(ChannelPhysics, PerGrowsMonotonicallyWithRange) {
  for (const Modulation m : {Modulation::kBpsk, Modulation::kQpsk, Modulation::kBfsk}) {
    PhysicsSpec phy;
    phy.modulation = m;
    ExpectPerMonotone(phy, 80.0, 256);
    ExpectPerMonotone(phy, 5400.0, 256);
  }
}

TEST(ChannelPhysics, RangeAtPerSolvesForTheRequestedPer) {
  PhysicsSpec phy;
  for (const double per : {0.1, 0.5, 0.9}) {
    const double r = RangeAtPer(phy, 80.0, 256, per);
    EXPECT_NEAR(PacketErrorRate(phy, 80.0, 256, r), per, 1e-6) << "per " << per;
  }
  // Faster signalling (less energy per bit) reaches less far.
  EXPECT_LT(RangeAtPer(phy, 5400.0, 256), RangeAtPer(phy, 80.0, 256));
  // A louder source reaches further.
  PhysicsSpec loud = phy;
  loud.source_level_db += 10.0;
  EXPECT_GT(RangeAtPer(loud, 80.0, 256), RangeAtPer(phy, 80.0, 256));
}

TEST(ChannelPhysics, ModemPresets50PercentRange) {
  for (const char* name : {"whoi_fsk80", "whoi_psk5400", "evologics_s2c", "harsh"}) {
    const LinkProfile p = LoadLinkProfile(kProfiles / (std::string(name) + ".yaml"));
    ASSERT_TRUE(p.physics_enabled) << name;
    const double r50 = RangeAtPer(p, 0.5);
    EXPECT_NEAR(PacketErrorRate(p, r50), 0.5, 1e-6) << name;
    // PER grows monotonically with range for the preset too.
    ExpectPerMonotone(p.physics, p.modem.bit_rate_bps, p.modem.packet_bits);
    EXPECT_GT(r50, 100.0) << name;
    EXPECT_LT(r50, 1e5) << name;
    std::cout << "[ preset ] " << name << ": PER = 50 % at " << r50 << " m (airtime "
              << p.modem.AirtimeS() << " s, SNR there " << SnrDb(p.physics, r50) << " dB)\n";
    ::testing::Test::RecordProperty(std::string("range_at_per50_m.") + name, std::to_string(r50));
  }
}

TEST(ChannelPhysics, ProfileWithoutPhysicsHasNoPerRange) {
  EXPECT_DOUBLE_EQ(PacketErrorRate(IdealProfile(), 1e4), 0.0);
  EXPECT_THROW(RangeAtPer(IdealProfile(), 0.5), std::invalid_argument);
}

}  // namespace
}  // namespace auvsim::channel
