// 60 agents on one machine: `auvsim scenario scale 60` at 10 Hz exchange and 2 Hz truth, flown
// 20 s by `auvsim run` with the run's discovery server; every process starts, is accounted for
// in summary.json, ends cleanly, and nothing of the run is left in /dev/shm. About 40 s on the
// two cores (63 processes; serial with the other distributed runs of the suite).
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tests/integration/dds_test_support.hpp"
#include "tests/integration/run_test_support.hpp"

namespace fs = std::filesystem;
using auvsim::test::Slurp;

namespace {

constexpr int kAgents = 60;

TEST(RunScaleTest, SixtyAgentsStartFlyAndStopCleanly) {
  const fs::path dir = auvsim::test::FreshRunDir("scale60_run");
  const std::string scenario = dir.string() + ".yaml";
  ASSERT_EQ(auvsim::test::WriteScaleScenario(dir, kAgents, 20), 0) << Slurp(dir.string() + ".gen");
  // --insecure: Fast DDS 2.9.1's discovery server does not work with DDS-Security.
  const pid_t run =
      auvsim::test::StartAuvsim({"run", scenario, "--out", dir.string(), "-q", "--discovery",
                                 "server", "--startup-timeout", "120", "--insecure"},
                                dir.string() + ".out");
  for (int i = 0; i < 2400 && !fs::exists(dir / "epoch"); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_TRUE(fs::exists(dir / "epoch")) << Slurp(dir.string() + ".out");
  // While it flies: every process of the run and the shared memory each one has open.
  const std::vector<pid_t> children = auvsim::test::ChildrenOf(run);
  EXPECT_EQ(children.size(), kAgents + 3u) << "agents, emulator, monitor, discovery server";
  std::set<std::string> segments;
  for (const pid_t c : children) {
    for (const std::string& f : auvsim::test::OwnedShmSegmentsOf(std::to_string(c))) {
      segments.insert(f);
    }
  }
  EXPECT_GE(segments.size(), 2u * kAgents);

  EXPECT_EQ(auvsim::test::WaitExit(run), 0) << Slurp(dir.string() + ".out");
  std::ifstream js(dir / "summary.json");
  const nlohmann::json summary = nlohmann::json::parse(js, nullptr, false);
  ASSERT_TRUE(summary.is_object()) << Slurp(dir.string() + ".out");
  EXPECT_TRUE(summary["complete"].get<bool>());
  EXPECT_FALSE(summary["diverged"].get<bool>());
  ASSERT_EQ(summary["processes"].size(), kAgents + 3u);
  int agents = 0;
  for (const auto& p : summary["processes"]) {
    EXPECT_FALSE(p["failed"].get<bool>()) << p.dump();
    if (p["name"].get<std::string>().rfind("auv_agent[", 0) == 0) {
      ++agents;
      EXPECT_EQ(p["status"], "exited with status 0") << p.dump();
    }
  }
  EXPECT_EQ(agents, kAgents);
  EXPECT_EQ(summary["saturation"]["agents_reporting"].get<int>(), kAgents);
  // Every process is gone, and so is every shared-memory file it had.
  for (const pid_t c : children) EXPECT_TRUE(kill(c, 0) != 0 && errno == ESRCH) << c;
  for (const std::string& f : segments) EXPECT_FALSE(fs::exists(f)) << f << " left";
  if (!HasFailure()) auvsim::test::RemoveRunFiles(dir);
}

}  // namespace
