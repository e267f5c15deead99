// After a fault, nothing of the run is left behind: every process of a live `auvsim run` is
// killed with SIGKILL (no destructor runs, Fast DDS cannot remove its shared memory), and the
// launcher removes what they left in /dev/shm and its domain lock file in $TMPDIR.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/file.h>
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

/// The /dev/shm files no live process holds: a segment (fastrtps_<id>, its lock _el) whose lock
/// is free, or a port (fastrtps_port<P>...) of a domain in [domain, domain + span) whose locks
/// are free. What a run that failed must not leave.
std::set<std::string> AbandonedShm(int domain, int span) {
  const auto held = [](const std::string& path) {
    const int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return false;
    const bool h = flock(fd, LOCK_EX | LOCK_NB) != 0;
    close(fd);
    return h;
  };
  std::set<std::string> out;
  const int first = 7400 + 250 * domain, last = first + 250 * span;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/dev/shm", ec)) {
    const std::string path = e.path().string(), name = e.path().filename().string();
    const auto at = name.find("fastrtps_port");
    if (at != std::string::npos) {
      const int port = std::atoi(name.c_str() + at + 13);
      const std::string base = "/dev/shm/fastrtps_port" + std::to_string(port);
      if (port >= first && port < last && !held(base + "_el") && !held(base + "_sl")) {
        out.insert(path);
      }
    } else if (name.rfind("fastrtps_", 0) == 0) {
      const bool is_lock = name.size() > 3 && name.compare(name.size() - 3, 3, "_el") == 0;
      if (!held(is_lock ? path : path + "_el")) out.insert(path);
    }
  }
  return out;
}

/// The processes whose command line mentions `text` (this run's directory is in every one's).
std::vector<std::string> ProcessesMentioning(const std::string& text) {
  std::vector<std::string> found;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/proc", ec)) {
    const std::string pid = e.path().filename().string();
    if (pid.find_first_not_of("0123456789") != std::string::npos) continue;
    std::string cmd = Slurp("/proc/" + pid + "/cmdline");
    for (char& c : cmd) c = c == '\0' ? ' ' : c;
    if (cmd.find(text) != std::string::npos) found.push_back(pid + ": " + cmd.substr(0, 120));
  }
  return found;
}

/// A secure start of `agents` agents that fails, by `how` once it is under way: afterwards no
/// process of the run is left, no /dev/shm file of the run that no one holds, no lock file.
void ExpectFailedStartLeavesNothing(int agents, const std::vector<std::string>& options,
                                    int signal_after_s, int expected_rc) {
  unsetenv("TMPDIR");  // another test's private one may be gone
  const fs::path dir = auvsim::test::FreshRunDir("failed_start_" + std::to_string(agents));
  const fs::path tmp = auvsim::test::FreshRunDir("failed_start_tmp");
  fs::create_directories(tmp);
  setenv("TMPDIR", tmp.c_str(), 1);
  const std::string scenario = dir.string() + ".yaml";
  ASSERT_EQ(auvsim::test::WriteScaleScenario(dir, agents, 20), 0);
  const std::set<std::string> before_all = AbandonedShm(0, 233);
  std::vector<std::string> args = {"run", scenario, "--out", dir.string(), "-q"};
  args.insert(args.end(), options.begin(), options.end());
  const pid_t run = auvsim::test::StartAuvsim(args, dir.string() + ".out");
  if (signal_after_s > 0) {
    for (int i = 0; i < 20 * signal_after_s && !fs::exists(dir / "run.json"); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    std::this_thread::sleep_for(std::chrono::seconds(signal_after_s));
    ASSERT_FALSE(fs::exists(dir / "epoch")) << "the start was to be interrupted";
    kill(run, SIGINT);
  }
  const int rc = auvsim::test::WaitExit(run);
  const std::string out = Slurp(dir.string() + ".out");
  EXPECT_EQ(rc, expected_rc) << out;
  ASSERT_TRUE(fs::exists(dir / "run.json")) << out;
  const int domain = nlohmann::json::parse(Slurp((dir / "run.json").string()))["domain"];
  EXPECT_TRUE(ProcessesMentioning(dir.string()).empty())
      << ProcessesMentioning(dir.string()).front();
  // Only what this run could have made: its domains' ports, segments no one holds that
  // were not there before it.
  for (const std::string& f : AbandonedShm(domain, 3)) {
    if (before_all.count(f) == 0) ADD_FAILURE() << f << " left in /dev/shm\n" << out;
  }
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(tmp)) left.push_back(e.path().string());
  EXPECT_TRUE(left.empty()) << left.front();
  unsetenv("TMPDIR");
  if (!::testing::Test::HasFailure()) {
    auvsim::test::RemoveRunFiles(dir);
    fs::remove_all(tmp);
  }
}

// 100 agents, DDS-Security on (the default), a start-up timeout too short for them.
TEST(RunCleanupTest, TimedOutSecureStartOf100AgentsLeavesNothing) {
  ExpectFailedStartLeavesNothing(100, {"--startup-timeout", "4"}, 0, 3);
}

// SIGINT to the launcher while 48 agents are still starting.
TEST(RunCleanupTest, InterruptedSecureStartLeavesNothing) {
  ExpectFailedStartLeavesNothing(48, {}, 3, 3);
}

}  // namespace
