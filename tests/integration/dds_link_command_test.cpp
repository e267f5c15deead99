// Live injection: the real link_emulator on a tiny scenario (links 1 -> 2 and 2 -> 3), driven
// from the test. A link_command blacks out 1 -> 2 (loss probability 1): deliveries to 2 stop,
// those to 3 go on, and link_stats name the new profile; malformed commands (bad probability,
// unknown model, unknown link, bad selector, negative delay) are refused and the previous
// profile stays; a clear brings the scenario's profile back and deliveries resume.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <map>
#include <string>
#include <thread>
#include <vector>

#include "auvsim_msgs.h"
#include "dds_test_support.hpp"
#include "idl/bridge/convert.hpp"
#include "idl/bridge/participant.hpp"
#include "idl/bridge/sim_clock.hpp"

namespace auvsim {
namespace {

namespace fdds = eprosima::fastdds::dds;
using std::chrono::duration;
using test::Child;

class DdsLinkCommand : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { test::UseShmOnlyProfile(); }

  void SetUp() override {
    epoch_ = SimClock(0.0, 1.0).Now();
    emulator_ = std::make_unique<Child>(std::vector<std::string>{
        std::string(AUVSIM_BIN_DIR) + "/link_emulator", "--domain",
        std::to_string(test::PrivateDomain()), "--scenario",
        std::string(AUVSIM_SOURCE_DIR) + "/tests/data/dds_pair.yaml", "--transport", "shm",
        "--epoch", std::to_string(epoch_), "--time-scale", "1"});
    ASSERT_GT(emulator_->pid(), 0);
    clock_ = std::make_unique<SimClock>(epoch_, 1.0);
    p_ = std::make_unique<dds::Participant>(test::TestParticipant("link_command_test"));
    tx_ = p_->CreateWriter(dds::TopicKind::kPositionTx);
    rx2_ = p_->CreatePositionRxReader(2);
    rx3_ = p_->CreatePositionRxReader(3);
    stats_ = p_->CreateReader(dds::TopicKind::kLinkStats);
    cmd_ = p_->CreateWriter(dds::TopicKind::kLinkCommand);
    ASSERT_TRUE(test::WaitFor(
        [&] {
          fdds::PublicationMatchedStatus a, b;
          tx_->get_publication_matched_status(a);
          cmd_->get_publication_matched_status(b);
          fdds::SubscriptionMatchedStatus c, d;
          rx2_->get_subscription_matched_status(c);
          rx3_->get_subscription_matched_status(d);
          return a.current_count >= 1 && b.current_count >= 1 && c.current_count >= 1 &&
                 d.current_count >= 1;
        },
        duration<double>(20.0)))
        << "the emulator never matched";
  }

  void TearDown() override {
    if (!emulator_ || !emulator_->running()) return;
    ASSERT_EQ(kill(emulator_->pid(), SIGTERM), 0);
    const int status = emulator_->Wait(duration<double>(15.0));
    ASSERT_NE(status, -1) << "the emulator did not stop within 15 s of SIGTERM";
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 0);
  }

  /// Sends `n` samples from each of vehicles 1 and 2, 10 ms apart.
  void SendSamples(int n) {
    for (int k = 0; k < n; ++k) {
      for (int src : {1, 2}) {
        // near the vehicles' starts (0, 0, 0) and (0, 1, 0), 1 m/s
        PositionSample s{src, ++seq_[src], clock_->Now(), Vec3(0.01 * k, src - 1, 0.0)};
        msgs::PositionSample m = dds::ToMsg(s);
        ASSERT_TRUE(tx_->write(&m));
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }

  /// Deliveries taken since the last call, to `dst`.
  std::size_t Take(fdds::DataReader* rx) {
    std::size_t n = 0;
    msgs::PositionDelivery m;
    while (dds::TakeNext(rx, m)) ++n;
    return n;
  }

  void PollStats() {
    msgs::LinkStats m;
    while (dds::TakeNext(stats_, m)) {
      const LinkStatsSample s = dds::FromMsg(m);
      latest_[{s.src, s.dst}] = s;
    }
  }

  /// Waits until link_stats of src -> dst name `profile`.
  bool WaitProfile(int src, int dst, const std::string& profile) {
    return test::WaitFor(
        [&] {
          PollStats();
          const auto it = latest_.find({src, dst});
          return it != latest_.end() && it->second.profile == profile;
        },
        duration<double>(10.0));
  }

  void Command(const std::string& selector, const std::string& profile, double duration_s = 0.0) {
    LinkCommand c;
    c.cmd_seq = ++cmd_seq_;
    c.selector = selector;
    c.profile_yaml = profile;
    c.start_t = -1.0;
    c.duration_s = duration_s;
    c.issuer = "dds_link_command_test";
    msgs::LinkCommand m = dds::ToMsg(c);
    ASSERT_TRUE(cmd_->write(&m));
  }

  std::string Stat(int src, int dst) {
    PollStats();
    const auto it = latest_.find({src, dst});
    return it == latest_.end() ? "none" : it->second.profile;
  }

  double epoch_ = 0.0;
  std::unique_ptr<Child> emulator_;
  std::unique_ptr<SimClock> clock_;
  std::unique_ptr<dds::Participant> p_;
  fdds::DataWriter* tx_ = nullptr;
  fdds::DataWriter* cmd_ = nullptr;
  fdds::DataReader* rx2_ = nullptr;
  fdds::DataReader* rx3_ = nullptr;
  fdds::DataReader* stats_ = nullptr;
  std::map<int, std::uint32_t> seq_;
  std::uint64_t cmd_seq_ = 0;
  std::map<std::pair<int, int>, LinkStatsSample> latest_;
};

TEST_F(DdsLinkCommand, BlackoutOneLinkRefuseMalformedThenClear) {
  // Before: both links deliver under the scenario's profile (ideal).
  SendSamples(10);
  std::size_t to2 = 0, to3 = 0;
  EXPECT_TRUE(test::WaitFor(
      [&] {
        to2 += Take(rx2_);
        to3 += Take(rx3_);
        return to2 >= 10 && to3 >= 10;
      },
      duration<double>(10.0)));
  EXPECT_EQ(to2, 10U);
  EXPECT_EQ(to3, 10U);
  ASSERT_TRUE(WaitProfile(1, 2, "ideal")) << Stat(1, 2);

  // Blackout on 1 -> 2 only.
  Command("1-2", "name: blackout\nloss: {model: bernoulli, probability: 1}\n");
  ASSERT_TRUE(WaitProfile(1, 2, "blackout")) << "link_stats never showed the new profile";
  EXPECT_EQ(Stat(2, 3), "ideal") << "the other link keeps its profile";
  const std::uint64_t dropped_before = latest_.at({1, 2}).dropped;
  SendSamples(20);
  to3 = 0;
  EXPECT_TRUE(test::WaitFor(
      [&] {
        to3 += Take(rx3_);
        return to3 >= 20;
      },
      duration<double>(10.0)));
  EXPECT_EQ(to3, 20U) << "2 -> 3 still delivers";
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_EQ(Take(rx2_), 0U) << "nothing through the blackout";
  ASSERT_TRUE(test::WaitFor(
      [&] {
        PollStats();
        return latest_.at({1, 2}).dropped >= dropped_before + 20;
      },
      duration<double>(10.0)));
  EXPECT_EQ(latest_.at({1, 2}).dropped_by_reason.at("loss_random"), dropped_before + 20);

  // Malformed commands are refused: the blackout stays.
  Command("1-2", "loss: {model: bernoulli, probability: 1.5}");  // probability above 1
  Command("1-2", "loss: {model: magic}");                        // unknown model
  Command("1-2", "latency_ms: -5");                              // negative delay
  Command("3-4", "name: fine\n");                                // unknown link
  Command("every", "name: fine\n");                              // bad selector
  Command("1-2", "no_such_profile");                             // unknown profile name
  Command("2-3", "name: marker\nlatency_ms: 1\n");  // valid: once applied, the above were seen
  ASSERT_TRUE(WaitProfile(2, 3, "marker"));
  EXPECT_EQ(Stat(1, 2), "blackout") << "a refused command must not change the profile";
  SendSamples(5);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(Take(rx2_), 0U) << "still blacked out";

  // Clear every link: the scenario's profile again, deliveries resume.
  Command("all", "");
  ASSERT_TRUE(WaitProfile(1, 2, "ideal"));
  ASSERT_TRUE(WaitProfile(2, 3, "ideal"));
  Take(rx3_);
  SendSamples(10);
  to2 = 0;
  EXPECT_TRUE(test::WaitFor(
      [&] {
        to2 += Take(rx2_);
        return to2 >= 10;
      },
      duration<double>(10.0)));
  EXPECT_EQ(to2, 10U) << "1 -> 2 delivers again";

  // Counters stay consistent and no local sample was lost.
  ASSERT_TRUE(test::WaitFor(
      [&] {
        PollStats();
        const auto& l = latest_.at({1, 2});
        return l.sent == seq_[1] && l.in_flight == 0;
      },
      duration<double>(10.0)));
  for (const auto& [key, l] : latest_) {
    EXPECT_EQ(l.sent, l.delivered + l.dropped + l.in_flight) << key.first << "-" << key.second;
    EXPECT_EQ(l.unintended_gaps, 0U);
  }
}

TEST_F(DdsLinkCommand, TimedCommandRevertsAfterItsDuration) {
  Command("vehicle:3", "name: short_blackout\nloss: {model: bernoulli, probability: 1}\n", 1.0);
  ASSERT_TRUE(WaitProfile(2, 3, "short_blackout"));
  EXPECT_EQ(Stat(1, 2), "ideal") << "vehicle:3 selects only 2 -> 3";
  ASSERT_TRUE(WaitProfile(2, 3, "ideal")) << "back to the scenario's profile after 1 s";
}

}  // namespace
}  // namespace auvsim
