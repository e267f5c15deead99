// What the link emulator and the monitor make of a link_command (runtime/command_guard.hpp):
// the wire guard, then one plan that both read, so that a refusal the recording shows is one
// the emulator made, with a reason a reader can act on.
#include "runtime/command_guard.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

namespace auvsim::dds {
namespace {

// 1 -> 2, 2 -> 3.
const std::vector<LinkKey> kLinks = {{1, 2}, {2, 3}};

std::vector<std::filesystem::path> ProfileDirs() {
  return {std::filesystem::path(AUVSIM_SOURCE_DIR) / "deploy/profiles"};
}

LinkCommand Command(const std::string& selector, const std::string& profile) {
  LinkCommand c;
  c.cmd_seq = 7;
  c.selector = selector;
  c.profile_yaml = profile;
  c.issuer = "test";
  return c;
}

LinkCommandPlan Plan(const LinkCommand& c) { return PlanLinkCommand(c, kLinks, ProfileDirs()); }

/// The plan is refused, for a reason that contains `why`, on one line.
void ExpectRefused(const LinkCommandPlan& plan, const std::string& why) {
  EXPECT_TRUE(plan.refused());
  EXPECT_NE(plan.refusal.find(why), std::string::npos) << plan.refusal;
  EXPECT_EQ(plan.refusal.find('\n'), std::string::npos) << "one line: " << plan.refusal;
  EXPECT_FALSE(plan.profile.has_value());
}

TEST(LinkCommandGuard, RefusesPathsOversizeAndBinaryBeforeParsing) {
  const auto path = CheckLinkCommand(Command("all", "../../etc/passwd"));
  ASSERT_TRUE(path.has_value());
  EXPECT_EQ(path->kind, "profile_path");
  const auto large = CheckLinkCommand(Command("all", "a: " + std::string(20000, 'x')));
  ASSERT_TRUE(large.has_value());
  EXPECT_EQ(large->kind, "profile_too_large");
  const auto binary = CheckLinkCommand(Command("all\x01", "blackout"));
  ASSERT_TRUE(binary.has_value());
  EXPECT_EQ(binary->kind, "not_text");
  EXPECT_FALSE(CheckLinkCommand(Command("1-2", "blackout")).has_value());
}

TEST(LinkCommandPlan, RefusesASelectorThatNamesNoLink) {
  ExpectRefused(Plan(Command("2-1", "blackout")), "no link 2-1");
  ExpectRefused(Plan(Command("vehicle:9", "blackout")), "vehicle");
  ExpectRefused(Plan(Command("every", "")), "bad selector");
}

TEST(LinkCommandPlan, RefusesABadStartOrDuration) {
  LinkCommand c = Command("all", "blackout");
  c.start_t = std::numeric_limits<double>::quiet_NaN();
  ExpectRefused(Plan(c), "start_t must be a finite number");
  c.start_t = 0.0;
  c.duration_s = -1.0;
  ExpectRefused(Plan(c), "duration_s must be >= 0");
  c.duration_s = std::numeric_limits<double>::infinity();
  ExpectRefused(Plan(c), "duration_s must be >= 0");
}

TEST(LinkCommandPlan, RefusesAProfileItCannotRead) {
  ExpectRefused(Plan(Command("all", "no_such_profile")),
                "bad profile: no_such_profile: no profile named 'no_such_profile'");
  // A YAML syntax error and an out-of-range value, each named with where it is.
  ExpectRefused(Plan(Command("all", "loss: {model: bernoulli\n")), "bad profile: link_command #7");
  ExpectRefused(Plan(Command("all", "loss:\n  model: bernoulli\n  probability: 2\n")),
                "probability");
}

TEST(LinkCommandPlan, AClearNamesItsLinksAndNoProfile) {
  const LinkCommandPlan plan = Plan(Command("vehicle:2", ""));
  EXPECT_FALSE(plan.refused()) << plan.refusal;
  EXPECT_FALSE(plan.profile.has_value());
  EXPECT_EQ(plan.links, (std::vector<std::size_t>{0, 1}));
}

TEST(LinkCommandPlan, ReadsTheProfileNameAsTheEmulatorRunsIt) {
  const LinkCommandPlan ref = Plan(Command("1-2", "blackout"));
  ASSERT_TRUE(ref.profile.has_value()) << ref.refusal;
  EXPECT_EQ(ref.profile->name, "blackout");
  EXPECT_EQ(ref.links, (std::vector<std::size_t>{0}));

  const LinkCommandPlan named = Plan(Command("all", "name: 'calm'\nlatency_ms: 5\n"));
  ASSERT_TRUE(named.profile.has_value()) << named.refusal;
  EXPECT_EQ(named.profile->name, "calm");
  EXPECT_DOUBLE_EQ(named.profile->latency_s, 0.005);
  // A flow mapping, and "name:" inside another value: a text search would read "calm, ..."
  // and "here"; the profile reader reads the key.
  const LinkCommandPlan flow = Plan(Command("all", "{name: calm, latency_ms: 5}"));
  ASSERT_TRUE(flow.profile.has_value()) << flow.refusal;
  EXPECT_EQ(flow.profile->name, "calm");
  const LinkCommandPlan unnamed = Plan(Command("all", "description: 'no name: here'\n"));
  ASSERT_TRUE(unnamed.profile.has_value()) << unnamed.refusal;
  EXPECT_EQ(unnamed.profile->name, "link_command_7") << "named as the emulator reports it";
}

}  // namespace
}  // namespace auvsim::dds
