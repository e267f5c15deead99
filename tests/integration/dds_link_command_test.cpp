// Live injection: the real link_emulator on a tiny scenario (links 1 -> 2 and 2 -> 3), driven
// from the test. A link_command blacks out 1 -> 2 (loss probability 1): deliveries to 2 stop,
// those to 3 go on, and link_stats name the new profile; malformed commands (bad probability,
// unknown model, unknown link, bad selector, negative delay) are refused and the previous
// profile stays; a clear brings the scenario's profile back and deliveries resume. On a shared
// medium, `auvsim link set --noise-offset-db X` changes the running medium's noise; refused
// values (NaN, beyond +-100 dB, in the CLI or in a raw command) leave it as it was.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "auvsim_msgs.h"
#include "common/channel/link_profile.hpp"
#include "dds_test_support.hpp"
#include "idl/bridge/convert.hpp"
#include "idl/bridge/participant.hpp"
#include "runtime/sim_clock.hpp"

namespace auvsim {
namespace {

namespace fdds = eprosima::fastdds::dds;
namespace fs = std::filesystem;
using std::chrono::duration;
using test::Child;

class DdsLinkCommand : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { test::UseShmOnlyProfile(); }

  /// The scenario the emulator runs, and its time scale.
  virtual std::string Scenario() {
    return std::string(AUVSIM_SOURCE_DIR) + "/tests/data/dds_pair.yaml";
  }
  virtual double TimeScale() { return 1.0; }
  /// Where vehicle `src` is (north 0.01 m per sample): near its start, (0, 0, 0) and (0, 1, 0).
  virtual double Y(int src) { return src - 1; }

  void SetUp() override {
    epoch_ = SimClock(0.0, 1.0).Now();
    emulator_ = std::make_unique<Child>(std::vector<std::string>{
        std::string(AUVSIM_BIN_DIR) + "/link_emulator", "--domain",
        std::to_string(test::PrivateDomain()), "--scenario", Scenario(), "--transport", "shm",
        "--epoch", std::to_string(epoch_), "--time-scale", std::to_string(TimeScale())});
    ASSERT_GT(emulator_->pid(), 0);
    clock_ = std::make_unique<SimClock>(epoch_, TimeScale());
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

  /// Sends `n` samples from each of vehicles 1 and 2 (and `also`), `gap_ms` apart.
  void SendSamples(int n, int gap_ms = 10, std::vector<int> also = {}) {
    std::vector<int> sources = {1, 2};
    sources.insert(sources.end(), also.begin(), also.end());
    for (int k = 0; k < n; ++k) {
      for (int src : sources) {
        // near the vehicles' starts, 1 m/s
        PositionSample s{src, ++seq_[src], clock_->Now(), Vec3(0.01 * k, Y(src), 0.0)};
        msgs::PositionSample m = dds::ToMsg(s);
        ASSERT_TRUE(tx_->write(&m));
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(gap_ms));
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

  /// Takes deliveries from `rx` until there are `n` (or 10 s pass); how many it took.
  std::size_t TakeAtLeast(fdds::DataReader* rx, std::size_t n) {
    std::size_t got = 0;
    EXPECT_TRUE(test::WaitFor(
        [&] {
          got += Take(rx);
          return got >= n;
        },
        duration<double>(10.0)));
    return got;
  }

  /// The emulator's position_rx writers may match the test's readers a little after the
  /// readers matched them, and what they write before is not delivered (volatile): one sample
  /// per source every 50 ms until one has come through on each link, then what was still on
  /// its way. (A clean-clone CI run got 3 of the first 10 on both links.)
  void AwaitDeliveriesFlow() {
    std::size_t to2 = 0, to3 = 0;
    ASSERT_TRUE(test::WaitFor(
        [&] {
          SendSamples(1, 50);
          to2 += Take(rx2_);
          to3 += Take(rx3_);
          return to2 >= 1 && to3 >= 1;
        },
        duration<double>(10.0)))
        << "no delivery on one of the links";
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    Take(rx2_);
    Take(rx3_);
  }

  /// Before any command: both links deliver under the scenario's profile (ideal).
  void ExpectBothLinksDeliver() {
    ASSERT_NO_FATAL_FAILURE(AwaitDeliveriesFlow());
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
  }

  /// Blackout on 1 -> 2 only: every sample dropped there (counted as random loss), 2 -> 3
  /// still delivers.
  void ExpectBlackoutOfOneLink() {
    Command("1-2", "name: blackout\nloss: {model: bernoulli, probability: 1}\n");
    ASSERT_TRUE(WaitProfile(1, 2, "blackout")) << "link_stats never showed the new profile";
    EXPECT_EQ(Stat(2, 3), "ideal") << "the other link keeps its profile";
    const std::uint64_t dropped_before = latest_.at({1, 2}).dropped;
    SendSamples(20);
    EXPECT_EQ(TakeAtLeast(rx3_, 20), 20U) << "2 -> 3 still delivers";
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    EXPECT_EQ(Take(rx2_), 0U) << "nothing through the blackout";
    ASSERT_TRUE(test::WaitFor(
        [&] {
          PollStats();
          return latest_.at({1, 2}).dropped >= dropped_before + 20;
        },
        duration<double>(10.0)));
    EXPECT_EQ(latest_.at({1, 2}).dropped_by_reason.at("loss_random"), dropped_before + 20);
  }

  /// Malformed commands are refused: the blackout stays.
  void ExpectMalformedCommandsRefused() {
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
  }

  /// Clear every link: the scenario's profile again, deliveries resume.
  void ExpectClearedLinksDeliver() {
    Command("all", "");
    ASSERT_TRUE(WaitProfile(1, 2, "ideal"));
    ASSERT_TRUE(WaitProfile(2, 3, "ideal"));
    Take(rx3_);
    SendSamples(10);
    EXPECT_EQ(TakeAtLeast(rx2_, 10), 10U) << "1 -> 2 delivers again";
  }

  /// Counters stay consistent and no local sample was lost.
  void ExpectCountersConsistent() {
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
  ASSERT_NO_FATAL_FAILURE(ExpectBothLinksDeliver());
  ASSERT_NO_FATAL_FAILURE(ExpectBlackoutOfOneLink());
  ASSERT_NO_FATAL_FAILURE(ExpectMalformedCommandsRefused());
  ASSERT_NO_FATAL_FAILURE(ExpectClearedLinksDeliver());
  ExpectCountersConsistent();
}

TEST_F(DdsLinkCommand, TimedCommandRevertsAfterItsDuration) {
  Command("vehicle:3", "name: short_blackout\nloss: {model: bernoulli, probability: 1}\n", 1.0);
  ASSERT_TRUE(WaitProfile(2, 3, "short_blackout"));
  EXPECT_EQ(Stat(1, 2), "ideal") << "vehicle:3 selects only 2 -> 3";
  ASSERT_TRUE(WaitProfile(2, 3, "ideal")) << "back to the scenario's profile after 1 s";
}

/// The same emulator on a shared medium: dds_pair with the S2C TDMA preset (3 slots of
/// 0.833 s: a 2.5 s cycle), at time scale 5, the vehicles 300 m apart (at 1 m a frame stands
/// more than 100 dB out of the noise).
class DdsLinkNoise : public DdsLinkCommand {
 protected:
  std::string Scenario() override {
    std::ifstream in(std::string(AUVSIM_SOURCE_DIR) + "/tests/data/dds_pair.yaml");
    std::string yaml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string root = AUVSIM_SOURCE_DIR;
    yaml.replace(yaml.find("../../deploy/vehicles"), 21, root + "/deploy/vehicles");
    yaml.replace(yaml.find("[0, 1, 0]"), 9, "[0, 300, 0]");
    yaml.replace(yaml.find("[0, -1, 0]"), 10, "[0, -300, 0]");
    yaml.replace(yaml.find("link_profile: ideal"), 19,
                 "link_profile: " + root + "/deploy/profiles/medium_tdma_evologics.yaml");
    scenario_ =
        (fs::temp_directory_path() / ("dds_link_noise_" + std::to_string(getpid()) + ".yaml"))
            .string();
    std::ofstream(scenario_) << yaml;
    return scenario_;
  }
  double TimeScale() override { return 5.0; }
  double Y(int src) override { return src == 1 ? 0.0 : src == 2 ? 300.0 : -300.0; }
  void TearDown() override {
    DdsLinkCommand::TearDown();
    fs::remove(scenario_);
  }

  /// `auvsim link set ARGS` against this emulator, while vehicles 1-3 keep sending (the medium
  /// runs only as far as their samples): its exit status and output.
  std::pair<int, std::string> LinkSet(const std::string& args) {
    const std::string cmd = std::string(AUVSIM_BIN_DIR) + "/auvsim link set --domain " +
                            std::to_string(test::PrivateDomain()) + " --scenario " + scenario_ +
                            " --transport shm --timeout 20 " + args + " 2>&1";
    std::atomic<bool> done{false};
    std::pair<int, std::string> out;
    std::thread cli([&] {
      FILE* f = popen(cmd.c_str(), "r");
      char buf[512];
      while (f != nullptr && fgets(buf, sizeof buf, f) != nullptr) out.second += buf;
      const int status = f != nullptr ? pclose(f) : -1;
      out.first = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      done = true;
    });
    while (!done) SendSamples(1, 20, {3});
    cli.join();
    return out;
  }

  /// The newest medium_stats, after vehicles 1-3 sent `n` more samples (20 ms apart).
  MediumStatsSample MediumAfter(int n) {
    SendSamples(n, 20, {3});
    std::optional<MediumStatsSample> last;
    test::WaitFor(
        [&] {
          SendSamples(1, 20, {3});
          msgs::MediumStats m;
          while (dds::TakeNext(medium_, m)) last = dds::FromMsg(m);
          return last.has_value();
        },
        duration<double>(10.0));
    return last.value_or(MediumStatsSample{});
  }

  static std::uint64_t Arrivals(const MediumStatsSample& s, const std::string& outcome) {
    std::uint64_t n = 0;
    for (const MediumNodeRecord& node : s.medium.nodes) {
      const auto it = node.received.find(outcome);
      if (it != node.received.end()) n += it->second;
    }
    return n;
  }

  std::string scenario_;
  fdds::DataReader* medium_ = nullptr;
};

TEST_F(DdsLinkNoise, NoiseOffsetLiveAndRefusedValuesLeaveTheMediumAsItWas) {
  medium_ = p_->CreateReader(dds::TopicKind::kMediumStats);
  const MediumStatsSample quiet = MediumAfter(150);  // 15 s sim: 6 cycles
  ASSERT_TRUE(quiet.medium.present);
  EXPECT_EQ(quiet.medium.profile, "medium_tdma_evologics");
  EXPECT_GT(Arrivals(quiet, "delivered"), 12U);
  EXPECT_EQ(Arrivals(quiet, "out_of_range"), 0U);
  EXPECT_GT(Take(rx2_) + Take(rx3_), 2U);

  // 100 dB more noise: every frame is lost, as too weak over the noise.
  const auto [rc, text] = LinkSet("--noise-offset-db 100");
  ASSERT_EQ(rc, 0) << text;
  EXPECT_NE(text.find("medium_tdma_evologics_noise100dB"), std::string::npos) << text;
  ASSERT_TRUE(WaitProfile(1, 2, "medium_tdma_evologics_noise100dB"));
  const MediumStatsSample noisy0 = MediumAfter(10);
  Take(rx2_);
  Take(rx3_);
  const MediumStatsSample noisy = MediumAfter(100);
  EXPECT_EQ(noisy.medium.profile, "medium_tdma_evologics_noise100dB");
  EXPECT_GT(Arrivals(noisy, "out_of_range"), Arrivals(noisy0, "out_of_range") + 10);
  EXPECT_EQ(Arrivals(noisy, "delivered"), Arrivals(noisy0, "delivered"));
  EXPECT_EQ(Take(rx2_) + Take(rx3_), 0U) << "nothing gets through the noise";

  // Refused by the CLI (nothing sent) and by the emulator (a raw command): no change.
  for (const char* bad : {"nan", "150", "-1e9", "inf", "loud"}) {
    const auto [brc, btext] = LinkSet(std::string("--noise-offset-db ") + bad);
    EXPECT_EQ(brc, 2) << bad << ": " << btext;
    EXPECT_NE(btext.find("--noise-offset-db"), std::string::npos) << btext;
    EXPECT_NE(btext.find("within [-100, 100]"), std::string::npos) << btext;
  }
  const auto [prc, ptext] = LinkSet("--noise-offset-db 10 --loss 0.5");
  EXPECT_EQ(prc, 2) << ptext;
  std::string raw = channel::LinkProfileToYaml(channel::LoadLinkProfile(
      std::string(AUVSIM_SOURCE_DIR) + "/deploy/profiles/medium_tdma_evologics.yaml"));
  raw.replace(raw.find("noise_offset_db: 0"), 18, "noise_offset_db: 1000");
  Command("all", raw);
  Command("2-3", "name: marker\n");  // once applied, the one before was seen
  ASSERT_TRUE(WaitProfile(2, 3, "marker"));
  EXPECT_EQ(Stat(1, 2), "medium_tdma_evologics_noise100dB");
  const MediumStatsSample still = MediumAfter(50);
  EXPECT_EQ(still.medium.profile, "medium_tdma_evologics_noise100dB");
  EXPECT_EQ(Arrivals(still, "delivered"), Arrivals(noisy0, "delivered"));

  // Back to the profile's own noise: frames get through again.
  const auto [zrc, ztext] = LinkSet("--noise-offset-db 0");
  ASSERT_EQ(zrc, 0) << ztext;
  const MediumStatsSample back = MediumAfter(100);
  EXPECT_EQ(back.medium.profile, "medium_tdma_evologics_noise0dB");
  EXPECT_GT(Arrivals(back, "delivered"), Arrivals(still, "delivered") + 10);
  EXPECT_GT(Take(rx2_), 0U);
}

}  // namespace
}  // namespace auvsim
