// The communication design on one shared channel (common/channel/formation_medium.hpp,
// common/channel/encoding.hpp): who transmits, the formation TDMA schedule and its guard, the
// compact position message (bits, airtime, quantisation) and what each refuses.
#include "common/channel/formation_medium.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "common/base/rng.hpp"
#include "common/channel/channel_link.hpp"
#include "common/channel/encoding.hpp"
#include "common/channel/medium.hpp"
#include "common/config/config.hpp"
#include "common/engine/engine.hpp"
#include "common/experiments/scale_scenario.hpp"

namespace auvsim {
namespace {

const VehicleParams& Remus() {
  static const VehicleParams p = LoadVehicle(AUVSIM_SOURCE_DIR "/deploy/vehicles/remus100.yaml");
  return p;
}

Scenario Scale(int n, int branching, double duration_s = 20.0) {
  ScaleSpec spec;
  spec.vehicles = n;
  spec.branching = branching;
  spec.duration_s = duration_s;
  return MakeScaleScenario(spec, Remus());
}

// 5400 bit/s, 0.3 s preamble: the PSK preset's modem, protocol mode (no physics needed).
std::string ProfileText(const std::string& mac_extra, const std::string& modem_extra = "",
                        const std::string& tail = "") {
  return "name: design\nlatency_ms: 0\nsound_speed_mps: 1500\nmodem:\n  bit_rate_bps: 5400\n" +
         modem_extra +
         "medium:\n  mode: protocol\n  communication_range_m: 3000\n  preamble_ms: 300\n"
         "mac:\n  type: tdma\n" +
         mac_extra + tail;
}

channel::LinkProfile Profile(const std::string& mac_extra, const std::string& modem_extra = "",
                             const std::string& tail = "") {
  return channel::ParseLinkProfile(ProfileText(mac_extra, modem_extra, tail), "design.yaml");
}

const std::string kEncoding =
    "encoding:\n  id_max: 31\n  time_resolution_ms: 10\n  time_max_s: 600\n"
    "  north_min_m: -200\n  north_max_m: 200\n  east_min_m: -200\n  east_max_m: 200\n"
    "  down_min_m: 0\n  down_max_m: 50\n  position_resolution_m: 0.1\n";

TEST(TransmitSet, ListenedLeavesEveryoneButTheLeaderSilentInAStar) {
  const Scenario sc = Scale(12, 11);
  EXPECT_EQ(ListenedVehicles(sc), std::vector<int>{1});
  EngineOptions eo;
  eo.profile = Profile("  transmitters: listened\n  guard_range_m: 500\n", "  packet_bytes: 32\n");
  Engine engine(sc, eo);
  ASSERT_NE(engine.medium(), nullptr);
  EXPECT_EQ(engine.medium()->medium().mac().slots().size(), 1u);
  const RunRecord rec = engine.Run();
  ASSERT_EQ(rec.medium.nodes.size(), 12u);
  EXPECT_EQ(rec.medium.silent, 11);
  EXPECT_EQ(rec.medium.transmitters, "listened");
  for (const MediumNodeRecord& n : rec.medium.nodes) {
    EXPECT_EQ(n.transmits, n.id == 1) << n.id;
    EXPECT_EQ(n.sender.at("emissions") > 0, n.id == 1) << n.id;
  }
  // One slot of airtime + guard: the cycle is 12 times shorter than one slot per vehicle.
  const double airtime = 0.3 + 256.0 / 5400.0;
  EXPECT_NEAR(rec.medium.cycle_s, airtime + 500.0 / 1500.0, 1e-9);
}

TEST(TransmitSet, AllKeepsASlotForEveryVehicle) {
  const Scenario sc = Scale(6, 5);
  const ScenarioMedium m(Profile("  guard_range_m: 500\n", "  packet_bytes: 32\n"), sc);
  EXPECT_EQ(m.medium().mac().slots().size(), 6u);
  EXPECT_TRUE(m.medium().profile().mac.silent.empty());
}

// A chain 1 <- 2 <- 3 <- 4 at 8 m spacing (branching 1 puts one vehicle per grid cell in
// order): the leaders 1, 2, 3 transmit, in that order; the guard is the largest range between
// a transmitter and any vehicle plus the margin, computed here from the grid.
TEST(FormationTdma, LeadersFirstAndGuardFromTheFormation) {
  const Scenario sc = Scale(4, 1);
  const channel::LinkProfile p = ResolveFormationMedium(
      Profile("  transmitters: listened\n  schedule: formation\n  guard_margin_m: 10\n",
              "  packet_bytes: 32\n"),
      sc);
  ASSERT_EQ(p.mac.slots.size(), 3u);
  EXPECT_EQ(p.mac.slots[0].owner, 1);
  EXPECT_EQ(p.mac.slots[1].owner, 2);
  EXPECT_EQ(p.mac.slots[2].owner, 3);
  double range = 0.0;
  for (std::size_t i = 0; i < 3; ++i) {  // transmitters
    for (std::size_t j = 0; j < 4; ++j) {
      const double places =
          (sc.vehicles[i].initial.position_m - sc.vehicles[j].initial.position_m).norm();
      range = std::max(range, places);
    }
  }
  // The start jitter (0.5 m) is the only difference between places and starts.
  EXPECT_GT(range, 8.0);
  const double airtime = 0.3 + 256.0 / 5400.0;
  const double expected = airtime + (LargestExpectedRangeM(sc, {1, 2, 3}) + 10.0) / 1500.0;
  EXPECT_NEAR(LargestExpectedRangeM(sc, {1, 2, 3}), range, 1.0 + 1e-9);
  for (const auto& s : p.mac.slots) EXPECT_NEAR(s.length_s, expected, 1e-12);
  EXPECT_LT(expected, airtime + 0.05) << "tens of metres need tens of ms, not 0.33 s";
  const std::string cycle = DescribeCycle(p, sc);
  EXPECT_NE(cycle.find("3 slots"), std::string::npos) << cycle;
}

TEST(FormationTdma, RefusedWhenTheGuardExceedsItsBound) {
  const Scenario sc = Scale(12, 11);
  try {
    (void)ResolveFormationMedium(
        Profile("  schedule: formation\n  guard_margin_m: 1000\n  max_guard_s: 0.2\n",
                "  packet_bytes: 32\n"),
        sc);
    FAIL() << "a 0.68 s guard accepted under max_guard_s 0.2";
  } catch (const channel::ProfileError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("design.yaml"), std::string::npos) << what;
    EXPECT_NE(what.find("mac.max_guard_s"), std::string::npos) << what;
    EXPECT_NE(what.find("too wide"), std::string::npos) << what;
  }
}

TEST(Encoding, FieldBitsAreDcclsRule) {
  EXPECT_EQ(channel::FieldBits(-200.0, 200.0, 0.1), 12);  // 4001 values
  EXPECT_EQ(channel::FieldBits(0.0, 50.0, 0.1), 9);       // 501
  EXPECT_EQ(channel::FieldBits(0.0, 600.0, 0.01), 16);    // 60001
  EXPECT_EQ(channel::FieldBits(0.0, 31.0, 1.0), 5);       // 32
  EXPECT_EQ(channel::FieldBits(0.0, 32.0, 1.0), 6);       // 33
  EXPECT_EQ(channel::FieldBits(0.0, 0.0, 1.0), 0);        // one value
}

TEST(Encoding, PayloadAndAirtimeFollowFromTheFields) {
  const channel::LinkProfile e = Profile("  guard_range_m: 10\n", "", kEncoding);
  // 5 + 16 + 12 + 12 + 9 = 54 bits: 7 bytes instead of the 32 of a fixed frame.
  EXPECT_EQ(channel::EncodedBits(e.encoding).total(), 54);
  EXPECT_EQ(e.modem.packet_bits, 56);
  EXPECT_NEAR(channel::MediumAirtimeS(e), 0.3 + 56.0 / 5400.0, 1e-12);
  // And it reads back equal from its own YAML, which leaves the payload to the encoding (an
  // edited box then changes the payload instead of contradicting a written packet_bytes).
  const std::string text = channel::LinkProfileToYaml(e);
  EXPECT_EQ(text.find("packet_bytes"), std::string::npos) << text;
  EXPECT_EQ(channel::ParseLinkProfile(text, "again.yaml"), e);
}

TEST(Encoding, QuantisationErrorIsAtMostHalfTheResolutionPerAxis) {
  channel::EncodingSpec e;
  e.present = true;
  e.north_min_m = -200.0;
  e.north_max_m = 200.0;
  e.east_min_m = -200.0;
  e.east_max_m = 200.0;
  e.down_min_m = 0.0;
  e.down_max_m = 50.0;
  e.position_resolution_m = 0.1;
  channel::Rng rng(7);
  double worst = 0.0;
  for (int k = 0; k < 20000; ++k) {
    PositionSample s;
    s.p_N = Vec3(channel::Uniform(rng, -200, 200), channel::Uniform(rng, -200, 200),
                 channel::Uniform(rng, 0, 50));
    s.t_tx = channel::Uniform(rng, 0, 3000);
    const PositionSample q = channel::Quantise(e, s);
    for (int a = 0; a < 3; ++a) worst = std::max(worst, std::abs(q.p_N(a) - s.p_N(a)));
    EXPECT_LE(std::abs(q.t_tx - s.t_tx), 0.005 + 1e-9);
  }
  EXPECT_LE(worst, 0.05 + 1e-9);
  EXPECT_GT(worst, 0.045) << "20000 draws come close to the bound";
}

TEST(Encoding, TheReceiverGetsTheQuantisedPosition) {
  const channel::LinkProfile p = Profile("  guard_range_m: 10\n", "", kEncoding);
  channel::Medium m(p, {1, 2}, {{1, 2}}, 1);
  PositionSample s;
  s.src = 1;
  s.seq = 1;
  s.t_tx = 0.0;
  s.p_N = Vec3(3.14159, -2.71828, 5.0321);
  m.Offer(1, s, 0.0);
  const std::vector<Vec3> where = {Vec3(0, 0, 5), Vec3(-8, 0, 5)};
  std::vector<channel::MediumDelivery> got;
  for (double t = 0.0; t < 2.0 && got.empty(); t += 0.01) got = m.Advance(t, where);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_NEAR(got[0].sample.p_N.x(), 3.1, 1e-9);
  EXPECT_NEAR(got[0].sample.p_N.y(), -2.7, 1e-9);
  EXPECT_NEAR(got[0].sample.p_N.z(), 5.0, 1e-9);
}

void ExpectRefused(const std::string& text, const std::string& key, const std::string& why) {
  try {
    (void)channel::ParseLinkProfile(text, "bad.yaml");
    FAIL() << "accepted: " << key;
  } catch (const channel::ProfileError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("bad.yaml:"), std::string::npos) << what;
    EXPECT_NE(what.find(key), std::string::npos) << what;
    EXPECT_NE(what.find(why), std::string::npos) << what;
  }
}

TEST(Encoding, BadEncodingsAreRefusedWithFileLineAndKey) {
  const std::string mac = "  guard_range_m: 10\n";
  std::string zero = kEncoding;
  zero.replace(zero.find("position_resolution_m: 0.1"), 26, "position_resolution_m: 0");
  ExpectRefused(ProfileText(mac, "", zero), "encoding.position_resolution_m", "");
  std::string box = kEncoding;
  box.replace(box.find("north_max_m: 200"), 16, "north_max_m: -300");
  ExpectRefused(ProfileText(mac, "", box), "encoding.north_max_m", "must exceed");
  ExpectRefused(ProfileText(mac, "  max_payload_bytes: 4\n", kEncoding), "encoding",
                "over the modem's max_payload_bytes");
  ExpectRefused(ProfileText(mac, "  packet_bytes: 32\n", kEncoding), "modem.packet_bytes",
                "disagrees");
}

TEST(Encoding, ABoxThatDoesNotContainTheFormationIsRefused) {
  Scenario sc = Scale(4, 3, 300.0);  // the leader travels 335 m: out of the 200 m box
  const channel::LinkProfile p = Profile("  guard_range_m: 10\n", "", kEncoding);
  try {
    (void)ResolveFormationMedium(p, sc);
    FAIL() << "a formation leaving the box accepted";
  } catch (const channel::ProfileError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("design.yaml"), std::string::npos) << what;
    EXPECT_NE(what.find("encoding.north_max_m"), std::string::npos) << what;
    EXPECT_NE(what.find("does not contain"), std::string::npos) << what;
  }
  sc.duration_s = 60.0;
  EXPECT_NO_THROW((void)ResolveFormationMedium(p, sc));
}

// A distributed run's medium record has counters only; the summary completes it from the
// scenario's profile, as the in-process record has it.
TEST(TransmitSet, ADistributedRecordIsCompletedFromTheScenariosProfile) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("auvsim_fm_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "p.yaml") << ProfileText("  transmitters: listened\n  schedule: formation\n",
                                               "", kEncoding);
  Scenario sc = Scale(12, 11);
  sc.source_file = (dir / "s.yaml").string();
  sc.communication.link_profile = "p.yaml";
  EngineOptions eo;
  eo.profile = LoadScenarioProfile(sc);
  Engine engine(sc, eo);
  const MediumRecord in_process = engine.Run().medium;
  MediumRecord distributed = in_process;  // what the emulator's statistics leave
  distributed.transmitters.clear();
  distributed.silent = 0;
  distributed.schedule.clear();
  distributed.payload_bits = 0;
  distributed.encoded = false;
  for (MediumNodeRecord& n : distributed.nodes) n.transmits = true;
  CompleteMediumRecord(sc, distributed);
  EXPECT_EQ(distributed.transmitters, "listened");
  EXPECT_EQ(distributed.silent, 11);
  EXPECT_EQ(distributed.schedule, in_process.schedule);
  EXPECT_EQ(distributed.payload_bits, in_process.payload_bits);
  EXPECT_TRUE(distributed.encoded);
  for (std::size_t i = 0; i < distributed.nodes.size(); ++i) {
    EXPECT_EQ(distributed.nodes[i].transmits, in_process.nodes[i].transmits) << i;
  }
  // A record of another profile (a live change at the end) is left as it is.
  MediumRecord other = distributed;
  other.transmitters.clear();
  other.profile = "something_else";
  CompleteMediumRecord(sc, other);
  EXPECT_TRUE(other.transmitters.empty());
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace auvsim
