// After a fault, nothing of the run is left behind: every process of a live `auvsim run` is
// killed with SIGKILL (no destructor runs, Fast DDS cannot remove its shared memory), and the
// launcher removes what they left in /dev/shm and its domain lock file in $TMPDIR.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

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

std::set<std::string> PortFilesOf(int domain) {
  std::set<std::string> files;
  const int first = 7400 + 250 * domain;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/dev/shm", ec)) {
    const std::string name = e.path().filename().string();
    const auto at = name.find("fastrtps_port");
    if (at == std::string::npos) continue;
    const int port = std::atoi(name.c_str() + at + 13);
    if (port >= first && port < first + 250) files.insert(e.path().string());
  }
  return files;
}

TEST(RunCleanupTest, KilledProcessesLeaveNothingInShmOrTmp) {
  const fs::path dir = auvsim::test::FreshRunDir("cleanup_run");
  const fs::path tmp = auvsim::test::FreshRunDir("cleanup_tmp");
  fs::create_directories(tmp);
  setenv("TMPDIR", tmp.c_str(), 1);  // the launcher's domain lock goes here
  const pid_t run =
      auvsim::test::StartAuvsim({"run", AUVSIM_SOURCE_DIR "/tests/data/prism_forward_20hz.yaml",
                                 "--duration", "30", "--out", dir.string(), "-q"},
                                dir.string() + ".out");
  for (int i = 0; i < 600 && !fs::exists(dir / "epoch"); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_TRUE(fs::exists(dir / "epoch")) << Slurp(dir.string() + ".out");
  const int domain = nlohmann::json::parse(Slurp((dir / "run.json").string()))["domain"];
  EXPECT_TRUE(fs::exists(tmp / ("auvsim-domain-" + std::to_string(domain) + ".lock")));
  std::this_thread::sleep_for(std::chrono::seconds(3));  // past a resource sample (2 s)

  // Every shared-memory file the children have open, then SIGKILL for all of them.
  const std::vector<pid_t> children = auvsim::test::ChildrenOf(run);
  ASSERT_EQ(children.size(), 8u) << "6 agents, the emulator, the monitor";
  std::set<std::string> segments;
  for (const pid_t c : children) {
    for (const std::string& f : auvsim::test::OwnedShmSegmentsOf(std::to_string(c))) {
      segments.insert(f);
    }
  }
  ASSERT_GE(segments.size(), 2u * children.size()) << "a segment and its lock per process";
  ASSERT_FALSE(PortFilesOf(domain).empty());
  for (const pid_t c : children) kill(c, SIGKILL);

  const int rc = auvsim::test::WaitExit(run);
  EXPECT_EQ(rc, 1) << "killed processes fail the run\n" << Slurp(dir.string() + ".out");
  for (const std::string& f : segments) EXPECT_FALSE(fs::exists(f)) << f << " left";
  for (const std::string& f : PortFilesOf(domain)) ADD_FAILURE() << f << " left";
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(tmp)) left.push_back(e.path().string());
  EXPECT_TRUE(left.empty()) << left.front();
  EXPECT_NE(Slurp(dir.string() + ".out").find("shared-memory file(s) left by killed processes"),
            std::string::npos);
  if (!HasFailure()) {
    fs::remove_all(dir);
    fs::remove_all(tmp);
    fs::remove(dir.string() + ".out");
  }
}

}  // namespace
