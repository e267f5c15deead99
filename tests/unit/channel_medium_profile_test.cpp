// The `medium:` and `mac:` blocks of a link profile (common/channel/medium_profile.cpp): the
// shared-medium presets in deploy/profiles load and mean what their comments say; every bad
// input is refused with file, line and key.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "common/channel/link_profile.hpp"
#include "common/channel/medium.hpp"

namespace auvsim::channel {
namespace {

const std::string kProfiles = std::string(AUVSIM_SOURCE_DIR) + "/deploy/profiles/";

const std::string kHead =
    "name: t\n"                         // 1
    "modem:\n"                          // 2
    "  bit_rate_bps: 80\n"              // 3
    "  packet_bytes: 32\n"              // 4
    "medium:\n"                         // 5
    "  mode: protocol\n"                // 6
    "  communication_range_m: 3000\n";  // 7

/// The single issue of parsing `text` (which must fail).
ProfileIssue OnlyIssue(const std::string& text) {
  try {
    ParseLinkProfile(text, "bad.yaml");
  } catch (const ProfileError& e) {
    EXPECT_EQ(e.issues().size(), 1U) << e.what();
    return e.issues().front();
  }
  ADD_FAILURE() << "accepted:\n" << text;
  return {};
}

TEST(MediumProfile, PresetsLoadWithTheirNumbers) {
  const LinkProfile fsk = LoadLinkProfile(kProfiles + "medium_tdma_fsk80.yaml");
  ASSERT_TRUE(fsk.medium.present);
  EXPECT_EQ(fsk.mac.type, MacType::kTdma);
  EXPECT_DOUBLE_EQ(MediumAirtimeS(fsk), 3.2);  // 256 bit / 80 bit/s
  const std::vector<int> ids = {1, 2, 3, 4, 5, 6};
  const MacSchedule tdma(fsk, ids, 1);
  EXPECT_NEAR(tdma.cycle_s(), 6 * (3.2 + 500.0 / 1500.0), 1e-12);  // 21.2 s
  const LinkProfile psk = LoadLinkProfile(kProfiles + "medium_tdma_psk.yaml");
  EXPECT_NEAR(MediumAirtimeS(psk), 0.3 + 256.0 / 5400.0, 1e-12);
  const LinkProfile evo = LoadLinkProfile(kProfiles + "medium_tdma_evologics.yaml");
  EXPECT_DOUBLE_EQ(MediumAirtimeS(evo), 0.5);
  EXPECT_EQ(LoadLinkProfile(kProfiles + "medium_aloha_evologics.yaml").mac.type, MacType::kAloha);
  const LinkProfile csma = LoadLinkProfile(kProfiles + "medium_csma_evologics.yaml");
  EXPECT_EQ(csma.mac.type, MacType::kCsma);
  EXPECT_DOUBLE_EQ(csma.mac.sense_threshold_db, 10.0);
  // The pipe presets are untouched: no medium.
  EXPECT_FALSE(LoadLinkProfile(kProfiles + "whoi_fsk80.yaml").medium.present);
}

TEST(MediumProfile, RoundTripsThroughYaml) {
  const LinkProfile p = ParseLinkProfile(kHead +
                                             "  interference_range_m: 4000\n"
                                             "  preamble_ms: 150\n  header_bytes: 4\n"
                                             "  transmit_during_reception: wait\n"
                                             "mac:\n  type: tdma\n  cycle_s: 20\n  slots:\n"
                                             "    - {owner: 2, length_s: 4}\n"
                                             "    - {owner: 1, start_s: 6, length_s: 5}\n",
                                         "rt.yaml");
  EXPECT_NEAR(MediumAirtimeS(p), 0.15 + (256.0 + 32.0) / 80.0, 1e-12);
  EXPECT_EQ(p.medium.transmit_during_reception, TransmitPolicy::kWait);
  ASSERT_EQ(p.mac.slots.size(), 2U);
  EXPECT_EQ(p.mac.slots[1].start_s, 6.0);
  EXPECT_EQ(ParseLinkProfile(LinkProfileToYaml(p), "again.yaml"), p);
  const MacSchedule s(p, {1, 2}, 1);
  EXPECT_DOUBLE_EQ(s.cycle_s(), 20.0);
  const auto w = s.NextSlot(0, 7.0);  // vehicle 1's slot [6, 11) of the next cycle
  ASSERT_TRUE(w.has_value());
  EXPECT_DOUBLE_EQ(w->start, 26.0);
}

TEST(MediumProfileErrors, UnknownMac) {
  const ProfileIssue i = OnlyIssue(kHead + "mac:\n  type: polling\n");
  EXPECT_EQ(i.file, "bad.yaml");
  EXPECT_EQ(i.line, 9);
  EXPECT_EQ(i.key_path, "mac.type");
  EXPECT_NE(i.message.find("unknown value 'polling'"), std::string::npos) << i.message;
  EXPECT_NE(i.message.find("tdma, aloha, slotted_aloha, csma"), std::string::npos);
}

TEST(MediumProfileErrors, SlotShorterThanTheAirtime) {
  const ProfileIssue i =
      OnlyIssue(kHead + "mac:\n  type: tdma\n  slots:\n" + "    - {owner: 1, length_s: 4}\n" +
                "    - {owner: 2, length_s: 3}\n");
  EXPECT_EQ(i.line, 12);
  EXPECT_EQ(i.key_path, "mac.slots[1].length_s");
  EXPECT_NE(i.message.find("shorter than the airtime (3.2 s)"), std::string::npos) << i.message;
}

TEST(MediumProfileErrors, OverlappingSlots) {
  const ProfileIssue i =
      OnlyIssue(kHead + "mac:\n  type: tdma\n  slots:\n" + "    - {owner: 1, length_s: 4}\n" +
                "    - {owner: 2, start_s: 3.5, length_s: 4}\n");
  EXPECT_EQ(i.line, 12);
  EXPECT_EQ(i.key_path, "mac.slots[1].start_s");
  EXPECT_NE(i.message.find("overlaps the previous one"), std::string::npos) << i.message;
}

TEST(MediumProfileErrors, NegativeThreshold) {
  const std::string physics =
      "physics:\n  source_level_db: 185\n  frequency_khz: 25\n  bandwidth_khz: 4\n"
      "  modulation: bfsk\n";
  const ProfileIssue i =
      OnlyIssue("name: t\nmodem:\n  bit_rate_bps: 80\n  packet_bytes: 32\n" + physics +
                "medium:\n  mode: physics\n  sinr_threshold_db: -3\nmac:\n  type: aloha\n");
  EXPECT_EQ(i.line, 12);
  EXPECT_EQ(i.key_path, "medium.sinr_threshold_db");
  EXPECT_NE(i.message.find("must be >= 0, got -3"), std::string::npos) << i.message;
  const ProfileIssue c = OnlyIssue(kHead + "mac:\n  type: csma\n  sense_threshold_db: -1\n");
  EXPECT_EQ(c.line, 10);
  EXPECT_EQ(c.key_path, "mac.sense_threshold_db");
}

TEST(MediumProfileErrors, NoiseOffsetBeyondAHundredDb) {
  const std::string head =
      "name: t\nmodem:\n  bit_rate_bps: 80\n  packet_bytes: 32\nphysics:\n"
      "  source_level_db: 185\n  frequency_khz: 25\n  bandwidth_khz: 4\n  modulation: bfsk\n"
      "medium:\n  mode: physics\n  noise_offset_db: ";
  for (const char* bad : {"100.5", "-1e3", ".nan", ".inf"}) {
    const ProfileIssue i = OnlyIssue(head + bad + "\nmac:\n  type: aloha\n");
    EXPECT_EQ(i.line, 12) << bad;
    EXPECT_EQ(i.key_path, "medium.noise_offset_db") << bad;
  }
  EXPECT_NE(OnlyIssue(head + "101\nmac:\n  type: aloha\n").message.find("within [-100, 100] dB"),
            std::string::npos);
  EXPECT_EQ(
      ParseLinkProfile(head + "-100\nmac:\n  type: aloha\n", "ok.yaml").medium.noise_offset_db,
      -100.0);
}

// A header beyond 1 MiB is refused with the bound (not silently cut to it).
TEST(MediumProfileErrors, HeaderBeyondAMebibyte) {
  const ProfileIssue i = OnlyIssue(kHead + "  header_bytes: 2000000\nmac:\n  type: aloha\n");
  EXPECT_EQ(i.line, 8);
  EXPECT_EQ(i.key_path, "medium.header_bytes");
  EXPECT_NE(i.message.find("must be <= 1048576, got 2000000"), std::string::npos) << i.message;
  EXPECT_EQ(ParseLinkProfile(kHead + "  header_bytes: 1048576\nmac:\n  type: aloha\n", "ok.yaml")
                .medium.header_bits,
            8 << 20);
}

TEST(MediumProfileErrors, SlotOwnerThatIsNoVehicle) {
  const LinkProfile p =
      ParseLinkProfile(kHead + "mac:\n  type: tdma\n  slots:\n" +
                           "    - {owner: 1, length_s: 4}\n" + "    - {owner: 9, length_s: 4}\n",
                       "owners.yaml");
  const std::vector<ProfileIssue> issues = CheckMediumVehicles(p, {1, 2, 3});
  ASSERT_EQ(issues.size(), 1U);
  EXPECT_EQ(ToString(issues[0]),
            "owners.yaml:12: mac.slots[1].owner: slot owner 9 is not a vehicle of the scenario");
  EXPECT_THROW(Medium(p, {1, 2, 3}, {}, 1), ProfileError);
  EXPECT_TRUE(CheckMediumVehicles(p, {1, 9}).empty());
}

TEST(MediumProfileErrors, BlocksThatNeedEachOther) {
  EXPECT_EQ(OnlyIssue("name: t\nmac:\n  type: aloha\n").key_path, "mac");
  EXPECT_EQ(OnlyIssue(kHead).key_path, "medium");  // no mac
  const ProfileIssue modem = OnlyIssue(
      "name: t\nmedium:\n  mode: protocol\n  communication_range_m: 10\nmac:\n  type: aloha\n");
  EXPECT_NE(modem.message.find("needs a modem block"), std::string::npos);
  const ProfileIssue physics = OnlyIssue(
      "name: t\nmodem:\n  bit_rate_bps: 80\nmedium:\n  mode: physics\nmac:\n"
      "  type: aloha\n");
  EXPECT_NE(physics.message.find("needs a physics block"), std::string::npos);
  const ProfileIssue queue = OnlyIssue(
      "name: t\nmodem:\n  bit_rate_bps: 80\n  queue_limit: 2\nmedium:\n"
      "  mode: protocol\n  communication_range_m: 10\nmac:\n  type: aloha\n");
  EXPECT_EQ(queue.key_path, "modem.queue_limit");
}

TEST(MediumProfileErrors, KeysOfTheOtherModeOrMac) {
  const ProfileIssue i = OnlyIssue(kHead + "  sinr_threshold_db: 10\nmac:\n  type: aloha\n");
  EXPECT_EQ(i.key_path, "medium.sinr_threshold_db");
  EXPECT_NE(i.message.find("does not apply"), std::string::npos);
  const ProfileIssue j = OnlyIssue(kHead + "mac:\n  type: aloha\n  probability: 0.5\n");
  EXPECT_EQ(j.key_path, "mac.probability");
  const ProfileIssue k = OnlyIssue(kHead + "  interference_range_m: 100\nmac:\n  type: aloha\n");
  EXPECT_NE(k.message.find("must be >= communication_range_m"), std::string::npos);
}

TEST(MediumProfileErrors, RefusedLiveChangeLeavesTheMediumAsItWas) {
  const LinkProfile good = ParseLinkProfile(kHead + "mac:\n  type: tdma\n", "good.yaml");
  Medium m(good, {1, 2, 3}, {}, 1);
  const LinkProfile unknown_owner = ParseLinkProfile(
      kHead + "mac:\n  type: tdma\n  slots:\n    - {owner: 7, length_s: 4}\n", "owner7.yaml");
  EXPECT_FALSE(m.SetProfile(unknown_owner).empty());
  EXPECT_FALSE(m.SetProfile(IdealProfile()).empty());  // no medium block
  EXPECT_EQ(m.profile(), good);
  EXPECT_NEAR(m.mac().cycle_s(), 3 * 3.2, 1e-12);
  const LinkProfile aloha = ParseLinkProfile(kHead + "mac:\n  type: aloha\n", "aloha.yaml");
  EXPECT_TRUE(m.SetProfile(aloha).empty());
  EXPECT_EQ(m.mac().type(), MacType::kAloha);
}

}  // namespace
}  // namespace auvsim::channel
