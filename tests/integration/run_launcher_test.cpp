// `auvsim run`: the distributed runtime end to end, with real processes over real DDS
// (shared-memory transport, a private domain the launcher allocates).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>

#include "common/config/config.hpp"
#include "common/engine/engine.hpp"
#include "common/experiments/metrics.hpp"
#include "tests/integration/run_test_support.hpp"

namespace fs = std::filesystem;

namespace {

std::string TempDir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("auvsim_run_test_" + std::to_string(getpid()) + "_" + name);
  fs::remove_all(d);
  return d.string();
}

struct RunResult {
  int exit_code = -1;
  std::string output;
  nlohmann::json summary;
};

RunResult Finish(pid_t pid, const std::string& out_file, const std::string& dir) {
  RunResult r;
  r.exit_code = auvsim::test::WaitExit(pid);
  r.output = auvsim::test::Slurp(out_file);
  std::ifstream js(dir + "/summary.json");
  if (js) r.summary = nlohmann::json::parse(js, nullptr, false);
  return r;
}

RunResult RunCli(const std::vector<std::string>& args, const std::string& dir) {
  const std::string out = dir + ".out";
  return Finish(auvsim::test::StartAuvsim(args, out), out, dir);
}

std::string Scenario(const char* name) {
  return std::string(AUVSIM_SOURCE_DIR "/deploy/scenarios/") + name + ".yaml";
}

using auvsim::test::PairRms;
using auvsim::test::ReferencePairRms;

// Rows of a trajectory.csv with an empty cell (a vehicle missing at that time), or -1 if the
// file cannot be read.
long RowsWithEmptyCells(const std::string& path) {
  std::ifstream f(path);
  if (!f) return -1;
  std::string line;
  std::getline(f, line);  // header
  long n = 0;
  while (std::getline(f, line)) {
    if (line.empty()) continue;
    if (line.find(",,") != std::string::npos || line.front() == ',' || line.back() == ',') ++n;
  }
  return n;
}

// The recording holds every truth sample the agents published (the reliable truth path:
// summary.json `truth` from the agents' stats against recording.sqlite), so trajectory.csv
// has every vehicle at every row.
void CheckTruthComplete(const RunResult& r, const std::string& dir) {
  const nlohmann::json& t = r.summary["truth"];
  ASSERT_TRUE(t.is_object()) << r.summary.dump(2);
  EXPECT_GT(t["published"].get<long>(), 0) << t.dump();
  EXPECT_EQ(t["recorded"].get<long>(), t["published"].get<long>()) << t.dump();
  EXPECT_EQ(t["lost"].get<long>(), 0) << t.dump();
  EXPECT_TRUE(t["without_stats"].empty()) << t.dump();
  EXPECT_EQ(RowsWithEmptyCells(dir + "/trajectory.csv"), 0);
}

// The distributed paper scenario with an ideal link gives the in-process engine's formation
// metrics. Differences come from (a) the leader sample a follower holds being up to one tick
// plus the relay latency old (at 1.05 m/s, 10 ms is ~1 cm of leader motion) and (b) ticks
// whose phase differs between processes. The in-process engine's continuous-vs-sampled
// difference is < 1 mm in steady state (engine_test); we allow 3 cm on pair RMS.
void CheckDistributedMatches(const std::string& scenario, double time_scale, double duration) {
  const std::string dir = TempDir("paper_x" + std::to_string(static_cast<int>(time_scale)));
  std::vector<std::string> args = {"run",
                                   scenario,
                                   "--out",
                                   dir,
                                   "--time-scale",
                                   std::to_string(time_scale),
                                   "--duration",
                                   std::to_string(duration),
                                   "-q"};
  if (time_scale > 1.0) args.emplace_back(auvsim::test::kTimeScaledInsecure);  // real time: secure
  const RunResult r = RunCli(args, dir);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_TRUE(r.summary.is_object()) << r.output;
  EXPECT_TRUE(r.summary["complete"].get<bool>()) << r.summary.dump(2);
  const std::vector<double> got = PairRms(r.summary);
  const std::vector<double> want = ReferencePairRms(scenario, duration);
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_NEAR(got[i], want[i], 0.03) << "follower " << i + 1 << " at time scale " << time_scale;
    testing::Test::RecordProperty("pair_rms_diff_" + std::to_string(i + 1),
                                  std::to_string(got[i] - want[i]));
  }
  // Local legs lose nothing: no unintended gap, every sample delivered.
  for (const auto& l : r.summary["links"]) {
    EXPECT_EQ(l["unintended_gaps"].get<long>(), 0) << l.dump();
    EXPECT_EQ(l["dropped"].get<long>(), 0) << l.dump();
    EXPECT_GT(l["delivered"].get<long>(), 0) << l.dump();
  }
  for (const auto& p : r.summary["processes"]) EXPECT_FALSE(p["failed"].get<bool>()) << p.dump();
  CheckTruthComplete(r, dir);
  EXPECT_TRUE(fs::exists(dir + "/trajectory.csv"));
  EXPECT_TRUE(fs::exists(dir + "/recording.sqlite"));
  fs::remove_all(dir);
}

TEST(RunLauncherTest, PaperScenarioMatchesInProcessRealTime) {
  CheckDistributedMatches(Scenario("prism_forward"), 1.0, 40.0);
}
// At time scale 10 the exchange runs at 20 Hz (200 samples/s per agent in real time); the
// in-process reference samples at the same 20 Hz.
TEST(RunLauncherTest, PaperScenarioMatchesInProcessTimeScale10) {
  CheckDistributedMatches(AUVSIM_SOURCE_DIR "/tests/data/prism_forward_20hz.yaml", 10.0, 100.0);
}

// Two runs at once on one machine do not see each other: each gets its own domain, and each
// run's links carry exactly its own samples (a cross-talk would show as rejected or stale
// samples, gaps, or more deliveries than sends).
TEST(RunLauncherTest, ConcurrentRunsAreIsolated) {
  const std::string d1 = TempDir("iso1"), d2 = TempDir("iso2");
  const std::vector<std::string> common = {"--time-scale", "2", "--duration", "20", "-q"};
  std::vector<std::string> a1 = {"run", AUVSIM_SOURCE_DIR "/tests/data/prism_forward_20hz.yaml",
                                 "--out", d1};
  std::vector<std::string> a2 = {"run", Scenario("paper_prism"), "--out", d2};
  a1.insert(a1.end(), common.begin(), common.end());
  a2.insert(a2.end(), common.begin(), common.end());
  const pid_t p1 = auvsim::test::StartAuvsim(a1, d1 + ".out");
  const pid_t p2 = auvsim::test::StartAuvsim(a2, d2 + ".out");
  const RunResult r1 = Finish(p1, d1 + ".out", d1), r2 = Finish(p2, d2 + ".out", d2);
  ASSERT_EQ(r1.exit_code, 0) << r1.output;
  ASSERT_EQ(r2.exit_code, 0) << r2.output;
  EXPECT_NE(r1.summary["launcher"]["domain"], r2.summary["launcher"]["domain"]);
  for (const RunResult* r : {&r1, &r2}) {
    for (const auto& l : r->summary["links"]) {
      EXPECT_EQ(l["unintended_gaps"].get<long>(), 0);
      EXPECT_LE(l["delivered"].get<long>(), l["sent"].get<long>());
      // 20 s at 100 Hz: about 2000 samples per link, never twice that.
      EXPECT_LT(l["sent"].get<long>(), 2100) << l.dump();
    }
    // Each run's travel direction is its own: forward for -delta, tail first for +delta.
  }
  EXPECT_EQ(r1.summary["vehicles"][0]["travel"], "forward");
  EXPECT_EQ(r2.summary["vehicles"][0]["travel"], "tail_first");
  fs::remove_all(d1);
  fs::remove_all(d2);
}

pid_t FindAgentPid(int id, const std::string& scenario_path_part) {
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream f(e.path() / "cmdline");
    std::string cmd((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    for (char& c : cmd) {
      if (c == '\0') c = ' ';
    }
    if (cmd.find("auv_agent ") != std::string::npos &&
        cmd.find(" --id " + std::to_string(id) + " ") != std::string::npos &&
        cmd.find(scenario_path_part) != std::string::npos) {
      return static_cast<pid_t>(std::stol(name));
    }
  }
  return -1;
}

// A follower killed with SIGKILL: the launcher reports it, the others keep running, the
// recording survives, and the exit status says the run failed.
TEST(RunLauncherTest, KilledFollowerIsReported) {
  const std::string dir = TempDir("kill");
  const std::string out = dir + ".out";
  const pid_t run = auvsim::test::StartAuvsim({"run", Scenario("prism_forward"), "--out", dir,
                                               "--time-scale", "2", "--duration", "40", "-q"},
                                              out);
  pid_t victim = -1;
  for (int i = 0; i < 400 && victim < 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (fs::exists(dir + "/epoch")) victim = FindAgentPid(4, dir);
  }
  ASSERT_GT(victim, 0) << "agent 4 not found";
  std::this_thread::sleep_for(std::chrono::seconds(4));  // ~8 s of sim time
  ASSERT_EQ(kill(victim, SIGKILL), 0);
  const RunResult r = Finish(run, out, dir);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("auv_agent[4]"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("killed by signal 9"), std::string::npos) << r.output;
  ASSERT_TRUE(r.summary.is_object()) << r.output;
  EXPECT_FALSE(r.summary["complete"].get<bool>());
  bool found = false;
  for (const auto& p : r.summary["processes"]) {
    if (p["name"] == "auv_agent[4]") {
      found = true;
      EXPECT_TRUE(p["failed"].get<bool>());
    } else {
      EXPECT_FALSE(p["failed"].get<bool>()) << p.dump();  // the others ran to the end
    }
  }
  EXPECT_TRUE(found);
  // The recording survived and holds the other vehicles to the end of the run.
  EXPECT_TRUE(fs::exists(dir + "/recording.sqlite"));
  EXPECT_GT(r.summary["simulated_s"].get<double>(), 35.0) << r.summary.dump(2);
  fs::remove_all(dir);
}

// A malformed scenario exits 2 before any process starts (no run directory is made).
// A machine that cannot keep up says so: at time scale 1000 (a 10 us real-time tick) the agents
// miss most deadlines; summary.json's saturation is the sum of the agents' own counts, names
// the slowest first, and --max-miss-rate fails the run (exit 1) while it stays complete.
// Truth gaps are summarised once per vehicle.
TEST(RunLauncherTest, MissRateLimitFailsTheRunAndNamesTheSlowest) {
  const std::string dir = TempDir("saturated");
  const RunResult r =
      RunCli({"run", AUVSIM_SOURCE_DIR "/tests/data/dds_pair.yaml", "--out", dir, "--time-scale",
              "1000", "--duration", "30", "--max-miss-rate", "0.01", "-q"},
             dir);
  ASSERT_TRUE(r.summary.is_object()) << r.output;
  const nlohmann::json& sat = r.summary["saturation"];
  std::uint64_t overruns = 0, deadlines = 0;
  for (const auto& e : fs::directory_iterator(dir + "/logs")) {
    const std::string name = e.path().filename().string();
    if (name.rfind("agent_", 0) != 0) continue;
    std::ifstream f(e.path());
    const nlohmann::json st = nlohmann::json::parse(f);
    overruns += st["overruns"].get<std::uint64_t>();
    deadlines += st["ticks"].get<std::uint64_t>() + st["overruns"].get<std::uint64_t>();
  }
  ASSERT_GT(deadlines, 0u);
  EXPECT_EQ(sat["overruns"].get<std::uint64_t>(), overruns);
  EXPECT_EQ(sat["deadlines"].get<std::uint64_t>(), deadlines);
  const double rate = static_cast<double>(overruns) / static_cast<double>(deadlines);
  EXPECT_DOUBLE_EQ(sat["miss_rate"].get<double>(), rate);
  ASSERT_GT(rate, 0.01) << "a 10 us tick was kept: the test needs a saturated run";
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(sat["exceeded"].get<bool>());
  EXPECT_TRUE(r.summary["complete"].get<bool>()) << "a saturated run is complete, but failed";
  ASSERT_EQ(r.summary["launcher"]["problems"].size(), 1u) << r.summary["launcher"].dump();
  EXPECT_NE(r.output.find("--max-miss-rate"), std::string::npos) << r.output;
  const nlohmann::json& slowest = sat["slowest"];
  ASSERT_FALSE(slowest.empty());
  for (std::size_t i = 1; i < slowest.size(); ++i) {
    EXPECT_GE(slowest[i - 1]["miss_rate"].get<double>(), slowest[i]["miss_rate"].get<double>());
  }
  std::map<std::string, int> gap_events;
  for (const auto& e : r.summary["events"]) {
    if (e["kind"] == "truth_gap") ++gap_events[e["text"].get<std::string>().substr(0, 10)];
  }
  for (const auto& [vehicle, n] : gap_events) EXPECT_EQ(n, 1) << vehicle;
  fs::remove_all(dir);
}

TEST(RunLauncherTest, MalformedScenarioExitsTwoBeforeStarting) {
  const std::string dir = TempDir("bad");
  const RunResult r =
      RunCli({"run", AUVSIM_SOURCE_DIR "/tests/data/bad/cycle.yaml", "--out", dir}, dir);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("cycle"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir));
}

// Fast DDS 2.9.1's discovery server does not work with DDS-Security: a secure run (the
// default) refuses it, naming --insecure, before any process starts; insecure it is taken
// (run_scale_test).
TEST(RunLauncherTest, SecureRunRefusesTheDiscoveryServer) {
  const std::string dir = TempDir("secure_server");
  const RunResult r = RunCli({"run", AUVSIM_SOURCE_DIR "/tests/data/dds_pair.yaml", "--out", dir,
                              "--discovery", "server", "-q"},
                             dir);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--discovery server needs --insecure"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir + "/logs/link_emulator.log"));
  fs::remove_all(dir);
}

}  // namespace
