// The real formation_monitor process: it records truth and link_stats published by the test,
// stops itself at --duration with a complete recording and a run directory, and a SIGKILL
// loses at most the last second of the recording.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "auvsim_msgs.h"
#include "dds_test_support.hpp"
#include "idl/bridge/convert.hpp"
#include "idl/bridge/participant.hpp"
#include "recording/recording.hpp"
#include "runtime/sim_clock.hpp"

namespace auvsim {
namespace {

namespace fdds = eprosima::fastdds::dds;
using std::chrono::duration;
using test::Child;

class DdsMonitor : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { test::UseShmOnlyProfile(); }
  void SetUp() override {
    out_ = std::filesystem::temp_directory_path() /
           ("auvsim_dds_monitor_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(out_);
  }
  void TearDown() override {
    if (!HasFailure()) std::filesystem::remove_all(out_);
  }

  std::vector<std::string> Args(double epoch, const std::string& duration_s) const {
    return {std::string(AUVSIM_BIN_DIR) + "/formation_monitor",
            "--domain",
            std::to_string(test::PrivateDomain()),
            "--scenario",
            std::string(AUVSIM_SOURCE_DIR) + "/tests/data/dds_pair.yaml",
            "--transport",
            "shm",
            "--epoch",
            std::to_string(epoch),
            "--out",
            out_.string(),
            "--duration",
            duration_s};
  }

  /// Publishes truth for vehicles 1..3 at 10 Hz sim (t = k / 10) in formation, and link_stats
  /// each second, until sim time t_stop or until `monitor` exits.
  static double Publish(const SimClock& clock, double t_stop, Child& monitor) {
    dds::Participant p(test::TestParticipant("monitor_test"));
    fdds::DataWriter* truth = p.CreateWriter(dds::TopicKind::kTruth);
    fdds::DataWriter* stats = p.CreateWriter(dds::TopicKind::kLinkStats);
    EXPECT_TRUE(test::WaitFor(
        [&] {
          fdds::PublicationMatchedStatus st;
          stats->get_publication_matched_status(st);
          return st.current_count >= 1;
        },
        duration<double>(20.0)));
    double t_last = -1.0;
    for (int k = static_cast<int>(std::ceil(clock.Now() * 10.0)); monitor.running(); ++k) {
      const double t = 0.1 * k;
      if (t > t_stop) break;
      clock.SleepUntil(t);
      // Leader 1 on its path; 2 = 1 + (8, 8, 0) + 0.3 m error; 3 = 2 + (0, -16, 0).
      const Vec3 p1(t, 0.5 * t, 5.0);
      const Vec3 p2 = p1 + Vec3(8.0, 8.3, 0.0);
      const Vec3 p3 = p2 + Vec3(0.0, -16.0, 0.0);
      int id = 1;
      for (const Vec3& pos : {p1, p2, p3}) {
        VehicleTruth v;
        v.id = id;
        v.t = t;
        v.eta.head<3>() = pos;
        v.p_desired = id == 1 ? Vec3(p1 + Vec3(0.1, 0.0, 0.0)) : pos;
        v.ticks = static_cast<std::uint64_t>(k) * 10;
        v.leader_id = id - 1;
        msgs::VehicleTruth m = dds::ToMsg(v);
        truth->write(&m);
        ++id;
      }
      if (k % 10 == 0) {
        LinkStatsSample s;
        s.src = 1;
        s.dst = 2;
        s.sent = static_cast<std::uint64_t>(k);
        s.delivered = s.sent;
        s.t = t;
        msgs::LinkStats m = dds::ToMsg(s);
        stats->write(&m);
      }
      t_last = t;
    }
    return t_last;
  }

  std::filesystem::path out_;
};

TEST_F(DdsMonitor, RecordsUntilItsDurationAndWritesTheRunDirectory) {
  const double epoch = SimClock(0.0, 1.0).Now() + 1.0;  // t = 0 in one second
  const SimClock clock(epoch, 1.0);
  Child monitor(Args(epoch, "3"));
  ASSERT_GT(monitor.pid(), 0);
  Publish(clock, 10.0, monitor);  // until the monitor stops itself at t = 3
  const int status = monitor.Wait(duration<double>(20.0));
  ASSERT_NE(status, -1) << "the monitor did not stop at its duration";
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);

  const Recording rec = ReadRecording((out_ / "recording.sqlite").string());
  EXPECT_TRUE(rec.complete());
  EXPECT_EQ(rec.meta.at("end_reason"), "duration");
  EXPECT_EQ(rec.meta.at("scenario"), "dds_pair");
  // 3 vehicles at 10 Hz for about 3 s; best effort on local shared memory loses nothing,
  // but discovery may take part of the first second.
  EXPECT_GE(rec.truth.size(), 3u * 15u);
  EXPECT_FALSE(rec.link_stats.empty());
  for (const auto& v : rec.truth) {
    EXPECT_NEAR(v.eta(0) - v.t, v.id == 1 ? 0.0 : 8.0, 1e-9) << "vehicle " << v.id;
  }
  ASSERT_TRUE(std::filesystem::exists(out_ / "trajectory.csv"));
  ASSERT_TRUE(std::filesystem::exists(out_ / "summary.json"));
  std::ifstream csv(out_ / "trajectory.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("t,1.x,1.y,1.z,1.phi", 0), 0u) << header;
}

TEST_F(DdsMonitor, SigkillLosesAtMostTheLastSecond) {
  const double epoch = SimClock(0.0, 1.0).Now();
  const SimClock clock(epoch, 1.0);
  Child monitor(Args(epoch, "0"));
  ASSERT_GT(monitor.pid(), 0);
  const double t_last = Publish(clock, clock.Now() + 3.0, monitor);
  ASSERT_TRUE(monitor.running());
  const std::set<std::string> monitor_segments =
      test::OwnedShmSegmentsOf(std::to_string(monitor.pid()));
  EXPECT_FALSE(monitor_segments.empty());
  kill(monitor.pid(), SIGKILL);
  monitor.Wait(duration<double>(10.0));
  // A killed participant leaves its shared-memory files behind: remove its own segment and
  // the port files of this test's private domain (no participant of it is left), rather
  // than `fastdds shm clean`, which would touch other runs' files too.
  for (const auto& f : monitor_segments) std::filesystem::remove(f);
  test::RemoveDomainShmPortFiles(test::PrivateDomain());

  const Recording rec = ReadRecording((out_ / "recording.sqlite").string());
  EXPECT_FALSE(rec.complete()) << "a killed monitor cannot have closed the recording";
  ASSERT_FALSE(rec.truth.empty());
  // Commits every 0.5 s real: what was published more than 1 s before the kill is there.
  EXPECT_GE(rec.truth.back().t, t_last - 1.0);
}

}  // namespace
}  // namespace auvsim
