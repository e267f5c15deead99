// Hostile samples and commands sent into a live distributed run by a participant the project
// did not write (real processes, real DDS, a private domain): each is rejected where it enters,
// counted by reason in summary.json, and the run flies on with bounded memory. One run, then
// one test per hostile input, plus fuzzed samples of every topic. The run is --insecure: this
// is the second line of defence, against a participant that got in (a run with DDS-Security
// keeps such a participant out altogether: run_security_test).
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "auvsim_msgs.h"
#include "common/base/messages.hpp"
#include "idl/bridge/convert.hpp"
#include "idl/bridge/participant.hpp"
#include "runtime/sim_clock.hpp"
#include "tests/integration/run_test_support.hpp"

namespace fs = std::filesystem;
namespace bridge = auvsim::dds;
using auvsim::test::Slurp;
using nlohmann::json;

namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

// Random field values, hostile on purpose: non-finite, huge, tiny, plausible.
class Fuzz {
 public:
  explicit Fuzz(std::uint64_t seed) : rng_(seed) {}
  double Real() {
    switch (Int(0, 5)) {
      case 0:
        return kNan;
      case 1:
        return (Int(0, 1) ? 1 : -1) * std::numeric_limits<double>::infinity();
      case 2:
        return std::uniform_real_distribution<double>(-1e300, 1e300)(rng_);
      case 3:
        return std::uniform_real_distribution<double>(-1e-300, 1e-300)(rng_);
      default:
        return std::uniform_real_distribution<double>(-100.0, 100.0)(rng_);
    }
  }
  long long Int(long long lo, long long hi) {
    return std::uniform_int_distribution<long long>(lo, hi)(rng_);
  }
  std::uint64_t U64() { return rng_(); }
  std::string Bytes(std::size_t max_len) {
    std::string s(static_cast<std::size_t>(Int(0, static_cast<long long>(max_len))), '\0');
    for (char& c : s) c = static_cast<char>(Int(1, 255));
    return s;
  }

 private:
  std::mt19937_64 rng_;
};

class RunHostileTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite();
  static void TearDownTestSuite() {
    if (!failed_) fs::remove_all(dir_);
  }
  void TearDown() override { failed_ = failed_ || HasFailure(); }

  /// summary.json's count of `kind` rejected by `process` (0 if none).
  static std::uint64_t Rejected(const std::string& process, const std::string& kind) {
    const json& by = summary_["rejections"]["by_process"];
    if (!by.contains(process) || !by[process].contains(kind)) return 0;
    return by[process][kind].get<std::uint64_t>();
  }
  static const json& Vehicle(int id) {
    for (const json& v : summary_["vehicles"]) {
      if (v["id"] == id) return v;
    }
    static const json none;
    return none;
  }

  static inline fs::path dir_;
  static inline int exit_code_ = -1;
  static inline json summary_;
  static inline bool failed_ = false;
};

// Copies of genuine samples, from readers of our own, to forge plausible ones.
struct Genuine {
  bridge::Participant* p;
  eprosima::fastdds::dds::DataReader* tx;
  eprosima::fastdds::dds::DataReader* rx;
  auvsim::PositionSample last_tx_1;    // newest position_tx of vehicle 1
  auvsim::PositionDelivery last_rx_2;  // newest delivery to vehicle 2
  bool has_tx = false;
  bool has_rx = false;
  /// Takes what arrived; true once both are known and a delivery to 2 came in just now.
  bool Refresh() {
    auvsim::msgs::PositionSample m;
    while (bridge::TakeNext(tx, m)) {
      if (m.src() == 1) {
        last_tx_1 = bridge::FromMsg(m);
        has_tx = true;
      }
    }
    auvsim::msgs::PositionDelivery d;
    bool fresh = false;
    while (bridge::TakeNext(rx, d)) {
      if (d.dst() == 2) {
        last_rx_2 = bridge::FromMsg(d);
        has_rx = fresh = true;
      }
    }
    return has_tx && fresh;
  }
};

void SendPoisonedSequences(bridge::Participant& p, Genuine& g) {
  auto* tx = p.CreateWriter(bridge::TopicKind::kPositionTx);
  auto* rx = p.CreateWriter(bridge::TopicKind::kPositionRx);
  std::this_thread::sleep_for(std::chrono::seconds(1));
  for (int k = 0; k < 5; ++k) {
    while (!g.Refresh()) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    for (const std::uint32_t seq : {0xFFFFFFFFu, g.last_rx_2.sample.seq + 0x40000000u}) {
      auvsim::PositionDelivery d = g.last_rx_2;
      d.sample.seq = seq;
      d.sample.t_tx += 0.001;
      auto m = bridge::ToMsg(d);
      rx->write(&m);
      auvsim::PositionSample s = g.last_tx_1;
      s.seq = seq == 0xFFFFFFFFu ? seq : s.seq + 0x40000000u;
      s.t_tx += 0.001;
      auto ms = bridge::ToMsg(s);
      tx->write(&ms);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
  }
}

void SendImplausiblePositions(bridge::Participant& p, Genuine& g, const auvsim::SimClock& clock) {
  auto* rx = p.CreateWriter(bridge::TopicKind::kPositionRx);
  std::this_thread::sleep_for(std::chrono::seconds(1));
  for (int k = 0; k < 5; ++k) {
    while (!g.Refresh()) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    auvsim::PositionDelivery d = g.last_rx_2;
    d.sample.seq += 1;
    d.sample.p_N += auvsim::Vec3(300, 0, 0);
    d.sample.t_tx = clock.Now() + 0.5;  // 300 m off and 0.5 s ahead
    auto m = bridge::ToMsg(d);
    rx->write(&m);
    d.sample.t_tx = clock.Now();  // 300 m off, now
    m = bridge::ToMsg(d);
    rx->write(&m);
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
  }
}

void SendFileProfiles(bridge::Participant& p) {
  auto* w = p.CreateWriter(bridge::TopicKind::kLinkCommand);
  std::this_thread::sleep_for(std::chrono::seconds(1));
  std::uint64_t seq = 1000;
  for (const std::string& profile :
       {std::string("/etc/hostname"), std::string("/dev/zero"), std::string("../../etc/passwd"),
        "name: huge\n# " + std::string(1 << 20, 'x')}) {
    auvsim::LinkCommand c;
    c.cmd_seq = ++seq;
    c.selector = "all";
    c.profile_yaml = profile;
    c.duration_s = 8.0;
    c.issuer = "made-up";
    auto m = bridge::ToMsg(c);
    w->write(&m);
  }
  std::this_thread::sleep_for(std::chrono::seconds(1));
}

void SendSpoofedTruth(bridge::Participant& p, const auvsim::SimClock& clock) {
  auto* w = p.CreateWriter(bridge::TopicKind::kTruth);
  std::this_thread::sleep_for(std::chrono::seconds(1));
  for (int k = 0; k < 5; ++k) {
    auvsim::VehicleTruth v;
    v.id = 1;
    v.t = 1e9;  // far future
    auto m = bridge::ToMsg(v);
    w->write(&m);
    v.t = clock.Now();
    v.eta(0) = kNan;  // not finite
    m = bridge::ToMsg(v);
    w->write(&m);
    v.id = 99;  // no such vehicle
    v.eta(0) = 0.0;
    m = bridge::ToMsg(v);
    w->write(&m);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
}

// Seeded random samples of every topic (run_control only with stop = false: a stop request is
// a command, refused by access control, not by validation).
void SendFuzz(bridge::Participant& p, std::uint64_t seed) {
  Fuzz f(seed);
  auto* tx = p.CreateWriter(bridge::TopicKind::kPositionTx);
  auto* rx = p.CreateWriter(bridge::TopicKind::kPositionRx);
  auto* truth = p.CreateWriter(bridge::TopicKind::kTruth);
  auto* cmd = p.CreateWriter(bridge::TopicKind::kLinkCommand);
  auto* stats = p.CreateWriter(bridge::TopicKind::kLinkStats);
  auto* ctl = p.CreateWriter(bridge::TopicKind::kRunControl);
  auto* events = p.CreateWriter(bridge::TopicKind::kLinkEvents);
  std::this_thread::sleep_for(std::chrono::seconds(1));
  for (int k = 0; k < 200; ++k) {
    auvsim::msgs::PositionSample s;
    s.src(static_cast<unsigned short>(f.Int(0, 8)));
    s.seq(static_cast<std::uint32_t>(f.U64()));
    s.t_tx(f.Real());
    s.p_N({f.Real(), f.Real(), f.Real()});
    tx->write(&s);
    auvsim::msgs::PositionDelivery d;
    d.dst(static_cast<unsigned short>(f.Int(0, 8)));
    d.src(static_cast<unsigned short>(f.Int(0, 8)));
    d.seq(static_cast<std::uint32_t>(f.U64()));
    d.t_tx(f.Real());
    d.t_rx(f.Real());
    d.p_N({f.Real(), f.Real(), f.Real()});
    rx->write(&d);
    auvsim::msgs::VehicleTruth v;
    v.id(static_cast<unsigned short>(f.Int(0, 8)));
    v.t(f.Real());
    for (double& x : v.eta()) x = f.Real();
    for (double& x : v.nu()) x = f.Real();
    v.ticks(f.U64());
    truth->write(&v);
    auvsim::msgs::LinkCommand c;
    c.cmd_seq(f.U64());
    c.selector(f.Bytes(80));
    c.profile_yaml(f.Bytes(k % 10 == 0 ? 40000 : 200));
    c.start_t(f.Real());
    c.duration_s(f.Real());
    c.issuer(f.Bytes(200));
    cmd->write(&c);
    auvsim::msgs::LinkStats l;
    l.src(static_cast<unsigned short>(f.Int(0, 8)));
    l.dst(static_cast<unsigned short>(f.Int(0, 8)));
    l.sent(f.U64());
    l.delay_mean(f.Real());
    l.delay_max(f.Real());
    l.profile(f.Bytes(300));
    l.t(f.Real());
    stats->write(&l);
    auvsim::msgs::RunControl r;
    r.cmd_seq(f.U64());
    r.stop(false);
    r.reason(f.Bytes(300));
    ctl->write(&r);
    auvsim::msgs::LinkEventBatch b;
    b.batch_seq(f.U64());
    b.events().resize(static_cast<std::size_t>(f.Int(0, 50)));
    for (auto& e : b.events()) {
      e.src(static_cast<unsigned short>(f.Int(0, 8)));
      e.fate(static_cast<std::uint8_t>(f.Int(0, 255)));
      e.reason(static_cast<std::uint8_t>(f.Int(0, 255)));
      e.t_tx(f.Real());
    }
    events->write(&b);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

void RunHostileTest::SetUpTestSuite() {
  dir_ = auvsim::test::FreshRunDir("hostile");
  const pid_t run =
      auvsim::test::StartAuvsim({"run", AUVSIM_SOURCE_DIR "/tests/data/prism_forward_20hz.yaml",
                                 "--duration", "45", "--out", dir_.string(), "-q", "--insecure"},
                                dir_.string() + ".out");
  for (int i = 0; i < 600 && !fs::exists(dir_ / "epoch"); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (!fs::exists(dir_ / "epoch")) {
    failed_ = true;
    return;
  }
  const int domain = json::parse(Slurp((dir_ / "run.json").string()))["domain"].get<int>();
  const auvsim::SimClock clock(std::stod(Slurp((dir_ / "epoch").string())), 1.0);
  setenv("FASTRTPS_DEFAULT_PROFILES_FILE", AUVSIM_SOURCE_DIR "/deploy/fastdds/shm_only.xml", 1);
  bridge::ParticipantOptions po;
  po.domain = domain;
  po.name = "hostile";
  po.transport = bridge::Transport::kSharedMemory;
  {
    bridge::Participant p(po);
    Genuine g{&p,
              p.CreateReader(bridge::TopicKind::kPositionTx),
              p.CreateReader(bridge::TopicKind::kPositionRx),
              {},
              {}};
    SendPoisonedSequences(p, g);
    SendImplausiblePositions(p, g, clock);
    SendFileProfiles(p);
    SendSpoofedTruth(p, clock);
    SendFuzz(p, 12);
  }
  exit_code_ = auvsim::test::WaitExit(run);
  summary_ = json::parse(Slurp((dir_ / "summary.json").string()), nullptr, false);
  std::printf("rejections: %s\n", summary_["rejections"].dump().c_str());
  if (summary_.contains("processes")) {
    for (const json& proc : summary_["processes"]) {
      std::printf("%s: rss max %s kB\n", proc["name"].get<std::string>().c_str(),
                  proc["rss_kb"]["max"].dump().c_str());
    }
  }
}

// The run as a whole: it completed, every process is alive at the end, memory stayed small
// (a process reading /dev/zero grew to 1.5 GB in 11 s), and the metrics exist.
TEST_F(RunHostileTest, RunFliesOnWithBoundedMemory) {
  ASSERT_TRUE(summary_.is_object()) << Slurp(dir_.string() + ".out");
  EXPECT_EQ(exit_code_, 0) << Slurp(dir_.string() + ".out");
  EXPECT_TRUE(summary_["complete"].get<bool>());
  EXPECT_FALSE(summary_["diverged"].get<bool>());
  for (const json& proc : summary_["processes"]) {
    EXPECT_FALSE(proc["failed"].get<bool>()) << proc.dump();
    EXPECT_LT(proc["rss_kb"]["max"].get<double>(), 150.0 * 1024) << proc.dump();
  }
  EXPECT_TRUE(fs::exists(dir_ / "trajectory.csv"));
}

// seq 0xFFFFFFFF and a jump of 2^30, on position_rx (the follower) and position_tx (the
// emulator, whose gap counter wrapped to 4.3e9): the follower flies like its peers, and the
// link's unintended gaps stay those of the run (none on shared memory).
TEST_F(RunHostileTest, PoisonedSequenceNumbers) {
  EXPECT_GE(Rejected("auv_agent[2]", "position_rx/seq_jump"), 1u);
  EXPECT_GE(Rejected("link_emulator", "position_tx/seq_jump"), 1u);
  for (const json& l : summary_["links"]) EXPECT_LT(l["unintended_gaps"].get<double>(), 100.0);
  const double rms2 = Vehicle(2)["pair_error"]["rms_m"].get<double>();
  const double rms3 = Vehicle(3)["pair_error"]["rms_m"].get<double>();
  EXPECT_NEAR(rms2, rms3, 0.05);
}

// 300 m off and 0.5 s ahead (it made the vehicle diverge within 30 ms), and 300 m off now.
TEST_F(RunHostileTest, ImplausiblePositions) {
  EXPECT_GE(Rejected("auv_agent[2]", "position_rx/future"), 5u);
  EXPECT_GE(Rejected("auv_agent[2]", "position_rx/unreachable"), 5u);
  EXPECT_FALSE(summary_["diverged"].get<bool>());
  EXPECT_TRUE(summary_["failure"].is_null());
}

// Paths as link_command profiles are never opened; an inline profile of 1 MB is too large.
TEST_F(RunHostileTest, LinkCommandPathsAndHugeProfiles) {
  for (const char* proc : {"link_emulator", "formation_monitor"}) {
    EXPECT_GE(Rejected(proc, "link_command/profile_path"), 3u) << proc;
    EXPECT_GE(Rejected(proc, "link_command/profile_too_large"), 1u) << proc;
  }
  const std::string logs = Slurp((dir_ / "logs/link_emulator.log").string()) +
                           Slurp((dir_ / "logs/formation_monitor.log").string());
  EXPECT_EQ(logs.find("/etc/hostname"), std::string::npos) << "a path was echoed";
  for (const json& l : summary_["links"]) EXPECT_EQ(l["dropped"].get<double>(), 0.0) << l.dump();
}

// truth at t = 1e9 (the monitor failed with bad_alloc at the end), NaN, an unknown id.
TEST_F(RunHostileTest, SpoofedTruth) {
  EXPECT_GE(Rejected("formation_monitor", "truth/future"), 5u);
  EXPECT_GE(Rejected("formation_monitor", "truth/non_finite"), 5u);
  EXPECT_GE(Rejected("formation_monitor", "truth/wrong_source"), 5u);
  EXPECT_GE(Rejected("link_emulator", "truth/future"), 5u);
  ASSERT_TRUE(summary_["formation"]["leader_rms_m"].is_number());
  EXPECT_LT(summary_["formation"]["leader_rms_m"].get<double>(), 1.0);
  EXPECT_LT(fs::file_size(dir_ / "trajectory.csv"), 10u << 20);
}

// Fuzzed samples of every topic: rejected by several reasons in every process that reads them.
TEST_F(RunHostileTest, FuzzedSamplesOfEveryTopic) {
  const json& total = summary_["rejections"]["total"];
  for (const char* kind : {"position_tx/non_finite", "position_tx/wrong_source", "truth/non_finite",
                           "link_command/field_too_long", "link_command/profile_too_large",
                           "link_stats/unknown_link"}) {
    EXPECT_GE(total.value(kind, 0), 1) << kind << " in " << total.dump();
  }
  EXPECT_GE(Rejected("auv_agent[2]", "position_rx/non_finite") +
                Rejected("auv_agent[2]", "position_rx/wrong_source"),
            1u);
}

}  // namespace
