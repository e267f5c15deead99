// `auvsim run --hosts`: a run whose processes live on three "hosts", network namespaces joined
// by a bridge (deploy/netns.sh), over UDP. Each namespace has its own network stack: the
// processes of different hosts reach each other only through their veth and the bridge, as
// on separate machines (they share the file system, i.e. the run directory, and the clock;
// docs/reference.md "Several hosts"). Needs root and `ip netns`; skips with a message otherwise.
//
// Why 3 cm. The run is the paper scenario with an ideal link, as run_launcher_test's: what
// differs from the in-process engine is the relay latency and the tick phase of each
// process, a few millimetres of pair RMS; the veth adds tens of microseconds
// (docs/benchmarks.md "Several hosts"), far below one 10 ms tick.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tests/integration/run_test_support.hpp"

namespace fs = std::filesystem;
using json = nlohmann::json;
using auvsim::test::Slurp;

namespace {

constexpr char kScenario[] = AUVSIM_SOURCE_DIR "/deploy/scenarios/paper_prism.yaml";
constexpr char kNetns[] = AUVSIM_SOURCE_DIR "/deploy/netns.sh";

/// `command` through the shell; its exit status, its output in `out`.
int Shell(const std::string& command, std::string* out = nullptr) {
  const std::string file = fs::temp_directory_path() / ("auvsim_mh_" + std::to_string(getpid()));
  const int rc = std::system((command + " >" + file + " 2>&1").c_str());
  if (out != nullptr) *out = Slurp(file);
  fs::remove(file);
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : 128;
}

/// Three hosts PREFIX-h1..h3 (10.251.0.1..3) and their bridge, made by deploy/netns.sh and
/// removed with it when this goes, however the test ends.
class Namespaces {
 public:
  explicit Namespaces(std::string prefix) : prefix_(std::move(prefix)) {
    Shell(std::string(kNetns) + " down 3 " + prefix_);  // a leftover of a killed run of ours
    made_ = Shell(std::string(kNetns) + " up 3 " + prefix_, &error_) == 0;
  }
  ~Namespaces() { Shell(std::string(kNetns) + " down 3 " + prefix_); }
  Namespaces(const Namespaces&) = delete;
  Namespaces& operator=(const Namespaces&) = delete;

  [[nodiscard]] bool made() const { return made_; }
  [[nodiscard]] const std::string& error() const { return error_; }
  [[nodiscard]] std::string Name(int host) const { return prefix_ + "-h" + std::to_string(host); }
  /// Bytes host `host` received on its link to the bridge.
  [[nodiscard]] long RxBytes(int host) const {
    std::string out;
    Shell("ip netns exec " + Name(host) + " cat /sys/class/net/eth0/statistics/rx_bytes", &out);
    return std::atol(out.c_str());
  }

 private:
  std::string prefix_;
  bool made_ = false;
  std::string error_;
};

/// A hosts entry: `name` at `address` through `ip netns exec NETNS`, running `runs`.
std::string Host(const std::string& name, const std::string& address, const std::string& netns,
                 const std::string& runs) {
  return "  - name: " + name + "\n    address: " + address + "\n    command: [ip, netns, exec, " +
         netns + "]\n" + runs;
}

struct RunResult {
  int rc = -1;
  std::string output;
  json summary;
};

RunResult RunOnHosts(const std::string& name, const std::string& hosts_yaml, double duration,
                     std::vector<std::string> extra) {
  const fs::path dir = auvsim::test::FreshRunDir(name);
  fs::create_directories(dir);
  const std::string hosts = dir.string() + ".hosts.yaml";
  std::ofstream(hosts) << hosts_yaml;
  std::vector<std::string> args = {
      "run",         kScenario,    "--duration", std::to_string(duration),
      "--transport", "udp",        "--hosts",    hosts,
      "--out",       dir.string(), "-q"};
  args.insert(args.end(), extra.begin(), extra.end());
  RunResult r;
  r.rc = auvsim::test::WaitExit(auvsim::test::StartAuvsim(args, dir.string() + ".out"));
  r.output = Slurp(dir.string() + ".out");
  r.summary = json::parse(Slurp((dir / "summary.json").string()), nullptr, false);
  fs::remove_all(dir);
  fs::remove(dir.string() + ".out");
  fs::remove(hosts);
  return r;
}

class RunMultihostTest : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (geteuid() != 0) {
      skip_ = "not root: network namespaces need root (ip netns add)";
    } else if (Shell("ip netns list") != 0) {
      skip_ = "`ip netns` is not available (iproute2)";
    } else {
      ns_ = new Namespaces("auvmh" + std::to_string(getpid()));
      if (!ns_->made()) skip_ = "cannot make network namespaces here: " + ns_->error();
    }
  }
  static void TearDownTestSuite() {
    delete ns_;  // removes the namespaces, their veths and the bridge
    ns_ = nullptr;
  }
  void SetUp() override {
    if (!skip_.empty()) GTEST_SKIP() << skip_;
  }
  /// Host 1: the emulator, the monitor and the leader; hosts 2 and 3: the followers.
  static std::string PaperHosts() {
    return "hosts:\n" +
           Host("h1", "10.251.0.1", ns_->Name(1),
                "    link_emulator: true\n    formation_monitor: true\n    vehicles: [1]\n") +
           Host("h2", "10.251.0.2", ns_->Name(2), "    vehicles: [2, 3]\n") +
           Host("h3", "10.251.0.3", ns_->Name(3), "    vehicles: [4, 5, 6]\n");
  }
  /// The run completed, every process ran on its host with its /proc figures, and the
  /// followers' pair RMS are within 3 cm of the in-process engine's.
  static void CheckPaperRun(const RunResult& r, double duration) {
    ASSERT_EQ(r.rc, 0) << r.output;
    ASSERT_TRUE(r.summary.is_object()) << r.output;
    EXPECT_TRUE(r.summary["complete"].get<bool>()) << r.summary["launcher"].dump();
    std::map<std::string, std::string> want = {
        {"link_emulator", "h1"}, {"formation_monitor", "h1"}, {"auv_agent[1]", "h1"}};
    for (int id = 2; id <= 6; ++id)
      want["auv_agent[" + std::to_string(id) + "]"] = id <= 3 ? "h2" : "h3";
    for (const json& p : r.summary["processes"]) {
      const std::string name = p["name"].get<std::string>();
      if (name == "discovery_server") want[name] = "h1";
      EXPECT_EQ(p.value("host", ""), want[name]) << p.dump();
      EXPECT_FALSE(p["failed"].get<bool>()) << p.dump();
      EXPECT_TRUE(p["cpu_s"].is_number()) << p.dump();  // `ip netns exec` execs: /proc sees it
      want.erase(name);
    }
    EXPECT_TRUE(want.empty()) << want.size() << " processes missing from summary.json";
    const std::vector<double> got = auvsim::test::PairRms(r.summary);
    const std::vector<double> ref = auvsim::test::ReferencePairRms(kScenario, duration);
    ASSERT_EQ(got.size(), 5u);
    ASSERT_EQ(got.size(), ref.size());
    for (std::size_t i = 0; i < got.size(); ++i) {
      EXPECT_NEAR(got[i], ref[i], 0.03) << "follower " << i + 1;
      std::printf("follower %zu: pair RMS on 3 hosts %.4f m, in-process %.4f m\n", i + 1, got[i],
                  ref[i]);
    }
  }

  static inline Namespaces* ns_ = nullptr;
  static inline std::string skip_;
};

// Secure (DDS-Security on, simple discovery to the hosts' addresses). Fast DDS 2.9.1 can leave
// a secure pair unauthenticated (docs/design.md "DDS-Security"); the launcher then restarts
// the processes left not ready, once (AStuckSecureStartIsRestartedOnce).
TEST_F(RunMultihostTest, SecurePaperScenarioOnThreeHostsMatchesInProcess) {
  const long rx2 = ns_->RxBytes(2), rx3 = ns_->RxBytes(3);
  const RunResult r = RunOnHosts("multihost_secure", PaperHosts(), 30.0, {"--secure"});
  if (r.summary.is_object() && !r.summary["launcher"]["startup_restarts"].empty()) {
    std::printf("restarted during start-up: %s\n",
                r.summary["launcher"]["startup_restarts"].dump().c_str());
  }
  CheckPaperRun(r, 30.0);
  if (r.summary.is_object()) {
    EXPECT_TRUE(r.summary["launcher"]["secure"].get<bool>());
  }
  // The followers' samples went over the hosts' links (an agent's 100 Hz exchange for 30 s
  // is megabytes; discovery alone is kilobytes).
  EXPECT_GT(ns_->RxBytes(2) - rx2, 500000) << "host 2 received almost nothing over its link";
  EXPECT_GT(ns_->RxBytes(3) - rx3, 500000) << "host 3 received almost nothing over its link";
}

// Insecure, discovery through a Fast DDS discovery server on host 1 at its bridge address.
TEST_F(RunMultihostTest, InsecureWithDiscoveryServerOnTheFirstHost) {
  const RunResult r =
      RunOnHosts("multihost_server", PaperHosts(), 20.0, {"--insecure", "--discovery", "server"});
  CheckPaperRun(r, 20.0);
  EXPECT_NE(r.output.find("discovery server at 10.251.0.1:"), std::string::npos) << r.output;
}

// A host whose processes reach no one (the bridge's own namespace: no address, no route) makes
// the start-up fail, naming what was not ready and where.
TEST_F(RunMultihostTest, HostThatReachesNoOneFailsStartUp) {
  const std::string hosts =
      "hosts:\n" +
      Host("h1", "10.251.0.1", ns_->Name(1),
           "    link_emulator: true\n    formation_monitor: true\n    vehicles: [1, 2, 3]\n") +
      Host("h2", "10.251.0.2", ns_->Name(2), "    vehicles: [4, 5]\n") +
      Host("cut", "10.251.0.9", "auvmh" + std::to_string(getpid()) + "-br", "    vehicles: [6]\n");
  const RunResult r = RunOnHosts("multihost_cut", hosts, 20.0, {"--startup-timeout", "8"});
  EXPECT_EQ(r.rc, 3) << r.output;
  EXPECT_NE(r.output.find("not ready: agent_6 on cut (1 of 8)"), std::string::npos) << r.output;
}

// What is refused before anything starts (no namespaces needed).
TEST(RunMultihostRefusalTest, WrongHostAssignmentIsRefused) {
  const std::string hosts =
      "hosts:\n" +
      Host("a", "10.251.0.1", "x", "    link_emulator: true\n    vehicles: [1, 2, 3]\n") +
      Host("b", "10.251.0.2", "y", "    formation_monitor: true\n    vehicles: [3, 4, 5]\n");
  const RunResult twice = RunOnHosts("multihost_twice", hosts, 5.0, {});
  EXPECT_EQ(twice.rc, 2) << twice.output;
  EXPECT_NE(twice.output.find("hosts[1].vehicles[0]: vehicle 3 is already on host 'a' "
                              "(hosts[0].vehicles[2], line 6)"),
            std::string::npos)
      << twice.output;
  EXPECT_NE(twice.output.find(".hosts.yaml:11:"), std::string::npos) << twice.output;
  const std::string fixed = hosts.substr(0, hosts.rfind("[3, 4, 5]")) + "[4, 5]\n";
  const RunResult missing = RunOnHosts("multihost_missing", fixed, 5.0, {});
  EXPECT_EQ(missing.rc, 2) << missing.output;
  EXPECT_NE(missing.output.find("hosts: on no host: vehicle 6"), std::string::npos)
      << missing.output;
  const RunResult unknown = RunOnHosts("multihost_unknown", fixed + "    vehicle: [6]\n", 5.0, {});
  EXPECT_NE(unknown.output.find("unknown key 'vehicle' (did you mean 'vehicles'?)"),
            std::string::npos)
      << unknown.output;
  // Over shared memory the hosts could not reach each other: refused.
  const fs::path dir = auvsim::test::FreshRunDir("multihost_shm");
  std::ofstream(dir.string() + ".yaml")
      << hosts.substr(0, hosts.rfind("[3, 4, 5]")) << "[4, 5, 6]\n";
  const int rc = auvsim::test::WaitExit(auvsim::test::StartAuvsim(
      {"run", kScenario, "--hosts", dir.string() + ".yaml", "--out", dir.string()},
      dir.string() + ".out"));
  EXPECT_EQ(rc, 2);
  EXPECT_NE(Slurp(dir.string() + ".out").find("--hosts needs --transport udp"), std::string::npos);
  fs::remove_all(dir);
  fs::remove(dir.string() + ".yaml");
  fs::remove(dir.string() + ".out");
}

}  // namespace

namespace {

// A host whose command runs the program as its child instead of exec'ing it (as ssh does;
// here `timeout`, on this machine's loopback): /proc sees the command, so the summary has no
// CPU or memory figures for those processes and says why, rather than the command's.
TEST(RunMultihostLocalTest, CommandThatDoesNotExecHasNoResourceFigures) {
  const std::string hosts =
      "hosts:\n  - name: here\n    address: 127.0.0.1\n    link_emulator: true\n"
      "    formation_monitor: true\n    vehicles: [1, 2, 3]\n"
      "  - name: wrapped\n    address: 127.0.0.2\n    command: [timeout, \"600\"]\n"
      "    vehicles: [4, 5, 6]\n";
  const RunResult r = RunOnHosts("multihost_wrapped", hosts, 5.0, {"--insecure"});
  ASSERT_EQ(r.rc, 0) << r.output;
  for (const json& p : r.summary["processes"]) {
    const bool wrapped = p["host"] == "wrapped";
    EXPECT_EQ(p["cpu_s"].is_null(), wrapped) << p.dump();
    EXPECT_EQ(p.value("resources", "").find("runs 'timeout'") != std::string::npos, wrapped)
        << p.dump();
  }
}

}  // namespace

namespace {

// A secure start whose last process stays not ready while the others are (as Fast DDS 2.9.1's
// handshake race leaves a pair, docs/design.md "DDS-Security") is restarted once and the run
// goes on. Here the host's command hangs the first start of its one agent (it sleeps instead
// of running it) and runs it when started again; on this machine's loopback.
TEST(RunMultihostLocalTest, AStuckSecureStartIsRestartedOnce) {
  const fs::path flag = auvsim::test::FreshRunDir("multihost_stuck_flag");
  const std::string hosts =
      "hosts:\n  - name: here\n    address: 127.0.0.1\n    link_emulator: true\n"
      "    formation_monitor: true\n    vehicles: [1, 2, 3, 4, 5]\n"
      "  - name: stuck\n    address: 127.0.0.2\n"
      "    command: [sh, -c, 'if [ -e " +
      flag.string() + " ]; then exec \"$@\"; fi; touch " + flag.string() +
      "; exec sleep 600', hang-once]\n    vehicles: [6]\n";
  const RunResult r = RunOnHosts("multihost_stuck", hosts, 5.0, {"--secure"});
  fs::remove(flag);
  ASSERT_EQ(r.rc, 0) << r.output;
  EXPECT_NE(r.output.find("auv_agent[6] not ready"), std::string::npos) << r.output;
  EXPECT_EQ(r.summary["launcher"]["startup_restarts"], json::array({"agent_6"}));
  for (const json& p : r.summary["processes"]) {
    EXPECT_EQ(p["restarts"].get<int>(), p["name"] == "auv_agent[6]" ? 1 : 0) << p.dump();
    EXPECT_FALSE(p["failed"].get<bool>()) << p.dump();
  }
}

}  // namespace
