// The real link_emulator process on a tiny scenario (links 1 -> 2 and 2 -> 3), driven from the
// test: leader samples in on position_tx, the follower's deliveries out on position_rx,
// counters on link_stats, and a clean SIGTERM shutdown that leaves nothing in /dev/shm.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "auvsim_msgs.h"
#include "dds_test_support.hpp"
#include "idl/bridge/convert.hpp"
#include "idl/bridge/participant.hpp"
#include "runtime/sim_clock.hpp"

namespace auvsim {
namespace {

namespace fdds = eprosima::fastdds::dds;
using std::chrono::duration;

using test::Child;
using test::ShmFilesOf;

class DdsEmulator : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { test::UseShmOnlyProfile(); }

  static std::string Emulator() { return std::string(AUVSIM_BIN_DIR) + "/link_emulator"; }
  static std::string Scenario() {
    return std::string(AUVSIM_SOURCE_DIR) + "/tests/data/dds_pair.yaml";
  }
};

/// Waits until the emulator matched the test's position_tx writer and position_rx reader.
void ExpectMatched(fdds::DataWriter* tx, fdds::DataReader* rx) {
  ASSERT_TRUE(test::WaitFor(
      [&] {
        fdds::PublicationMatchedStatus pub;
        tx->get_publication_matched_status(pub);
        fdds::SubscriptionMatchedStatus sub;
        rx->get_subscription_matched_status(sub);
        return pub.current_count >= 1 && sub.current_count >= 1;
      },
      duration<double>(20.0)))
      << "the emulator never matched";
  // This reader seeing the emulator's position_rx writer does not mean that writer has seen
  // this reader yet: the two learn of each other in the same discovery exchange, not at the
  // same instant, and a volatile sample written in between is not delivered here (38 of 39
  // on a loaded machine). Give the exchange time to complete on both sides.
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
}

/// Sends seq 1..last from the leader, `skipped` deliberately left out; `sent` gets the seqs.
void SendWithAGap(const SimClock& clock, fdds::DataWriter* tx, std::uint32_t last,
                  std::uint32_t skipped, std::vector<std::uint32_t>& sent) {
  for (std::uint32_t seq = 1; seq <= last; ++seq) {
    if (seq == skipped) continue;
    // 1 cm per sample from the leader's start (0, 0, 0): a plausible 2 m/s at 5 ms.
    PositionSample s{1, seq, clock.Now(), Vec3(0.01 * seq, 0.005 * seq, 0.0)};
    msgs::PositionSample m = dds::ToMsg(s);
    ASSERT_TRUE(tx->write(&m));
    sent.push_back(seq);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

/// Every sample sent reaches vehicle 2, in order.
void ExpectDeliveredInOrder(fdds::DataReader* rx, const std::vector<std::uint32_t>& sent) {
  std::vector<PositionDelivery> got;
  EXPECT_TRUE(test::WaitFor(
      [&] {
        msgs::PositionDelivery m;
        while (dds::TakeNext(rx, m)) got.push_back(dds::FromMsg(m));
        return got.size() >= sent.size();
      },
      duration<double>(10.0)));
  ASSERT_EQ(got.size(), sent.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].dst, 2);
    EXPECT_EQ(got[i].sample.src, 1);
    EXPECT_EQ(got[i].sample.seq, sent[i]) << "every sample, in order";
    EXPECT_EQ(got[i].sample.p_N.x(), 0.01 * static_cast<double>(sent[i]));
    EXPECT_GE(got[i].t_rx, got[i].sample.t_tx) << "ideal channel: t_rx = arrival >= t_tx";
  }
}

/// link_stats at 1 Hz: a report of link 1 -> 2 covering all `sent` samples, one unintended
/// gap (seq `skipped`); nothing on link 2 -> 3.
void ExpectLinkStats(fdds::DataReader* stats, std::size_t sent, std::uint32_t skipped) {
  std::map<std::pair<int, int>, LinkStatsSample> latest;
  const bool counted = test::WaitFor(
      [&] {
        msgs::LinkStats m;
        while (dds::TakeNext(stats, m)) {
          const LinkStatsSample s = dds::FromMsg(m);
          latest[{s.src, s.dst}] = s;
        }
        const auto it = latest.find({1, 2});
        return it != latest.end() && it->second.sent == sent && it->second.in_flight == 0;
      },
      duration<double>(10.0));
  ASSERT_TRUE(counted) << "no link_stats report with every sample counted";
  const LinkStatsSample& l12 = latest.at({1, 2});
  EXPECT_EQ(l12.sent, sent);
  EXPECT_EQ(l12.delivered, l12.sent);
  EXPECT_EQ(l12.dropped, 0u);
  EXPECT_EQ(l12.in_flight, 0u);
  EXPECT_EQ(l12.unintended_gaps, 1u) << "seq " << skipped << " was skipped";
  EXPECT_GE(l12.delay_max, 0.0);
  if (const auto it = latest.find({2, 3}); it != latest.end()) {
    EXPECT_EQ(it->second.sent, 0u) << "nobody sent as vehicle 2";
  }
}

/// SIGTERM: the emulator exits 0 and leaves none of its shared-memory files (`segments`, and
/// of `shm` the port files this test's participant does not share).
void ExpectStopsCleanly(Child& emulator, const std::set<std::string>& segments,
                        const std::set<std::string>& shm) {
  ASSERT_EQ(kill(emulator.pid(), SIGTERM), 0);
  const int status = emulator.Wait(duration<double>(15.0));
  ASSERT_NE(status, -1) << "the emulator did not stop within 15 s of SIGTERM";
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 0);

  // Its own segment must be gone, and its port files unless this test's participant (still
  // alive) shares them.
  for (const auto& f : segments) {
    EXPECT_FALSE(std::filesystem::exists(f)) << f << " left behind by the emulator";
  }
  const std::set<std::string> ours = ShmFilesOf("self");
  for (const auto& f : shm) {
    if (!test::IsShmPortFile(f) || ours.count(f) != 0) continue;
    EXPECT_FALSE(std::filesystem::exists(f)) << f << " left behind by the emulator";
  }
}

TEST_F(DdsEmulator, RelaysInOrderCountsAGapAndStopsCleanly) {
  const double epoch = SimClock(0.0, 1.0).Now();
  Child emulator({Emulator(), "--domain", std::to_string(test::PrivateDomain()), "--scenario",
                  Scenario(), "--transport", "shm", "--epoch", std::to_string(epoch),
                  "--time-scale", "1"});
  ASSERT_GT(emulator.pid(), 0) << "cannot start " << Emulator();
  const SimClock clock(epoch, 1.0);

  dds::Participant p(test::TestParticipant("emulator_test"));
  fdds::DataWriter* tx = p.CreateWriter(dds::TopicKind::kPositionTx);
  fdds::DataReader* rx = p.CreatePositionRxReader(2);
  fdds::DataReader* stats = p.CreateReader(dds::TopicKind::kLinkStats);
  ASSERT_NO_FATAL_FAILURE(ExpectMatched(tx, rx));
  ASSERT_TRUE(emulator.running());

  // seq 1..40 from the leader, 20 deliberately skipped: 39 samples, one unintended gap.
  constexpr std::uint32_t kLast = 40;
  constexpr std::uint32_t kSkipped = 20;
  std::vector<std::uint32_t> sent;
  ASSERT_NO_FATAL_FAILURE(SendWithAGap(clock, tx, kLast, kSkipped, sent));
  const std::set<std::string> emulator_shm = ShmFilesOf(std::to_string(emulator.pid()));
  const std::set<std::string> emulator_segments =
      test::OwnedShmSegmentsOf(std::to_string(emulator.pid()));
  EXPECT_FALSE(emulator_segments.empty()) << "the emulator should use shared memory";

  ASSERT_NO_FATAL_FAILURE(ExpectDeliveredInOrder(rx, sent));
  ASSERT_NO_FATAL_FAILURE(ExpectLinkStats(stats, sent.size(), kSkipped));
  ExpectStopsCleanly(emulator, emulator_segments, emulator_shm);
}

TEST_F(DdsEmulator, BadScenarioExitsWithConfigError) {
  Child emulator({Emulator(), "--domain", std::to_string(test::PrivateDomain()), "--scenario",
                  std::string(AUVSIM_SOURCE_DIR) + "/tests/data/does_not_exist.yaml"});
  ASSERT_GT(emulator.pid(), 0);
  const int status = emulator.Wait(duration<double>(15.0));
  ASSERT_NE(status, -1);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
}

TEST_F(DdsEmulator, BadArgumentsExitWithConfigError) {
  Child emulator({Emulator(), "--domain", "999", "--scenario", Scenario()});
  ASSERT_GT(emulator.pid(), 0);
  const int status = emulator.Wait(duration<double>(15.0));
  ASSERT_NE(status, -1);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
}

// A --rx-group the emulator cannot hold (malformed, or a vehicle the scenario does not have)
// is bad input: exit status 2 and a message naming the option and what is wrong, before any
// participant exists.
TEST_F(DdsEmulator, BadRxGroupExitsWithConfigErrorNamingIt) {
  const std::string log = ::testing::TempDir() + "rx_group_" + std::to_string(getpid()) + ".log";
  for (const auto& [group, why] : std::vector<std::pair<std::string, std::string>>{
           {"300/2", "is not PARTICIPANT_ID/VEHICLES/PEERS"},
           {"300/99/2", "vehicle 99 is not in the scenario"},
           {"300/2-3/4,5", ""},  // valid alone: with the next one, vehicle 3 twice
       }) {
    std::string cmd = Emulator() + " --domain " + std::to_string(test::PrivateDomain()) +
                      " --scenario " + Scenario() + " --rx-group " + group;
    std::string expect = why;
    if (why.empty()) {
      cmd += " --rx-group 301/3/6";
      expect = "vehicle 3 is in an earlier group too";
    }
    Child emulator({"/bin/sh", "-c", "exec " + cmd + " 2> " + log});
    ASSERT_GT(emulator.pid(), 0);
    const int status = emulator.Wait(duration<double>(15.0));
    ASSERT_NE(status, -1) << group;
    ASSERT_TRUE(WIFEXITED(status)) << group;
    EXPECT_EQ(WEXITSTATUS(status), 2) << group;
    std::ifstream in(log);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_NE(text.find("--rx-group"), std::string::npos) << text;
    EXPECT_NE(text.find(expect), std::string::npos) << text;
  }
  std::remove(log.c_str());
}

}  // namespace
}  // namespace auvsim
