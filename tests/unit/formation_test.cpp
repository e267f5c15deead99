// The leader-follower tree: validation rules and the tree queries.
#include "common/model/formation.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "common/config/config.hpp"

namespace auvsim {
namespace {

VehicleSpec V(int id, std::optional<int> leader = std::nullopt, Vec3 offset = Vec3::Zero()) {
  VehicleSpec v;
  v.id = id;
  v.leader = leader;
  v.offset_m = offset;
  return v;
}

Scenario Make(std::vector<VehicleSpec> vehicles) {
  Scenario s;
  s.source_file = "test.yaml";
  s.vehicles = std::move(vehicles);
  return s;
}

/// The paper's chain 1 <- 2 <- ... <- 6 with the Section IV offsets.
Scenario PaperChain() {
  return Make({V(1), V(2, 1, Vec3(8, 8, 0)), V(3, 2, Vec3(0, -16, 0)), V(4, 3, Vec3(0, 0, -3)),
               V(5, 4, Vec3(0, 16, 0)), V(6, 5, Vec3(-8, -8, 0))});
}

::testing::AssertionResult HasIssue(const std::vector<ConfigIssue>& issues, const std::string& path,
                                    const std::string& fragment) {
  for (const auto& i : issues) {
    if (i.key_path == path && i.message.find(fragment) != std::string::npos) {
      if (i.line != 0 || i.file != "test.yaml") {
        return ::testing::AssertionFailure() << "wrong file/line in " << ToString(i);
      }
      return ::testing::AssertionSuccess();
    }
  }
  std::string all;
  for (const auto& i : issues) all += "  " + ToString(i) + "\n";
  return ::testing::AssertionFailure()
         << "no issue at " << path << " with '" << fragment << "'; got:\n"
         << all;
}

TEST(FormationValidate, PaperChainIsValid) { EXPECT_TRUE(ValidateFormation(PaperChain()).empty()); }

TEST(FormationValidate, EachRule) {
  struct Rule {
    std::vector<VehicleSpec> vehicles;
    std::string path;
    std::string fragment;
  };
  const std::vector<Rule> rules = {
      {{}, "vehicles", "at least one vehicle"},
      {{V(1, 2), V(2, 1)}, "vehicles", "no global leader"},
      {{V(1), V(2, 1), V(3)}, "vehicles[2]", "more than one global leader"},
      {{V(1), V(2, 1), V(2, 1)}, "vehicles[2].id", "duplicate id 2 (already used by vehicles[1])"},
      {{V(1), V(0, 1)}, "vehicles[1].id", "id must be in 1..65535, got 0"},
      {{V(1), V(-3, 1)}, "vehicles[1].id", ", got -3"},
      {{V(65536), V(2, 65536)}, "vehicles[0].id", ", got 65536"},
      {{V(1), V(2, 2)}, "vehicles[1].leader", "cannot be its own leader"},
      {{V(1), V(2, 7)}, "vehicles[1].leader", "unknown leader id 7"},
      {{V(1), V(2, 4), V(3, 2), V(4, 3)}, "vehicles[1].leader", "cycle: 2 -> 4 -> 3 -> 2"},
  };
  for (const auto& r : rules) {
    SCOPED_TRACE(r.path + " / " + r.fragment);
    const auto issues = ValidateFormation(Make(r.vehicles));
    EXPECT_TRUE(HasIssue(issues, r.path, r.fragment));
  }
}

TEST(FormationValidate, CycleReportedOnceAndFeedersNotBlamed) {
  // 5 hangs off the cycle 2 -> 3 -> 4 -> 2; only the cycle is an error.
  const auto issues =
      ValidateFormation(Make({V(1), V(2, 3), V(3, 4), V(4, 2), V(5, 3, Vec3(1, 0, 0))}));
  ASSERT_EQ(issues.size(), 1U);
  EXPECT_EQ(issues[0].key_path, "vehicles[1].leader");
  EXPECT_NE(issues[0].message.find("2 -> 3 -> 4 -> 2"), std::string::npos) << issues[0].message;
}

TEST(FormationValidate, AllProblemsTogether) {
  const auto issues = ValidateFormation(Make({V(1), V(1, 1), V(3), V(4, 9), V(5, 5)}));
  EXPECT_TRUE(HasIssue(issues, "vehicles[1].id", "duplicate id 1"));
  EXPECT_TRUE(HasIssue(issues, "vehicles[2]", "more than one global leader"));
  EXPECT_TRUE(HasIssue(issues, "vehicles[3].leader", "unknown leader id 9"));
  EXPECT_TRUE(HasIssue(issues, "vehicles[4].leader", "own leader"));
}

TEST(FormationValidate, FileIndexRenamesPaths) {
  const auto issues = ValidateFormation({V(1), V(2, 8)}, {3, 5}, "f.yaml");
  ASSERT_EQ(issues.size(), 1U);
  EXPECT_EQ(issues[0].key_path, "vehicles[5].leader");
  EXPECT_EQ(issues[0].file, "f.yaml");
}

TEST(Formation, ThrowsConfigErrorWhenInvalid) {
  try {
    Formation f(Make({V(1), V(2, 2)}));
    FAIL() << "no throw";
  } catch (const ConfigError& e) {
    ASSERT_EQ(e.issues().size(), 1U);
    EXPECT_EQ(e.issues()[0].key_path, "vehicles[1].leader");
  }
}

TEST(Formation, PaperChainQueries) {
  const Formation f(PaperChain());
  EXPECT_EQ(f.GlobalLeader(), 1);
  EXPECT_EQ(f.TopologicalOrder(), (std::vector<int>{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(f.LeaderOf(1), 0);
  EXPECT_EQ(f.LeaderOf(4), 3);
  EXPECT_EQ(f.FollowersOf(1), std::vector<int>{2});
  EXPECT_TRUE(f.FollowersOf(6).empty());
  EXPECT_EQ(f.Depth(1), 0);
  EXPECT_EQ(f.Depth(6), 5);
  // D_i, the prism's corners relative to the global leader (exact sums of small integers).
  EXPECT_EQ(f.OffsetToGlobalLeader(1), Vec3::Zero());
  EXPECT_EQ(f.OffsetToGlobalLeader(2), Vec3(8, 8, 0));
  EXPECT_EQ(f.OffsetToGlobalLeader(3), Vec3(8, -8, 0));
  EXPECT_EQ(f.OffsetToGlobalLeader(4), Vec3(8, -8, -3));
  EXPECT_EQ(f.OffsetToGlobalLeader(5), Vec3(8, 8, -3));
  EXPECT_EQ(f.OffsetToGlobalLeader(6), Vec3(0, 0, -3));
}

TEST(Formation, TreeInScrambledFileOrder) {
  // 1 leads 2 and 3; 2 leads 4; 3 leads 5 and 6.
  const Formation f(
      Make({V(5, 3, Vec3(0, 1, 0)), V(4, 2, Vec3(0, 0, 1)), V(1), V(6, 3, Vec3(0, -1, 0)),
            V(3, 1, Vec3(-5, 0, 0)), V(2, 1, Vec3(5, 0, 0))}));
  const auto order = f.TopologicalOrder();
  ASSERT_EQ(order.size(), 6U);
  EXPECT_EQ(order.front(), 1);
  // By depth, then in file order.
  EXPECT_EQ(order, (std::vector<int>{1, 3, 2, 5, 4, 6}));
  for (std::size_t i = 0; i < order.size(); ++i) {
    const int leader = f.LeaderOf(order[i]);
    if (leader == 0) continue;
    const auto pos = std::find(order.begin(), order.end(), leader) - order.begin();
    EXPECT_LT(static_cast<std::size_t>(pos), i) << "leader " << leader << " after " << order[i];
  }
  EXPECT_EQ(f.FollowersOf(3), (std::vector<int>{5, 6}));
  EXPECT_EQ(f.FollowersOf(1), (std::vector<int>{3, 2}));
  EXPECT_EQ(f.Depth(4), 2);
  EXPECT_EQ(f.Depth(3), 1);
  EXPECT_EQ(f.OffsetToGlobalLeader(4), Vec3(5, 0, 1));
  EXPECT_EQ(f.OffsetToGlobalLeader(6), Vec3(-5, -1, 0));
  EXPECT_EQ(f.Ids(), (std::vector<int>{5, 4, 1, 6, 3, 2}));
  EXPECT_TRUE(f.Contains(6));
  EXPECT_FALSE(f.Contains(7));
}

TEST(Formation, SingleVehicle) {
  const Formation f(Make({V(42)}));
  EXPECT_EQ(f.GlobalLeader(), 42);
  EXPECT_EQ(f.TopologicalOrder(), std::vector<int>{42});
  EXPECT_EQ(f.Depth(42), 0);
  EXPECT_TRUE(f.FollowersOf(42).empty());
}

TEST(Formation, UnknownIdThrows) {
  const Formation f(PaperChain());
  EXPECT_THROW((void)f.LeaderOf(9), std::out_of_range);
  EXPECT_THROW((void)f.Depth(0), std::out_of_range);
  EXPECT_THROW((void)f.OffsetToGlobalLeader(7), std::out_of_range);
  EXPECT_THROW((void)f.FollowersOf(-1), std::out_of_range);
}

TEST(Formation, FromTheShippedScenario) {
  const Formation f(
      LoadScenario(std::string(AUVSIM_SOURCE_DIR) + "/deploy/scenarios/paper_prism.yaml"));
  EXPECT_EQ(f.TopologicalOrder(), (std::vector<int>{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(f.OffsetToGlobalLeader(4), Vec3(8, -8, -3));
}

}  // namespace
}  // namespace auvsim
