// The DDS domains a run takes (launcher/run_domain.hpp): lock files per domain id, several
// consecutive ones for a run whose participant ids outgrow one domain's port block, and the
// lease that grows with the run.
#include "launcher/run_domain.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <utility>

namespace {

namespace fs = std::filesystem;
using auvsim::cli::AcquireDomain;
using auvsim::cli::DomainSpan;
using auvsim::cli::LeaseS;
using auvsim::cli::ReleaseDomain;
using auvsim::cli::SecureStartupEstimateS;
using auvsim::cli::StartupTimeoutS;

// Lock files in a folder of this test's own, so that runs on the machine do not interfere.
class RunDomain : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("auvsim-domain-test-" + std::to_string(getpid()));
    fs::create_directories(dir_);
    const char* old = std::getenv("TMPDIR");
    old_tmpdir_ = old != nullptr ? old : "";
    setenv("TMPDIR", dir_.c_str(), 1);
  }
  void TearDown() override {
    if (old_tmpdir_.empty()) {
      unsetenv("TMPDIR");
    } else {
      setenv("TMPDIR", old_tmpdir_.c_str(), 1);
    }
    fs::remove_all(dir_);
  }
  [[nodiscard]] bool Locked(int d) const {
    return fs::exists(dir_ / ("auvsim-domain-" + std::to_string(d) + ".lock"));
  }
  fs::path dir_;
  std::string old_tmpdir_;
};

TEST(RunDomainSpan, GrowsWhenTheParticipantIdsLeaveTheBlock) {
  // Participant k uses ports base + 10 + 2k and base + 11 + 2k; a block is 250 ports.
  EXPECT_EQ(DomainSpan(0), 1);
  EXPECT_EQ(DomainSpan(1), 1);
  EXPECT_EQ(DomainSpan(120), 1);  // ids 0..119: up to base + 249
  EXPECT_EQ(DomainSpan(121), 2);
  EXPECT_EQ(DomainSpan(252), 3);  // 250 agents, the emulator and the monitor
}

// The default start-up timeout: 30 s up to 24 agents, then a share per agent, twice as much
// with DDS-Security (each agent's two handshakes).
TEST(RunDomainStartup, ThirtySecondsForSmallRunsMoreForLargeAndSecureOnes) {
  EXPECT_DOUBLE_EQ(StartupTimeoutS(6, true), 30.0);
  EXPECT_DOUBLE_EQ(StartupTimeoutS(24, false), 30.0);
  EXPECT_DOUBLE_EQ(StartupTimeoutS(100, false), 30.0 + 76.0 * auvsim::cli::kStartupPerAgentS);
  EXPECT_DOUBLE_EQ(StartupTimeoutS(100, true),
                   30.0 + 76.0 * auvsim::cli::kSecureStartupPerAgentS +
                       100.0 * 100.0 / auvsim::cli::kSecureStartupQuadratic);
  EXPECT_DOUBLE_EQ(StartupTimeoutS(24, true), 30.0);
  EXPECT_NEAR(StartupTimeoutS(48, true), 69.36, 0.01);
  EXPECT_NEAR(StartupTimeoutS(250, true), 30.0 + 226.0 + 250.0 * 250.0 / 150.0, 1e-9);
  EXPECT_NEAR(StartupTimeoutS(250, true), 672.7, 0.05);
  EXPECT_GT(StartupTimeoutS(250, true), StartupTimeoutS(250, false));
}

// The estimate follows the measured secure starts (docs/benchmarks.md) within a factor of 1.7
// and grows faster than N^2; the timeout leaves at least a third more than it.
TEST(RunDomainStartup, SecureEstimateFollowsTheMeasuredStarts) {
  const std::pair<std::size_t, double> measured[] = {
      {6, 1.4}, {24, 2.8}, {48, 8.3}, {100, 25.3}, {100, 30.0}, {250, 166.0}, {250, 200.6}};
  for (const auto& [n, s] : measured) {
    EXPECT_GT(SecureStartupEstimateS(n), s / 1.7) << n;
    EXPECT_LT(SecureStartupEstimateS(n), s * 1.7) << n;
    EXPECT_GT(StartupTimeoutS(n, true), 1.33 * s) << n;
  }
  EXPECT_GT(SecureStartupEstimateS(250) / SecureStartupEstimateS(100), 2.5 * 2.5);
}

TEST(RunDomainLease, ThreeSecondsForSmallRunsLongerForLargeOnes) {
  EXPECT_DOUBLE_EQ(LeaseS(6), 3.0);
  EXPECT_DOUBLE_EQ(LeaseS(30), 3.0);
  EXPECT_DOUBLE_EQ(LeaseS(100), 10.0);
  EXPECT_DOUBLE_EQ(LeaseS(250), 25.0);
}

TEST_F(RunDomain, ARequestedDomainIsHeldUntilReleased) {
  int fd = -1;
  ASSERT_EQ(AcquireDomain(7, fd), 7);
  EXPECT_TRUE(Locked(7));
  int other = -1;
  EXPECT_EQ(AcquireDomain(7, other), -1);  // flock is per open file: also within a process
  ReleaseDomain(fd);
  EXPECT_FALSE(Locked(7));
  ASSERT_EQ(AcquireDomain(7, other), 7);
  ReleaseDomain(other);
}

TEST_F(RunDomain, ASpanTakesConsecutiveDomainsOrNone) {
  int held = -1;
  ASSERT_EQ(AcquireDomain(12, held), 12);
  int fd = -1;
  EXPECT_EQ(AcquireDomain(10, fd, 3), -1);  // 10, 11, 12: 12 is taken
  EXPECT_FALSE(Locked(10));                 // what it had taken is given back
  EXPECT_FALSE(Locked(11));
  EXPECT_EQ(AcquireDomain(11, fd, 3), -1);  // 11, 12, 13
  ASSERT_EQ(AcquireDomain(13, fd, 3), 13);
  EXPECT_TRUE(Locked(13) && Locked(14) && Locked(15));
  int again = -1;
  EXPECT_EQ(AcquireDomain(14, again), -1);
  ReleaseDomain(fd);
  EXPECT_FALSE(Locked(13) || Locked(14) || Locked(15));
  EXPECT_EQ(AcquireDomain(231, fd, 3), -1);  // 231..233: past the last domain id, 232
  ReleaseDomain(held);
}

TEST_F(RunDomain, AnAutomaticSpanNeverOverlapsAnotherRun) {
  int a = -1;
  int b = -1;
  const int da = AcquireDomain(-1, a, 3);
  const int db = AcquireDomain(-1, b, 3);
  ASSERT_GE(da, 1);
  ASSERT_GE(db, 1);
  EXPECT_TRUE(db + 3 <= da || da + 3 <= db) << da << " " << db;
  ReleaseDomain(a);
  ReleaseDomain(b);
}

}  // namespace
