// Link profiles: the presets in deploy/profiles load and mean what their comments say; bad
// profiles are rejected with every issue reported (message, key path, 1-based line).
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "common/channel/link_profile.hpp"

namespace auvsim::channel {
namespace {

namespace fs = std::filesystem;
const fs::path kSource(AUVSIM_SOURCE_DIR);
const fs::path kProfiles = kSource / "deploy" / "profiles";
const fs::path kFixtures = kSource / "tests" / "data" / "profiles";

/// The issues a load reports (fails the test if it loads).
std::vector<ProfileIssue> IssuesOf(const fs::path& file) {
  try {
    LoadLinkProfile(file);
  } catch (const ProfileError& e) {
    return e.issues();
  }
  ADD_FAILURE() << file.filename() << " loaded without error";
  return {};
}

std::vector<ProfileIssue> IssuesOfText(const std::string& text) {
  try {
    ParseLinkProfile(text, "inline.yaml");
  } catch (const ProfileError& e) {
    return e.issues();
  }
  ADD_FAILURE() << "profile text parsed without error:\n" << text;
  return {};
}

/// Asserts there is an issue at key_path on `line` whose message contains `text`.
void ExpectIssue(const std::vector<ProfileIssue>& issues, const std::string& key_path, int line,
                 const std::string& text) {
  const auto it = std::find_if(issues.begin(), issues.end(), [&](const ProfileIssue& i) {
    return i.key_path == key_path && i.line == line && i.message.find(text) != std::string::npos;
  });
  std::string all;
  for (const auto& i : issues) all += "  " + ToString(i) + "\n";
  EXPECT_NE(it, issues.end()) << "no issue '" << text << "' at " << key_path << " line " << line
                              << "; got:\n"
                              << all;
}

// ---------------------------------------------------------------------------------------------
// The presets

TEST(ChannelProfile, EveryDeployedProfileLoadsAndRoundTrips) {
  int n = 0;
  for (const auto& entry : fs::directory_iterator(kProfiles)) {
    if (entry.path().extension() != ".yaml") continue;
    SCOPED_TRACE(entry.path().filename().string());
    const LinkProfile p = LoadLinkProfile(entry.path());
    EXPECT_EQ(p.name, entry.path().stem().string());
    EXPECT_FALSE(p.description.empty());
    EXPECT_EQ(ParseLinkProfile(LinkProfileToYaml(p), "dump.yaml"), p);
    ++n;
  }
  EXPECT_GE(n, 9);
}

TEST(ChannelProfile, PresetsMatchTheirSources) {
  const auto load = [](const char* name) {
    return LoadLinkProfile(ResolveProfile(name, kProfiles));
  };
  EXPECT_EQ(load("ideal"), IdealProfile());
  const LinkProfile paper = load("paper_assumption");
  EXPECT_TRUE(paper.propagation);
  EXPECT_EQ(paper.loss.model, RandomLossModel::kNone);
  EXPECT_FALSE(paper.modem.present);
  // docs/design.md: WHOI FSK 80 bps, a 32-byte frame about 3.2 s on the air; PSK 5400 bps;
  // EvoLogics S2C about 0.5 s for 32 bytes.
  const LinkProfile fsk = load("whoi_fsk80");
  EXPECT_DOUBLE_EQ(fsk.modem.AirtimeS(), 3.2);
  EXPECT_TRUE(fsk.modem.half_duplex);
  EXPECT_EQ(fsk.physics.modulation, Modulation::kBfsk);
  EXPECT_NEAR(load("whoi_psk5400").modem.AirtimeS(), 256.0 / 5400.0, 1e-15);
  EXPECT_DOUBLE_EQ(load("evologics_s2c").modem.AirtimeS(), 0.5);
  const LinkProfile burst = load("burst_loss");
  EXPECT_EQ(burst.loss.model, RandomLossModel::kGilbertElliott);
  EXPECT_NEAR(burst.loss.p_good_to_bad / (burst.loss.p_good_to_bad + burst.loss.r_bad_to_good),
              0.0909, 1e-4);
  const LinkProfile blackout = load("blackout_30s");
  ASSERT_EQ(blackout.blackouts.size(), 1U);
  EXPECT_DOUBLE_EQ(blackout.blackouts[0].end_s - blackout.blackouts[0].start_s, 30.0);
  const LinkProfile harsh = load("harsh");
  EXPECT_EQ(harsh.jitter.model, JitterModel::kPareto);
  EXPECT_EQ(harsh.range_loss.size(), 4U);
  EXPECT_DOUBLE_EQ(harsh.latency_s, 0.2);  // latency_ms: 200, converted once
  EXPECT_EQ(load("nominal").loss.model, RandomLossModel::kBernoulli);
}

TEST(ChannelProfile, DefaultsOfAnEmptyProfile) {
  const LinkProfile p = ParseLinkProfile("{}", "some/dir/quiet.yaml");
  EXPECT_EQ(p.name, "quiet");  // the file's stem when `name` is absent
  EXPECT_TRUE(p.propagation);
  EXPECT_DOUBLE_EQ(p.sound_speed_mps, 1500.0);
  EXPECT_EQ(p.jitter.model, JitterModel::kNone);
  EXPECT_EQ(p.loss.model, RandomLossModel::kNone);
  EXPECT_FALSE(p.modem.present);
  EXPECT_FALSE(p.physics_enabled);
  EXPECT_FALSE(p.reorder);
}

TEST(ChannelProfile, UnitsAreConvertedOnce) {
  const LinkProfile p = ParseLinkProfile(R"(
latency_ms: 250
jitter: {model: normal, mean_ms: 40, sd_ms: 10, correlation: 0.3}
modem: {bit_rate_bps: 100, packet_bytes: 16, half_duplex: true, queue_limit: 3}
duplicate: {probability: 0.2, delay_ms: 1500}
range_loss: [[0, 0], [1000, 0.5]]
blackouts: [{start_s: 1, end_s: 2.5}]
physics: {source_level_db: 180, frequency_khz: 12, bandwidth_khz: 3, modulation: qpsk}
)",
                                         "units.yaml");
  EXPECT_DOUBLE_EQ(p.latency_s, 0.25);
  EXPECT_DOUBLE_EQ(p.jitter.mean_s, 0.04);
  EXPECT_DOUBLE_EQ(p.jitter.sd_s, 0.01);
  EXPECT_DOUBLE_EQ(p.jitter.correlation, 0.3);
  EXPECT_EQ(p.modem.packet_bits, 128);
  EXPECT_DOUBLE_EQ(p.modem.AirtimeS(), 1.28);
  EXPECT_EQ(p.modem.queue_limit, 3);
  EXPECT_DOUBLE_EQ(p.duplicate_delay_s, 1.5);
  EXPECT_EQ(p.range_loss[1], (RangeLossPoint{1000.0, 0.5}));
  EXPECT_EQ(p.blackouts[0], (BlackoutWindow{1.0, 2.5}));
  EXPECT_TRUE(p.physics_enabled);
  EXPECT_DOUBLE_EQ(p.physics.spreading_k, 1.5);  // default
  EXPECT_EQ(p.physics.modulation, Modulation::kQpsk);
  EXPECT_EQ(ParseLinkProfile(LinkProfileToYaml(p), "again.yaml"), p);
}

TEST(ChannelProfile, ResolveProfileNamesAndPaths) {
  const fs::path dir("deploy/profiles");
  EXPECT_EQ(ResolveProfile("harsh", dir), dir / "harsh.yaml");
  EXPECT_EQ(ResolveProfile("my/harsh.yaml", dir), fs::path("my/harsh.yaml"));
  EXPECT_EQ(ResolveProfile("harsh.yaml", dir), fs::path("harsh.yaml"));
  EXPECT_EQ(ResolveProfile("./harsh", dir), fs::path("./harsh"));
}

TEST(ChannelProfile, MissingFile) {
  const auto issues = IssuesOf(kFixtures / "does_not_exist.yaml");
  ASSERT_EQ(issues.size(), 1U);
  EXPECT_NE(issues[0].message.find("cannot read"), std::string::npos);
  EXPECT_EQ(issues[0].line, 0);
}

TEST(ChannelProfile, InlineNodeOfALargerDocumentKeepsItsLinesAndPrefix) {
  const YAML::Node doc = YAML::Load(
      "command: 7\n"
      "profile:\n"
      "  latency_ms: 5\n"
      "  loss: {model: bernoulli, probability: 2}\n");
  try {
    ParseLinkProfileNode(doc["profile"], "link_command", "profile");
    FAIL() << "expected a ProfileError";
  } catch (const ProfileError& e) {
    ASSERT_EQ(e.issues().size(), 1U);
    ExpectIssue(e.issues(), "profile.loss.probability", 4, "must be in [0, 1], got 2");
    EXPECT_EQ(e.issues()[0].file, "link_command");
  }
  const YAML::Node ok = YAML::Load("profile: {latency_ms: 5}\n");
  EXPECT_DOUBLE_EQ(ParseLinkProfileNode(ok["profile"], "link_command").latency_s, 0.005);
}

TEST(ChannelProfile, IssueFormatting) {
  EXPECT_EQ(ToString(ProfileIssue{"a.yaml", "loss.model", 4, 0, "bad"}),
            "a.yaml:4: loss.model: bad");
  EXPECT_EQ(ToString(ProfileIssue{"a.yaml", "", 0, 0, "bad"}), "a.yaml: bad");
  const ProfileError e({{"a.yaml", "x", 1, 0, "one"}, {"a.yaml", "y", 2, 0, "two"}});
  EXPECT_STREQ(e.what(), "a.yaml:1: x: one\na.yaml:2: y: two");
}

// ---------------------------------------------------------------------------------------------
// Bad profiles: one fixture per rule (tests/data/profiles), each with message, key and line.

TEST(ChannelProfileErrors, UnknownModel) {
  const auto issues = IssuesOf(kFixtures / "bad_unknown_model.yaml");
  ASSERT_EQ(issues.size(), 1U);
  ExpectIssue(issues, "loss.model", 4,
              "unknown value 'gilbert'; expected one of: none, bernoulli, gilbert_elliott");
  EXPECT_NE(issues[0].file.find("bad_unknown_model.yaml"), std::string::npos);
}

TEST(ChannelProfileErrors, ProbabilityAboveOne) {
  const auto issues = IssuesOf(kFixtures / "bad_probability_above_one.yaml");
  ASSERT_EQ(issues.size(), 1U);
  ExpectIssue(issues, "loss.probability", 5, "must be in [0, 1], got 1.5");
}

TEST(ChannelProfileErrors, NegativeDelay) {
  const auto issues = IssuesOf(kFixtures / "bad_negative_delay.yaml");
  ASSERT_EQ(issues.size(), 1U);
  ExpectIssue(issues, "latency_ms", 3, "must be >= 0, got -5");
}

TEST(ChannelProfileErrors, UnknownKey) {
  const auto issues = IssuesOf(kFixtures / "bad_unknown_key.yaml");
  // The misspelt key, and the required key it was meant to be.
  ASSERT_EQ(issues.size(), 2U);
  ExpectIssue(issues, "modem.bit_rate", 5, "unknown key 'bit_rate'; accepted here: bit_rate_bps,");
  ExpectIssue(issues, "modem.bit_rate_bps", 4, "missing required key 'bit_rate_bps'");
}

TEST(ChannelProfileErrors, WrongType) {
  const auto issues = IssuesOf(kFixtures / "bad_wrong_type.yaml");
  ASSERT_EQ(issues.size(), 1U);
  ExpectIssue(issues, "sound_speed_mps", 3, "expected a number, got 'fast'");
}

TEST(ChannelProfileErrors, UnknownModulation) {
  const auto issues = IssuesOf(kFixtures / "bad_unknown_modulation.yaml");
  ASSERT_EQ(issues.size(), 1U);
  ExpectIssue(issues, "physics.modulation", 9,
              "unknown value 'ofdm'; expected one of: bpsk, qpsk, bfsk");
}

TEST(ChannelProfileErrors, BlackoutEndsBeforeItStarts) {
  const auto issues = IssuesOf(kFixtures / "bad_blackout_order.yaml");
  ASSERT_EQ(issues.size(), 1U);
  ExpectIssue(issues, "blackouts[1]", 5, "start_s (90) must be before end_s (60)");
}

TEST(ChannelProfileErrors, YamlSyntaxError) {
  const auto issues = IssuesOf(kFixtures / "bad_syntax.yaml");
  ASSERT_EQ(issues.size(), 1U);
  EXPECT_EQ(issues[0].key_path, "");
  EXPECT_NE(issues[0].message.find("YAML syntax error"), std::string::npos);
  // yaml-cpp notices the unclosed flow map where the next block key begins.
  EXPECT_EQ(issues[0].line, 4) << ToString(issues[0]);
}

TEST(ChannelProfileErrors, AllIssuesAreReportedAtOnce) {
  const auto issues = IssuesOf(kFixtures / "bad_many.yaml");
  ExpectIssue(issues, "latency_ms", 3, "must be >= 0, got -1");
  ExpectIssue(issues, "reorder", 4, "expected true or false, got 'maybe'");
  ExpectIssue(issues, "jitter.min_ms", 7, "min_ms (80) must not exceed max_ms (20)");
  ExpectIssue(issues, "jitter.sd_ms", 9, "does not apply to jitter model 'uniform'");
  ExpectIssue(issues, "jitter.correlation", 10, "must be in [0, 1), got 1");
  ExpectIssue(issues, "loss.p_good_to_bad", 11,
              "missing required key 'p_good_to_bad' for loss model 'gilbert_elliott'");
  ExpectIssue(issues, "loss.probability", 14, "does not apply to loss model 'gilbert_elliott'");
  ExpectIssue(issues, "range_loss[1]", 17, "ranges must increase strictly");
  ExpectIssue(issues, "range_loss[2][1]", 18, "must be in [0, 1], got 1.2");
  ExpectIssue(issues, "range_loss[3]", 19, "expected a pair [range_m, loss_probability]");
  ExpectIssue(issues, "duplicate.delay_ms", 22, "must be >= 0, got -3");
  ExpectIssue(issues, "physics", 23, "needs a modem block");
  ExpectIssue(issues, "physics.frequency_khz", 25, "must be > 0, got 0");
  ExpectIssue(issues, "colour", 28, "unknown key 'colour'");
  EXPECT_EQ(issues.size(), 14U);
}

// More rules, inline (line numbers count from the first line of the text).

TEST(ChannelProfileErrors, QuotedNumberIsAString) {
  ExpectIssue(IssuesOfText("latency_ms: \"5\"\n"), "latency_ms", 1,
              "expected a number, got the quoted string '5'");
}

TEST(ChannelProfileErrors, NumberExpectedNotAMap) {
  ExpectIssue(IssuesOfText("latency_ms: {a: 1}\n"), "latency_ms", 1,
              "expected a number, got a mapping");
}

TEST(ChannelProfileErrors, SectionMustBeAMap) {
  ExpectIssue(IssuesOfText("jitter: uniform\n"), "jitter", 1, "expected a mapping");
  ExpectIssue(IssuesOfText("- 1\n- 2\n"), "", 1, "expected a mapping, got a list");
}

TEST(ChannelProfileErrors, JitterModelNeedsItsParameters) {
  const auto issues = IssuesOfText("jitter:\n  model: pareto\n  scale_ms: 0\n");
  ExpectIssue(issues, "jitter.scale_ms", 3, "must be > 0, got 0");
  ExpectIssue(issues, "jitter.shape", 1, "missing required key 'shape' for jitter model 'pareto'");
  ExpectIssue(IssuesOfText("jitter: {model: none, max_ms: 3}\n"), "jitter.max_ms", 1,
              "does not apply to jitter model 'none'");
  ExpectIssue(IssuesOfText("jitter: {model: normal, mean_ms: 3}\n"), "jitter.sd_ms", 1,
              "missing required key 'sd_ms'");
}

TEST(ChannelProfileErrors, GilbertElliottNeedsAWayOut) {
  ExpectIssue(IssuesOfText("loss: {model: gilbert_elliott, p_good_to_bad: 0, r_bad_to_good: 0}\n"),
              "loss.p_good_to_bad", 1, "p_good_to_bad + r_bad_to_good must be > 0");
}

TEST(ChannelProfileErrors, ModemRules) {
  const auto issues = IssuesOfText(
      "modem:\n  bit_rate_bps: 0\n  packet_bytes: 2.5\n  half_duplex: false\n  queue_limit: 2\n");
  ExpectIssue(issues, "modem.bit_rate_bps", 2, "must be > 0, got 0");
  ExpectIssue(issues, "modem.packet_bytes", 3, "expected an integer, got '2.5'");
  ExpectIssue(issues, "modem.queue_limit", 5, "queue_limit applies only with half_duplex: true");
  ExpectIssue(IssuesOfText("modem: {bit_rate_bps: 80, queue_limit: -1}\n"), "modem.queue_limit", 1,
              "must be >= 0, got -1");
}

TEST(ChannelProfileErrors, PhysicsRanges) {
  const auto issues = IssuesOfText(
      "modem: {bit_rate_bps: 80}\n"
      "physics:\n"
      "  source_level_db: 185\n"
      "  frequency_khz: 25\n"
      "  shipping: 2\n"
      "  wind_mps: -1\n"
      "  modulation: bpsk\n");
  ExpectIssue(issues, "physics.bandwidth_khz", 2, "missing required key 'bandwidth_khz'");
  ExpectIssue(issues, "physics.shipping", 5, "must be in [0, 1], got 2");
  ExpectIssue(issues, "physics.wind_mps", 6, "must be >= 0, got -1");
}

TEST(ChannelProfileErrors, DuplicateKey) {
  ExpectIssue(IssuesOfText("latency_ms: 1\nlatency_ms: 2\n"), "latency_ms", 2,
              "duplicate key (first given on line 1)");
}

// A misspelt key is answered with the nearest allowed one (the scenario reader's suggestion),
// then the whole list; one far from every allowed key only with the list.
TEST(ChannelProfileErrors, UnknownKeySuggestsTheNearestAllowedOne) {
  ExpectIssue(IssuesOfText("latency_m: 5\n"), "latency_m", 1,
              "unknown key 'latency_m' (did you mean 'latency_ms'?); accepted here: name, "
              "description,");
  ExpectIssue(IssuesOfText("jitter: {model: uniform, min_ms: 1, max_m: 2}\n"), "jitter.max_m", 1,
              "(did you mean 'max_ms'?); accepted here: model, min_ms,");
  ExpectIssue(IssuesOfText("colour: red\n"), "colour", 1,
              "unknown key 'colour'; accepted here: name,");
}

TEST(ChannelProfileErrors, EmptyNameAndNonFiniteNumbers) {
  ExpectIssue(IssuesOfText("name: ''\n"), "name", 1, "must not be empty");
  ExpectIssue(IssuesOfText("sound_speed_mps: .inf\n"), "sound_speed_mps", 1,
              "must be a finite number");
}

}  // namespace
}  // namespace auvsim::channel
