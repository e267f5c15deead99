// `auvsim soak`: a short soak (150 s of sim time at x5, with a nominal and a blackout phase),
// distributed, judged against thresholds; the report of a soak killed mid-run; and the shipped
// default soak in the in-process engine against both shipped threshold files.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "tests/integration/run_test_support.hpp"

namespace fs = std::filesystem;

namespace {

using auvsim::test::Slurp;

std::string Dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("auvsim_soak_test_" + std::to_string(getpid()) + "_" + name);
  fs::remove_all(d);
  return d.string();
}

TEST(SoakRunTest, ShortSoakJudgesPhases) {
  const std::string dir = Dir("short");
  const int rc = auvsim::test::WaitExit(auvsim::test::StartAuvsim(
      {"soak", AUVSIM_SOURCE_DIR "/tests/data/prism_forward_20hz.yaml", "--duration", "150",
       "--time-scale", "5", "--schedule", AUVSIM_SOURCE_DIR "/deploy/schedules/short.yaml",
       "--thresholds", AUVSIM_SOURCE_DIR "/tests/data/soak_thresholds.yaml", "--out", dir,
       auvsim::test::kTimeScaledInsecure},
      dir + ".out"));
  const std::string out = Slurp(dir + ".out");
  ASSERT_TRUE(fs::exists(dir + "/soak.json")) << out;
  const auto soak = nlohmann::json::parse(Slurp(dir + "/soak.json"));
  EXPECT_EQ(rc, soak["pass"].get<bool>() ? 0 : 1) << out;
  EXPECT_TRUE(soak["pass"].get<bool>()) << soak.dump(2);
  EXPECT_EQ(soak["unintended_losses"].get<long>(), 0);
  EXPECT_EQ(soak["processes_died"].get<long>(), 0);
  // The phases of the schedule, in order, and the blackout is the worst of them.
  double baseline_max = 0.0, blackout_max = 0.0;
  bool blackout_recovered = false;
  for (const auto& p : soak["phases"]) {
    if (p["profile"] == "baseline")
      baseline_max = std::max(baseline_max, p["worst_pair_max_m"].get<double>());
    if (p["profile"] == "blackout") {
      blackout_max = p["worst_pair_max_m"].get<double>();
      blackout_recovered = !p["recovery_s"].is_null();
    }
  }
  EXPECT_GT(blackout_max, 2.0 * baseline_max) << soak.dump(2);
  EXPECT_TRUE(blackout_recovered) << soak.dump(2);
  EXPECT_TRUE(fs::exists(dir + "/soak_report.md"));
  EXPECT_TRUE(fs::exists(dir + "/report.html"));
  fs::remove_all(dir);
}

// A soak killed with SIGKILL mid-run: `auvsim report` still builds a report from what was
// recorded, marked incomplete.
TEST(SoakRunTest, KilledSoakStillReports) {
  const std::string dir = Dir("killed");
  const pid_t pid = auvsim::test::StartAuvsim(
      {"soak", AUVSIM_SOURCE_DIR "/tests/data/prism_forward_20hz.yaml", "--duration", "300",
       "--time-scale", "5", "--schedule", AUVSIM_SOURCE_DIR "/deploy/schedules/short.yaml", "--out",
       dir, auvsim::test::kTimeScaledInsecure},
      dir + ".out");
  for (int i = 0; i < 600 && !fs::exists(dir + "/epoch"); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::this_thread::sleep_for(std::chrono::seconds(8));
  // Kill the whole soak: the launcher, and with it (PR_SET_PDEATHSIG) its children; the
  // monitor is killed too, so nothing gets to write a summary.
  kill(pid, SIGKILL);
  auvsim::test::WaitExit(pid);
  std::this_thread::sleep_for(std::chrono::seconds(2));
  system(("pkill -9 -f " + dir + " > /dev/null 2>&1").c_str());
  ASSERT_TRUE(fs::exists(dir + "/recording.sqlite"));
  const int rc =
      auvsim::test::WaitExit(auvsim::test::StartAuvsim({"report", dir}, dir + ".report"));
  EXPECT_EQ(rc, 0) << Slurp(dir + ".report");
  const std::string html = Slurp(dir + "/report.html");
  EXPECT_NE(html.find("INCOMPLETE"), std::string::npos);
  fs::remove_all(dir);
}

// The shipped default soak (deploy/schedules/mixed.yaml, one cycle) in the in-process engine:
// its budgets (deploy/thresholds/default.yaml) pass, and the 2 m tolerance of
// deploy/thresholds/paper_tolerance.yaml fails, under nominal, harsh and burst_loss, with the
// blackout judged by its recovery only.
TEST(SoakRunTest, InProcessDefaultSoakPassesBudgetsAndFailsThePaperTolerance) {
  const auto soak_with = [](const std::string& thresholds, const std::string& name) {
    const std::string dir = Dir(name);
    const int rc = auvsim::test::WaitExit(auvsim::test::StartAuvsim(
        {"soak", AUVSIM_SOURCE_DIR "/deploy/scenarios/prism_forward.yaml", "--in-process",
         "--duration", "1080", "--schedule", AUVSIM_SOURCE_DIR "/deploy/schedules/mixed.yaml",
         "--thresholds", AUVSIM_SOURCE_DIR "/deploy/thresholds/" + thresholds, "--out", dir},
        dir + ".out"));
    nlohmann::json soak = nlohmann::json::parse(Slurp(dir + "/soak.json"), nullptr, false);
    soak["exit"] = rc;
    soak["output"] = Slurp(dir + ".out");
    fs::remove_all(dir);
    return soak;
  };
  const nlohmann::json budgets = soak_with("default.yaml", "inproc_default");
  ASSERT_TRUE(budgets.is_object());
  EXPECT_EQ(budgets["exit"], 0) << budgets["output"];
  EXPECT_TRUE(budgets["pass"].get<bool>()) << budgets.dump(2);
  EXPECT_EQ(budgets["mode"], "in_process");
  std::set<std::string> profiles;
  for (const auto& p : budgets["phases"]) {
    profiles.insert(p["profile"].get<std::string>());
    if (p["degraded"].get<bool>()) {
      EXPECT_FALSE(p["recovery_s"].is_null()) << p.dump();  // each followed by the ideal link
    }
  }
  EXPECT_EQ(profiles,
            (std::set<std::string>{"baseline", "nominal", "harsh", "burst_loss", "blackout"}));

  const nlohmann::json tolerance = soak_with("paper_tolerance.yaml", "inproc_tolerance");
  ASSERT_TRUE(tolerance.is_object());
  EXPECT_EQ(tolerance["exit"], 1) << tolerance["output"];
  std::string failures;
  for (const auto& f : tolerance["failures"]) failures += f.get<std::string>() + "\n";
  for (const char* p : {"nominal [", "harsh [", "burst_loss ["}) {
    EXPECT_NE(failures.find(p), std::string::npos) << p << " in\n" << failures;
  }
  EXPECT_EQ(failures.find("blackout ["), std::string::npos) << failures;
  EXPECT_EQ(failures.find("baseline ["), std::string::npos) << failures;
}

}  // namespace
