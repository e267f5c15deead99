// The scheduling of link profiles shared by the in-process engine and the link emulator:
// selectors, profile references, and which link runs which profile when.
#include "common/channel/link_schedule.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "common/channel/link_profile.hpp"
#include "common/config/config.hpp"
#include "common/engine/engine.hpp"

namespace auvsim {
namespace {

std::string Src(const std::string& rel) { return std::string(AUVSIM_SOURCE_DIR) + "/" + rel; }

// 1 -> 2, 2 -> 3, 1 -> 4.
const std::vector<LinkKey> kLinks = {{1, 2}, {2, 3}, {1, 4}};

channel::LinkProfile Named(const std::string& name, double loss = 0.0) {
  channel::LinkProfile p = channel::IdealProfile();
  p.name = name;
  if (loss > 0.0) {
    p.loss.model = channel::RandomLossModel::kBernoulli;
    p.loss.probability = loss;
  }
  return p;
}

TEST(LinkSelect, AllOneLinkAndVehicle) {
  EXPECT_EQ(SelectLinks("all", kLinks).links, (std::vector<std::size_t>{0, 1, 2}));
  EXPECT_EQ(SelectLinks("*", kLinks).links, (std::vector<std::size_t>{0, 1, 2}));
  EXPECT_EQ(SelectLinks("2-3", kLinks).links, (std::vector<std::size_t>{1}));
  EXPECT_EQ(SelectLinks("vehicle:2", kLinks).links, (std::vector<std::size_t>{0, 1}));
  EXPECT_EQ(SelectLinks("vehicle:4", kLinks).links, (std::vector<std::size_t>{2}));
  EXPECT_EQ(SelectLinks("vehicle:1", kLinks).links, (std::vector<std::size_t>{0, 2}));
}

TEST(LinkSelect, RefusesWhatIsNotThere) {
  const auto reverse = SelectLinks("2-1", kLinks);
  EXPECT_FALSE(reverse.ok());
  EXPECT_NE(reverse.error.find("no link 2-1"), std::string::npos) << reverse.error;
  EXPECT_NE(reverse.error.find("1-2 2-3 1-4"), std::string::npos) << "lists the links";
  EXPECT_FALSE(SelectLinks("vehicle:9", kLinks).ok());
  for (const char* bad : {"", "1", "1-", "-2", "a-b", "1-2-3", "vehicle:", "vehicle:x", "every"}) {
    const auto s = SelectLinks(bad, kLinks);
    EXPECT_FALSE(s.ok()) << "'" << bad << "' accepted";
    EXPECT_TRUE(s.links.empty()) << bad;
  }
  EXPECT_NE(SelectLinks("1-2-3", kLinks).error.find("bad selector"), std::string::npos);
}

TEST(LinkSelect, ScenarioLinksAreLeaderToFollower) {
  const Scenario sc = LoadScenario(Src("tests/data/dds_pair.yaml"));
  EXPECT_EQ(ScenarioLinks(sc), (std::vector<LinkKey>{{1, 2}, {2, 3}}));
  EXPECT_EQ(LinkName({1, 2}), "1-2");
}

TEST(LinkScheduler, BaseUntilAnOverrideThenBackAfterItsDuration) {
  LinkScheduler s(kLinks, Named("base"));
  s.Add(10.0, 5.0, {0}, Named("blackout", 1.0), "test");
  EXPECT_DOUBLE_EQ(s.NextChange(), 10.0);
  EXPECT_TRUE(s.Advance(0.0).empty());
  EXPECT_TRUE(s.Advance(9.99).empty());
  EXPECT_EQ(s.Active(0).name, "base");
  auto on = s.Advance(10.0);
  ASSERT_EQ(on.size(), 1U);
  EXPECT_EQ(on[0].t, 10.0);
  EXPECT_EQ(on[0].link, 0U);
  EXPECT_EQ(on[0].from, "base");
  EXPECT_EQ(on[0].to, "blackout");
  EXPECT_EQ(on[0].Describe(), "1-2 -> blackout");
  EXPECT_EQ(on[0].profile->loss.probability, 1.0);
  EXPECT_EQ(s.Active(0).name, "blackout");
  EXPECT_EQ(s.Active(1).name, "base") << "other links unchanged";
  EXPECT_DOUBLE_EQ(s.NextChange(), 15.0);
  EXPECT_TRUE(s.Advance(14.999).empty());
  auto off = s.Advance(15.0);
  ASSERT_EQ(off.size(), 1U);
  EXPECT_EQ(off[0].to, "base");
  EXPECT_EQ(off[0].origin, "end of test");
  EXPECT_TRUE(std::isinf(s.NextChange()));
}

TEST(LinkScheduler, ShortOverrideBetweenTwoCallsIsStillSeen) {
  LinkScheduler s(kLinks, Named("base"));
  s.Add(1.0, 0.5, {1}, Named("blip"), "test");
  const auto c = s.Advance(10.0);
  ASSERT_EQ(c.size(), 2U);
  EXPECT_EQ(c[0].t, 1.0);
  EXPECT_EQ(c[0].to, "blip");
  EXPECT_EQ(c[1].t, 1.5);
  EXPECT_EQ(c[1].to, "base");
}

TEST(LinkScheduler, UntilClearedAndClearOnlyTheSelectedLinks) {
  LinkScheduler s(kLinks, Named("base"));
  s.Add(2.0, std::nullopt, {0, 1, 2}, Named("harsh"), "cmd1");
  EXPECT_EQ(s.Advance(2.0).size(), 3U);
  EXPECT_TRUE(s.Advance(1000.0).empty()) << "until cleared";
  s.Clear(1000.0, {1}, "cmd2");
  const auto c = s.Advance(1000.0);
  ASSERT_EQ(c.size(), 1U);
  EXPECT_EQ(c[0].link, 1U);
  EXPECT_EQ(c[0].to, "base");
  EXPECT_EQ(c[0].origin, "cmd2");
  EXPECT_EQ(s.Active(0).name, "harsh");
  EXPECT_EQ(s.Active(2).name, "harsh");
}

TEST(LinkScheduler, LatestStartWinsAndTheEarlierResumesAfterIt) {
  LinkScheduler s(kLinks, Named("base"));
  s.Add(0.0, 100.0, {0}, Named("long"), "a");
  s.Add(10.0, 5.0, {0}, Named("short"), "b");
  s.Advance(0.0);
  EXPECT_EQ(s.Active(0).name, "long");
  s.Advance(12.0);
  EXPECT_EQ(s.Active(0).name, "short");
  const auto c = s.Advance(20.0);
  ASSERT_EQ(c.size(), 1U);
  EXPECT_EQ(c[0].from, "short");
  EXPECT_EQ(c[0].to, "long");
  s.Advance(100.0);
  EXPECT_EQ(s.Active(0).name, "base");
}

TEST(LinkScheduler, AnOverrideAddedLateTakesEffectAtOnce) {
  LinkScheduler s(kLinks, Named("base"));
  s.Advance(50.0);
  s.Add(40.0, 30.0, {2}, Named("late"), "cmd");  // started "in the past"
  const auto c = s.Advance(50.1);
  ASSERT_EQ(c.size(), 1U);
  EXPECT_EQ(c[0].to, "late");
  EXPECT_GE(c[0].t, 50.0);
  s.Advance(70.0);
  EXPECT_EQ(s.Active(2).name, "base") << "its window still ends at 40 + 30";
}

TEST(LinkScheduler, RejectsBadInput) {
  LinkScheduler s(kLinks, Named("base"));
  EXPECT_THROW(s.Add(0.0, 0.0, {0}, Named("x"), "t"), std::invalid_argument);
  EXPECT_THROW(s.Add(0.0, std::nullopt, {7}, Named("x"), "t"), std::out_of_range);
}

TEST(LinkProfileArgument, InlineNameAndErrors) {
  const auto dirs = ProfileSearchDirs(Src("deploy/scenarios/prism_forward.yaml"));
  const auto named = ParseProfileArgument("blackout_30s", dirs, "arg");
  EXPECT_EQ(named.name, "blackout_30s");
  EXPECT_EQ(ParseProfileArgument("ideal", dirs, "arg"), channel::IdealProfile());
  const auto inline_p =
      ParseProfileArgument("loss: {model: bernoulli, probability: 1}", dirs, "arg", "dflt");
  EXPECT_EQ(inline_p.name, "dflt");
  EXPECT_EQ(inline_p.loss.probability, 1.0);
  const auto with_name = ParseProfileArgument("name: x\nlatency_ms: 5\n", dirs, "arg");
  EXPECT_EQ(with_name.name, "x");
  EXPECT_DOUBLE_EQ(with_name.latency_s, 0.005);
  // "name:" only inside another value is no name: the default applies.
  EXPECT_EQ(ParseProfileArgument("description: 'no name: here'\n", dirs, "arg", "dflt").name,
            "dflt");
  EXPECT_THROW(ParseProfileArgument("no_such_profile", dirs, "arg"), channel::ProfileError);
  EXPECT_THROW(ParseProfileArgument("loss: {model: bernoulli, probability: 1.5}", dirs, "arg"),
               channel::ProfileError);
  EXPECT_THROW(ParseProfileArgument("loss: {model: magic}", dirs, "arg"), channel::ProfileError);
  EXPECT_THROW(ParseProfileArgument("latency_ms: -3", dirs, "arg"), channel::ProfileError);
}

// `auvsim link set --noise-offset-db X`: the medium profile with medium.noise_offset_db = X;
// anything but a finite number of dB within +-100, or a profile without a physics medium, is
// refused with the option's name (and nothing is sent).
TEST(LinkNoiseOffset, SetsTheOffsetOrRefuses) {
  const channel::LinkProfile tdma =
      channel::LoadLinkProfile(Src("deploy/profiles/medium_tdma_psk.yaml"));
  const channel::LinkProfile p = WithNoiseOffset(tdma, "12.5", "--noise-offset-db");
  EXPECT_EQ(p.medium.noise_offset_db, 12.5);
  EXPECT_EQ(p.name, "medium_tdma_psk_noise12.5dB");
  channel::LinkProfile same = p;  // nothing else changed
  same.name = tdma.name;
  same.medium.noise_offset_db = tdma.medium.noise_offset_db;
  EXPECT_EQ(same, tdma);
  // Applied again to its own result: renamed, not suffixed twice; it reads back as sent.
  const channel::LinkProfile q = WithNoiseOffset(p, "-3", "--noise-offset-db");
  EXPECT_EQ(q.name, "medium_tdma_psk_noise-3dB");
  EXPECT_EQ(channel::ParseLinkProfile(channel::LinkProfileToYaml(q), "sent"), q);
  EXPECT_EQ(WithNoiseOffset(tdma, "100", "o").medium.noise_offset_db, 100.0);
  EXPECT_EQ(WithNoiseOffset(tdma, "-100", "o").medium.noise_offset_db, -100.0);
  for (const char* bad :
       {"nan", "NaN", "inf", "-inf", "100.01", "-250", "1e400", "", "abc", "12dB", "3 ", "0x"}) {
    try {
      WithNoiseOffset(tdma, bad, "--noise-offset-db");
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const channel::ProfileError& e) {
      ASSERT_EQ(e.issues().size(), 1U);
      EXPECT_EQ(e.issues()[0].key_path, "--noise-offset-db") << bad;
      EXPECT_NE(e.issues()[0].message.find("within [-100, 100]"), std::string::npos)
          << e.issues()[0].message;
    }
  }
  const auto refused = [](const channel::LinkProfile& base) {
    try {
      WithNoiseOffset(base, "10", "--noise-offset-db");
    } catch (const channel::ProfileError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(refused(channel::LoadLinkProfile(Src("deploy/profiles/nominal.yaml")))
                .find("no shared medium in physics mode (no medium block)"),
            std::string::npos);
  channel::LinkProfile protocol = tdma;
  protocol.medium.mode = channel::MediumMode::kProtocol;
  EXPECT_NE(refused(protocol).find("protocol mode has no noise"), std::string::npos);
}

// The engine runs a scenario's link_schedule: samples on the blacked-out link are dropped only
// during the window, the change and the revert are recorded as events.
TEST(EngineLinkSchedule, BlackoutWindowDropsAndRecordsEvents) {
  Scenario sc = LoadScenario(Src("tests/data/dds_pair.yaml"));
  sc.duration_s = 3.0;
  LinkScheduleEntry e;
  e.at_s = 1.0;
  e.duration_s = 1.0;
  e.links = "1-2";
  channel::LinkProfile p = channel::IdealProfile();
  p.name = "blackout";
  p.loss.model = channel::RandomLossModel::kBernoulli;
  p.loss.probability = 1.0;
  e.profile_yaml = channel::LinkProfileToYaml(p);
  sc.link_schedule.push_back(e);
  Engine engine(sc);
  const RunRecord rec = engine.Run();
  ASSERT_EQ(rec.events.size(), 2U);
  EXPECT_NEAR(rec.events[0].t, 1.0, 1e-9);
  EXPECT_EQ(rec.events[0].kind, "link_profile");
  EXPECT_EQ(rec.events[0].text, "1-2 -> blackout");
  EXPECT_NEAR(rec.events[1].t, 2.0, 1e-9);
  EXPECT_EQ(rec.events[1].text, "1-2 -> ideal");
  ASSERT_EQ(rec.links.size(), 2U);
  const LinkCounters& l12 = rec.links[0].counters;
  const LinkCounters& l23 = rec.links[1].counters;
  // 10 Hz for 3 s: 30 or 31 samples; 10 of them (t in [1, 2)) dropped on 1-2 only.
  EXPECT_EQ(l12.dropped, 10U);
  EXPECT_EQ(l12.dropped_by_reason.at("loss_random"), 10U);
  EXPECT_EQ(l12.sent, l12.delivered + l12.dropped + l12.in_flight);
  EXPECT_EQ(l23.dropped, 0U);
}

}  // namespace
}  // namespace auvsim
