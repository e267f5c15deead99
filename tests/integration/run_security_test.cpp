// DDS-Security of `auvsim run` (on by default), with real processes over real DDS on a private
// domain: one secure run, then participants of our own on its domain with no certificate, with
// the agents' certificate, with an observer identity issued for the run, and `auvsim link`
// with the run's operator identity.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "auvsim_msgs.h"
#include "common/base/messages.hpp"
#include "idl/bridge/convert.hpp"
#include "idl/bridge/participant.hpp"
#include "runtime/security.hpp"
#include "tests/integration/dds_test_support.hpp"
#include "tests/integration/run_test_support.hpp"

namespace {

namespace fs = std::filesystem;
namespace fdds = eprosima::fastdds::dds;
namespace bridge = auvsim::dds;
using auvsim::test::Slurp;
using json = nlohmann::json;

constexpr bridge::TopicKind kAllTopics[] = {
    bridge::TopicKind::kPositionTx,  bridge::TopicKind::kPositionRx, bridge::TopicKind::kTruth,
    bridge::TopicKind::kLinkCommand, bridge::TopicKind::kLinkStats,  bridge::TopicKind::kRunControl,
    bridge::TopicKind::kLinkEvents,  bridge::TopicKind::kMediumStats};

/// Samples of every kind that arrived at `readers` (any type: counted through SampleInfo).
long CountSamples(const std::vector<fdds::DataReader*>& readers) {
  long n = 0;
  for (fdds::DataReader* r : readers) n += static_cast<long>(r->get_unread_count());
  return n;
}

/// The names of the participants a participant discovered.
class DiscoveredNames : public fdds::DomainParticipantListener {
 public:
  void on_participant_discovery(
      fdds::DomainParticipant* /*p*/,
      eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    if (info.status != eprosima::fastrtps::rtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT) {
      return;
    }
    std::lock_guard lock(mutex_);
    names_.emplace_back(info.info.m_participantName.to_string());
  }
  bool Saw(const std::string& name) {
    std::lock_guard lock(mutex_);
    return std::find(names_.begin(), names_.end(), name) != names_.end();
  }

 private:
  std::mutex mutex_;
  std::vector<std::string> names_;
};

class RunSecurityTest : public testing::Test {
 protected:
  static void SetUpTestSuite();
  static void TearDownTestSuite();
  static void RunDirectoryHoldsCredentialsWithPrivateKeys();
  static void StrangerReceivesNothingAndReachesNoOne();
  static void AgentCertificateCannotSteerTheRun();
  static void IssuedObserverReadsButCannotWrite();
  static void OperatorLinkCommandWorks();

  /// A participant of our own on the run's domain (shared memory), as `identity` of the run's
  /// security directory, or with no certificate when `identity` is empty.
  static bridge::ParticipantOptions Options(const std::string& identity) {
    bridge::ParticipantOptions po;
    po.domain = domain_;
    po.name = identity.empty() ? "stranger" : "test_" + identity;
    po.transport = bridge::Transport::kSharedMemory;
    if (!identity.empty()) {
      po.security_dir = security_.string();
      po.security_identity = identity;
    }
    return po;
  }

  static inline fs::path dir_;
  static inline fs::path security_;
  static inline pid_t run_ = -1;
  static inline int domain_ = -1;
  static inline bool started_ = false;
};

void RunSecurityTest::SetUpTestSuite() {
  dir_ = auvsim::test::FreshRunDir("security");
  security_ = dir_ / "security";
  run_ = auvsim::test::StartAuvsim({"run", AUVSIM_SOURCE_DIR "/tests/data/prism_forward_20hz.yaml",
                                    "--duration", "25", "--out", dir_.string(), "-q"},
                                   dir_.string() + ".out");
  for (int i = 0; i < 600 && !fs::exists(dir_ / "epoch"); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (!fs::exists(dir_ / "epoch")) return;
  domain_ = json::parse(Slurp((dir_ / "run.json").string()))["domain"].get<int>();
  setenv("FASTRTPS_DEFAULT_PROFILES_FILE", AUVSIM_SOURCE_DIR "/deploy/fastdds/shm_only.xml", 1);
  started_ = true;
}

void RunSecurityTest::TearDownTestSuite() {
  if (run_ > 0) {
    const int rc = auvsim::test::WaitExit(run_);
    const json summary = json::parse(Slurp((dir_ / "summary.json").string()), nullptr, false);
    // Nothing a stranger or an agent's certificate wrote changed the run: it ran its duration
    // (a run_control stop or a loss-1 link_command would have ended it or broken the formation).
    EXPECT_EQ(rc, 0) << Slurp(dir_.string() + ".out");
    ASSERT_TRUE(summary.is_object()) << Slurp(dir_.string() + ".out");
    EXPECT_TRUE(summary["complete"].get<bool>());
    EXPECT_TRUE(summary["launcher"]["secure"].get<bool>());
    EXPECT_EQ(Slurp((dir_ / "logs/link_emulator.log").string()).find("stop requested"),
              std::string::npos);
    // Each agent discovered, and so authenticated with, the link emulator and the monitor, and
    // the participants this test made with an identity that may talk to it (the agent_2
    // certificate, the observer): never another agent (2 N handshakes, not N^2 / 2).
    for (int id = 1; id <= 6; ++id) {
      const json stats =
          json::parse(Slurp((dir_ / ("logs/agent_" + std::to_string(id) + "_stats.json")).string()),
                      nullptr, false);
      ASSERT_TRUE(stats.is_object()) << "agent " << id;
      EXPECT_GE(stats["participants_discovered"].get<int>(), 2) << "agent " << id;
      EXPECT_LE(stats["participants_discovered"].get<int>(), 5) << "agent " << id;
    }
  }
}

// The run's material: a CA, a certificate per role, private keys readable by the owner only.
void RunSecurityTest::RunDirectoryHoldsCredentialsWithPrivateKeys() {
  ASSERT_TRUE(started_) << Slurp(dir_.string() + ".out");
  for (const char* role :
       {"agent_1", "agent_6", "link_emulator", "formation_monitor", "operator", "observer"}) {
    const std::string r = role;
    for (const std::string& f : {r + ".pem", r + ".key", "permissions_" + r + ".p7s"}) {
      EXPECT_TRUE(fs::is_regular_file(security_ / f)) << f;
    }
    struct stat st {};
    ASSERT_EQ(stat((security_ / (r + ".key")).c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 0777, 0600u) << r << ".key";
  }
  struct stat st {};
  ASSERT_EQ(stat((security_ / "ca.key").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  EXPECT_TRUE(fs::is_regular_file(security_ / "governance.p7s"));
}

// A participant with no certificate: 0 samples of any topic, no secure endpoint matches its
// readers, and nothing it writes is matched by anyone (the run goes on, checked at the end).
// Readers first, then writers, so that they do not match each other.
void RunSecurityTest::StrangerReceivesNothingAndReachesNoOne() {
  ASSERT_TRUE(started_);
  {
    DiscoveredNames seen;
    bridge::ParticipantOptions po = Options("");
    po.listener = &seen;
    bridge::Participant p(po);
    std::vector<fdds::DataReader*> readers;
    for (const bridge::TopicKind k : kAllTopics) readers.push_back(p.CreateReader(k));
    std::this_thread::sleep_for(std::chrono::seconds(3));  // a certified peer matches in ~1 s
    // It sees the run's link emulator and monitor (their announcements are not secret), so
    // what follows is access control refusing it, not a stranger that found no one. The agents
    // announce themselves to those two only, so it never learns of them.
    EXPECT_TRUE(seen.Saw("link_emulator"));
    EXPECT_TRUE(seen.Saw("formation_monitor"));
    EXPECT_FALSE(seen.Saw("auv_agent[1]"));
    EXPECT_EQ(CountSamples(readers), 0);
    for (fdds::DataReader* r : readers) {
      fdds::SubscriptionMatchedStatus st;
      r->get_subscription_matched_status(st);
      EXPECT_EQ(st.total_count, 0) << r->get_topicdescription()->get_name();
    }
  }
  bridge::Participant p(Options(""));
  fdds::DataWriter* stop = p.CreateWriter(bridge::TopicKind::kRunControl);
  fdds::DataWriter* cmd = p.CreateWriter(bridge::TopicKind::kLinkCommand);
  fdds::DataWriter* rx = p.CreateWriter(bridge::TopicKind::kPositionRx);
  for (std::uint64_t k = 0; k < 15; ++k) {
    auvsim::msgs::RunControl r;
    r.cmd_seq(100 + k);
    r.stop(true);
    r.reason("stranger");
    stop->write(&r);
    auvsim::LinkCommand c;
    c.cmd_seq = 100 + k;
    c.selector = "all";
    c.profile_yaml = "name: cut\nloss: 1.0\n";
    c.issuer = "stranger";
    auto m = bridge::ToMsg(c);
    cmd->write(&m);
    auvsim::PositionDelivery d{2, {1, static_cast<std::uint32_t>(k + 1), 0.0, {}}, 0.0};
    auto dm = bridge::ToMsg(d);
    rx->write(&dm);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  for (fdds::DataWriter* w : {stop, cmd, rx}) {
    fdds::PublicationMatchedStatus st;
    w->get_publication_matched_status(st);
    EXPECT_EQ(st.total_count, 0) << w->get_topic()->get_name();
  }
}

// With an agent's certificate (vehicle 2's): the topics only the operator and the emulator may
// write are refused by access control, and so are the deliveries to another vehicle; what the
// agent may do works (so the refusals are not a set-up error).
void RunSecurityTest::AgentCertificateCannotSteerTheRun() {
  ASSERT_TRUE(started_);
  bridge::Participant p(Options(bridge::AgentIdentity(2)));
  for (const bridge::TopicKind k : {bridge::TopicKind::kLinkCommand, bridge::TopicKind::kRunControl,
                                    bridge::TopicKind::kLinkStats}) {
    EXPECT_THROW(p.CreateWriter(k), bridge::MiddlewareError) << bridge::TopicName(k);
  }
  EXPECT_THROW(p.CreatePositionRxWriter(2), bridge::MiddlewareError);
  EXPECT_THROW(p.CreatePositionRxReader(3), bridge::MiddlewareError);
  EXPECT_THROW(p.CreateReader(bridge::TopicKind::kTruth), bridge::MiddlewareError);
  fdds::DataWriter* tx = p.CreateWriter(bridge::TopicKind::kPositionTx);
  fdds::DataReader* rx = p.CreatePositionRxReader(2);
  EXPECT_TRUE(auvsim::test::WaitFor(
      [&] {
        fdds::PublicationMatchedStatus st;
        tx->get_publication_matched_status(st);
        return st.current_count >= 1;  // the emulator's position_tx reader
      },
      std::chrono::seconds(10)));
  auvsim::msgs::PositionDelivery d;
  EXPECT_TRUE(
      auvsim::test::WaitFor([&] { return bridge::TakeNext(rx, d); }, std::chrono::seconds(10)));
  EXPECT_EQ(d.dst(), 2);
}

// An observer identity issued for the run reads truth and may write nothing.
void RunSecurityTest::IssuedObserverReadsButCannotWrite() {
  ASSERT_TRUE(started_);
  const std::string out = dir_.string() + ".observer.out";
  const int rc = auvsim::test::WaitExit(auvsim::test::StartAuvsim(
      {"security", "observer", "--run", dir_.string(), "--name", "viewer"}, out));
  ASSERT_EQ(rc, 0) << Slurp(out);
  EXPECT_TRUE(fs::is_regular_file(security_ / "viewer_profile.xml"));
  bridge::Participant p(Options("viewer"));
  fdds::DataReader* truth = p.CreateReader(bridge::TopicKind::kTruth);
  auvsim::msgs::VehicleTruth v;
  EXPECT_TRUE(
      auvsim::test::WaitFor([&] { return bridge::TakeNext(truth, v); }, std::chrono::seconds(10)));
  for (const bridge::TopicKind k : kAllTopics) {
    EXPECT_THROW(p.CreateWriter(k), bridge::MiddlewareError) << bridge::TopicName(k);
  }
}

// `auvsim link --run DIR` takes the run's operator identity: set and clear work as on an
// insecure run (each waits until the emulator's link_stats show the change on every link).
void RunSecurityTest::OperatorLinkCommandWorks() {
  ASSERT_TRUE(started_);
  const std::string out = dir_.string() + ".link.out";
  int rc = auvsim::test::WaitExit(auvsim::test::StartAuvsim(
      {"link", "set", "--run", dir_.string(), "--links", "1-2", "--loss", "0", "--delay-ms", "30"},
      out));
  ASSERT_EQ(rc, 0) << Slurp(out);
  rc = auvsim::test::WaitExit(
      auvsim::test::StartAuvsim({"link", "clear", "--run", dir_.string(), "--links", "1-2"}, out));
  EXPECT_EQ(rc, 0) << Slurp(out);
}

// One secure run for all of it (a run per check would cost its start-up each time).
TEST_F(RunSecurityTest, SecureRun) {
  {
    SCOPED_TRACE("RunDirectoryHoldsCredentialsWithPrivateKeys");
    RunDirectoryHoldsCredentialsWithPrivateKeys();
  }
  {
    SCOPED_TRACE("StrangerReceivesNothingAndReachesNoOne");
    StrangerReceivesNothingAndReachesNoOne();
  }
  {
    SCOPED_TRACE("AgentCertificateCannotSteerTheRun");
    AgentCertificateCannotSteerTheRun();
  }
  {
    SCOPED_TRACE("IssuedObserverReadsButCannotWrite");
    IssuedObserverReadsButCannotWrite();
  }
  {
    SCOPED_TRACE("OperatorLinkCommandWorks");
    OperatorLinkCommandWorks();
  }
}

/// Pair RMS per follower of 20 s of the paper scenario (Section IV, 100 Hz exchange) in real
/// time. (Time-scaled, the secure processes need up to twice the CPU and a loaded 2-core machine
/// then misses deadlines: that is a cost, measured by `deploy/bench.sh security`, not a change
/// of what is computed.)
std::vector<double> PaperPairRms(const std::string& name, bool secure) {
  const fs::path dir = auvsim::test::FreshRunDir(name);
  std::vector<std::string> args = {
      "run",        AUVSIM_SOURCE_DIR "/deploy/scenarios/paper_prism.yaml",
      "--duration", "20",
      "--out",      dir.string(),
      "-q"};
  args.emplace_back(secure ? "--secure" : "--insecure");
  const int rc = auvsim::test::WaitExit(auvsim::test::StartAuvsim(args, dir.string() + ".out"));
  EXPECT_EQ(rc, 0) << Slurp(dir.string() + ".out");
  const json summary = json::parse(Slurp((dir / "summary.json").string()), nullptr, false);
  std::vector<double> out;
  if (!summary.is_object()) return out;
  EXPECT_EQ(summary["launcher"]["secure"].get<bool>(), secure);
  for (const json& v : summary["vehicles"]) {
    if (v.contains("pair_error")) out.push_back(v["pair_error"]["rms_m"].get<double>());
  }
  fs::remove_all(dir);
  return out;
}

// Security changes nothing a run computes: the same scenario and seed, secure and insecure, give
// the same formation metrics (within what two distributed runs differ by: the tick phase of
// each process; 3 cm as between a distributed run and the in-process engine).
TEST(RunSecurityMetricsTest, SecureRunGivesTheInsecureMetrics) {
  const std::vector<double> secure = PaperPairRms("secure_metrics", true);
  const std::vector<double> insecure = PaperPairRms("insecure_metrics", false);
  ASSERT_EQ(secure.size(), 5u);
  ASSERT_EQ(insecure.size(), secure.size());
  for (std::size_t i = 0; i < secure.size(); ++i) {
    EXPECT_NEAR(secure[i], insecure[i], 0.03) << "follower " << i + 1;
    testing::Test::RecordProperty("pair_rms_secure_minus_insecure_" + std::to_string(i + 1),
                                  std::to_string(secure[i] - insecure[i]));
  }
}

/// `auvsim ARGS...` with the launcher's test hook on for `vehicle` (RunLauncher::HiddenAgent),
/// output to DIR.out; its exit status.
int RunWithHiddenAgent(int vehicle, const std::vector<std::string>& args, const fs::path& dir) {
  setenv("AUVSIM_TEST_HIDDEN_AGENT", std::to_string(vehicle).c_str(), 1);
  const pid_t pid = auvsim::test::StartAuvsim(args, dir.string() + ".out");
  unsetenv("AUVSIM_TEST_HIDDEN_AGENT");
  return auvsim::test::WaitExit(pid);
}

// A secure start whose agent the link emulator never hears of (as a handshake with it that
// never completes leaves the agent: matched by the monitor, never by the emulator) has that
// agent join again with a new participant, not killed (a killed agent can block a hub's port,
// docs/design.md "DDS-Security"), and the run goes on. The launcher's test hook starts agent 6
// with a participant id no hub announces itself to, telling only the monitor of it.
TEST(RunRejoinTest, AnAgentTheEmulatorNeverHeardOfJoinsAgain) {
  const fs::path dir = auvsim::test::FreshRunDir("rejoin");
  const int rc = RunWithHiddenAgent(6,
                                    {"run", AUVSIM_SOURCE_DIR "/deploy/scenarios/paper_prism.yaml",
                                     "--duration", "5", "--out", dir.string(), "-q"},
                                    dir);
  const std::string out = Slurp(dir.string() + ".out");
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("auv_agent[6] not ready"), std::string::npos) << out;
  EXPECT_NE(out.find("joins again as participant id"), std::string::npos) << out;
  const json summary = json::parse(Slurp((dir / "summary.json").string()), nullptr, false);
  ASSERT_TRUE(summary.is_object()) << out;
  EXPECT_TRUE(summary["complete"].get<bool>());
  EXPECT_EQ(summary["launcher"]["startup_rejoins"], json::array({"agent_6"}));
  EXPECT_EQ(summary["launcher"]["startup_restarts"], json::array());
  for (const json& p : summary["processes"]) {
    EXPECT_EQ(p["restarts"].get<int>(), 0) << p.dump();
    EXPECT_FALSE(p["failed"].get<bool>()) << p.dump();
  }
  // Before it joined again it had matched the monitor only; afterwards everything.
  const std::string log = Slurp((dir / "logs/auv_agent_6.log").string());
  const std::size_t stuck = log.find("position_tx readers 0, truth readers 1 (of 2)");
  const std::size_t rejoined = log.find("joining again as participant id");
  ASSERT_NE(stuck, std::string::npos) << log;
  ASSERT_NE(rejoined, std::string::npos) << log;
  EXPECT_LT(stuck, rejoined) << log;
  const json stats = json::parse(Slurp((dir / "logs/agent_6_stats.json").string()), nullptr, false);
  ASSERT_TRUE(stats.is_object());
  EXPECT_EQ(stats["rejoins"].get<int>(), 1);
  EXPECT_GT(stats["accepted"].get<int>(), 0);  // its leader's positions reached it
  // The monitor recorded it as any other follower.
  int with_pairs = 0;
  for (const json& v : summary["vehicles"]) with_pairs += v.contains("pair_error") ? 1 : 0;
  EXPECT_EQ(with_pairs, 5);
  fs::remove_all(dir);
}

}  // namespace

namespace {

// A secure start of more than 50 followers (RunLauncher::kRxGroupFromDestinations) puts the link
// emulator's position_rx writers on participants of 25 destinations each, which only their
// agents discover: each follower discovers the emulator, its group's participant and the
// monitor (3), the global leader, which receives nothing, the emulator and the monitor (2), and
// every follower's leader positions reach it through its group's participant. Follower 30
// starts as the launcher's test hook makes it (RunRejoinTest): known to the monitor only; it
// joins again, and its group's participant, which announces itself to the ids kept for that,
// then delivers to it like any other.
TEST(RunRxGroupsTest, FiftySixSecureAgentsGetTheirDeliveriesFromTheirGroup) {
  constexpr int kAgents = 56;
  const fs::path dir = auvsim::test::FreshRunDir("rx_groups");
  const std::string scenario = dir.string() + ".yaml";
  ASSERT_EQ(auvsim::test::WriteScaleScenario(dir, kAgents, 8), 0) << Slurp(dir.string() + ".gen");
  const int rc = RunWithHiddenAgent(30, {"run", scenario, "--out", dir.string(), "-q"}, dir);
  const std::string out = Slurp(dir.string() + ".out");
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("auv_agent[30] not ready"), std::string::npos) << out;
  const json summary = json::parse(Slurp((dir / "summary.json").string()), nullptr, false);
  ASSERT_TRUE(summary.is_object()) << out;
  EXPECT_TRUE(summary["complete"].get<bool>());
  EXPECT_TRUE(summary["launcher"]["secure"].get<bool>());
  EXPECT_EQ(summary["launcher"]["startup_rejoins"], json::array({"agent_30"}));
  // 55 followers: groups of 25, 25 and 5, after the ids of the run and the ones kept free.
  const std::string emulator = Slurp((dir / "logs/link_emulator.log").string());
  int groups = 0;
  for (std::size_t at = emulator.find("position_rx of vehicles"); at != std::string::npos;
       at = emulator.find("position_rx of vehicles", at + 1)) {
    ++groups;
  }
  EXPECT_EQ(groups, 3) << emulator;
  // run.json names them for a tool that reads their deliveries.
  const json run_info = json::parse(Slurp((dir / "run.json").string()), nullptr, false);
  ASSERT_TRUE(run_info.is_object());
  ASSERT_EQ(run_info["rx_groups"].size(), 3u) << run_info.dump();
  EXPECT_EQ(run_info["rx_groups"][2]["vehicles"].size(), 5u) << run_info.dump();
  int followers = 0;
  for (const json& v : summary["vehicles"]) {
    const int id = v["id"].get<int>();
    const json stats =
        json::parse(Slurp((dir / ("logs/agent_" + std::to_string(id) + "_stats.json")).string()),
                    nullptr, false);
    ASSERT_TRUE(stats.is_object()) << "agent " << id;
    const bool follower = v.contains("pair_error");
    followers += follower ? 1 : 0;
    // Agent 30's count is both its participants' (the first one's monitor, the second's three).
    if (id == 30) {
      EXPECT_GE(stats["participants_discovered"].get<int>(), 4) << "agent " << id;
    } else {
      EXPECT_EQ(stats["participants_discovered"].get<int>(), follower ? 3 : 2) << "agent " << id;
    }
    if (follower) {
      EXPECT_GT(stats["accepted"].get<int>(), 0) << "agent " << id;
    }
    EXPECT_EQ(stats["rejoins"].get<int>(), id == 30 ? 1 : 0) << "agent " << id;
  }
  EXPECT_EQ(followers, kAgents - 1);
  if (!HasFailure()) auvsim::test::RemoveRunFiles(dir);
}

}  // namespace
