#include "common/experiments/soak.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "common/channel/channel_link.hpp"
#include "common/config/config.hpp"
#include "common/engine/engine.hpp"

namespace auvsim {
namespace {

TEST(SoakTest, ExpandScheduleCoversTheRunAndMergesBaseline) {
  SoakSchedule s;
  s.start_s = 60;
  s.cycle = {{"harsh", 30}, {"ideal", 60}, {"blackout_30s", 30}};
  const auto ph = ExpandSchedule(s, 400, "ideal");
  ASSERT_FALSE(ph.empty());
  EXPECT_EQ(ph.front().start_s, 0.0);
  EXPECT_EQ(ph.back().end_s, 400.0);
  for (std::size_t i = 1; i < ph.size(); ++i) EXPECT_EQ(ph[i].start_s, ph[i - 1].end_s);
  EXPECT_EQ(ph[0].profile, "baseline");
  EXPECT_EQ(ph[1].profile, "harsh");
  EXPECT_TRUE(ph[1].degraded);
  EXPECT_EQ(ph[2].profile, "baseline");  // "ideal" is the scenario's own profile
  EXPECT_FALSE(ph[2].degraded);
}

// A real in-process run of prism_forward with a blackout on every link from 60 to 90 s.
const RunRecord& BlackoutRun(Scenario* scenario = nullptr) {
  static Scenario sc;
  static const RunRecord rec = [] {
    sc = LoadScenario(AUVSIM_SOURCE_DIR "/deploy/scenarios/prism_forward.yaml");
    sc.communication.mode = CommunicationSpec::Mode::kSampled;
    sc.communication.rate_hz = 10;
    sc.duration_s = 160;
    channel::LinkProfile black = channel::IdealProfile();
    black.name = "blackout";
    black.loss.model = channel::RandomLossModel::kBernoulli;
    black.loss.probability = 1.0;
    LinkScheduleEntry e;
    e.at_s = 60;
    e.duration_s = 30;
    e.links = "all";
    e.profile_ref = "blackout";
    e.profile_yaml = channel::LinkProfileToYaml(black);
    sc.link_schedule.push_back(e);
    return Engine(sc).Run();
  }();
  if (scenario != nullptr) *scenario = sc;
  return rec;
}

// The blackout phase is worse than the baseline, and the formation recovers after it.
TEST(SoakTest, BlackoutPhaseIsWorseAndRecovers) {
  Scenario sc;
  const RunRecord& rec = BlackoutRun(&sc);
  ASSERT_FALSE(rec.diverged);
  const std::vector<SoakPhase> phases = {{0, 60, "baseline", false, ""},
                                         {60, 90, "blackout", true, ""},
                                         {90, 160, "baseline", false, ""}};
  const auto r = EvaluatePhases(sc, rec, phases);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_GT(r[1].worst_pair_max_m, 2.0 * r[0].worst_pair_max_m);
  EXPECT_TRUE(r[1].recovered);
  ASSERT_TRUE(r[1].recovery_s.has_value());
  EXPECT_LT(*r[1].recovery_s, 60.0);
}

// The engine's own link_profile events give back the schedule: one degraded phase for the
// five links that switch together, baseline before and after.
TEST(SoakTest, PhasesFromTheRunsEvents) {
  const RunRecord& rec = BlackoutRun();
  std::size_t switches = 0;
  for (const RunEvent& e : rec.events) {
    if (e.kind != "link_profile") continue;
    ++switches;
    EXPECT_FALSE(e.link.empty());
    EXPECT_TRUE((e.from == "ideal" && e.to == "blackout") ||
                (e.from == "blackout" && e.to == "ideal"))
        << e.from << " -> " << e.to;
    EXPECT_NE(e.issuer.find("link_schedule[0]"), std::string::npos) << e.issuer;  // or "end of"
  }
  EXPECT_EQ(switches, 10u);  // 5 links, there and back
  const auto ph = PhasesFromEvents(rec.events, rec.t.back());
  ASSERT_EQ(ph.size(), 3u);
  EXPECT_EQ(ph[0].profile, "baseline");
  EXPECT_NEAR(ph[1].start_s, 60.0, 1e-9);
  EXPECT_NEAR(ph[1].end_s, 90.0, 1e-9);
  EXPECT_EQ(ph[1].profile, "blackout");
  EXPECT_TRUE(ph[1].degraded);
  EXPECT_EQ(ph[1].links, "1-2, 2-3, 3-4, 4-5, 5-6");
  EXPECT_FALSE(ph[2].degraded);
  EXPECT_NEAR(ph[2].end_s, rec.t.back(), 1e-9);
}

// The judgement, without processes: the blackout run passes generous thresholds, and each
// threshold, when missed, fails the soak with its own line.
TEST(SoakTest, JudgementPassesAndEachThresholdFails) {
  Scenario sc;
  const RunRecord& rec = BlackoutRun(&sc);
  const std::vector<SoakPhase> phases = PhasesFromEvents(rec.events, sc.duration_s);
  SoakThresholds generous;
  generous.phase_rms_m = {{"default", 100.0}};
  generous.phase_max_m = {{"default", 100.0}};
  const SoakVerdict ok = JudgeSoak(sc, rec, phases, generous, {});
  EXPECT_TRUE(ok.pass()) << ok.failures.front();
  ASSERT_EQ(ok.phases.size(), 3u);
  EXPECT_EQ(ok.deadline_miss_rate, 0.0);

  const auto fails_with = [&](const SoakThresholds& thr, const SoakRunFacts& facts,
                              const std::string& fragment) {
    const SoakVerdict v = JudgeSoak(sc, rec, phases, thr, facts);
    EXPECT_FALSE(v.pass()) << fragment;
    ASSERT_EQ(v.failures.size(), 1u) << fragment;
    EXPECT_NE(v.failures[0].find(fragment), std::string::npos) << v.failures[0];
  };
  SoakThresholds t = generous;
  t.phase_rms_m = {{"default", 100.0}, {"blackout", 0.01}};
  fails_with(t, {}, "blackout [60, 90) s: worst pair RMS");
  t = generous;
  t.phase_max_m = {{"default", 0.01}, {"blackout", 100.0}};
  EXPECT_EQ(JudgeSoak(sc, rec, phases, t, {}).failures.size(), 2u);  // both baseline phases
  t = generous;
  t.recovery_time_s = 0.5;  // the formation needs longer than that after the blackout
  fails_with(t, {}, "blackout [60, 90) s: recovery");
  SoakRunFacts f;
  f.unintended_losses = 3;
  fails_with(generous, f, "unintended losses: 3");
  f = {};
  f.dead_processes = {"auv_agent[2] killed by signal 9"};
  fails_with(generous, f, "process auv_agent[2] killed by signal 9");
  f.run_failed = true;  // a dead process explains the failed run: one line
  fails_with(generous, f, "process auv_agent[2]");
  f = {};
  f.worst_memory_growth_kb_per_hour = 20000.0;
  f.worst_memory_growth_process = "link_emulator";
  fails_with(generous, f, "memory growth of link_emulator: 20000 kB/h > 16384");
  f = {};
  f.ticks = 990;
  f.overruns = 10;
  fails_with(generous, f, "deadline-miss rate 0.0100 > 0.0010");
  f = {};
  f.run_failed = true;
  fails_with(generous, f, "the run itself failed");
}

RunEvent Switch(double t, const std::string& link, const std::string& from, const std::string& to) {
  RunEvent e;
  e.t = t;
  e.kind = "link_profile";
  e.link = link;
  e.from = from;
  e.to = to;
  return e;
}

// Overlapping degradations of two links are one phase; a link still degraded at the end
// keeps its phase open to t_end; other kinds of events do not make phases.
TEST(SoakTest, PhasesFromOverlappingAndOpenSwitches) {
  RunEvent note;
  note.t = 5;
  note.kind = "link_command";
  note.link = "all";
  note.to = "harsh";
  const std::vector<RunEvent> events = {
      note,
      Switch(30, "2-3", "nominal", "blackout"),  // listed out of time order
      Switch(20, "1-2", "nominal", "harsh"),
      Switch(40, "1-2", "harsh", "nominal"),
      Switch(50, "2-3", "blackout", "nominal"),
      Switch(70, "1-2", "nominal", "harsh")};
  const auto ph = PhasesFromEvents(events, 100);
  ASSERT_EQ(ph.size(), 4u);
  EXPECT_EQ(ph[0].profile, "baseline");
  EXPECT_EQ(ph[0].end_s, 20.0);
  EXPECT_EQ(ph[1].start_s, 20.0);
  EXPECT_EQ(ph[1].end_s, 50.0);
  EXPECT_EQ(ph[1].profile, "harsh, blackout");
  EXPECT_EQ(ph[1].links, "1-2, 2-3");
  EXPECT_FALSE(ph[2].degraded);
  EXPECT_EQ(ph[3].start_s, 70.0);
  EXPECT_EQ(ph[3].end_s, 100.0);
  EXPECT_TRUE(ph[3].degraded);
  EXPECT_TRUE(PhasesFromEvents({note}, 10).size() == 1 &&
              !PhasesFromEvents({note}, 10)[0].degraded);
}

std::string WriteSoakFile(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("auvsim_soak_test_" + std::to_string(::getpid()) + "_" + name);
  std::ofstream(path) << text;
  return path.string();
}

std::string ErrorOf(const std::function<void()>& load) {
  try {
    load();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(SoakFilesTest, ShippedScheduleAndThresholdsLoad) {
  const SoakSchedule s = LoadSoakSchedule(AUVSIM_SOURCE_DIR "/deploy/schedules/mixed.yaml");
  EXPECT_EQ(s.start_s, 60.0);
  ASSERT_EQ(s.cycle.size(), 8u);
  EXPECT_EQ(s.cycle[2].profile, "harsh");
  EXPECT_EQ(s.cycle[6].duration_s, 30.0);
  const SoakThresholds t = LoadSoakThresholds(AUVSIM_SOURCE_DIR "/deploy/thresholds/default.yaml");
  EXPECT_EQ(t.Rms("harsh"), 55.0);
  EXPECT_EQ(t.Max("unknown_profile"), 1.5);
  EXPECT_EQ(t.deadline_miss_rate, 0.001);
  EXPECT_EQ(t.processes_died, 0);
}

TEST(SoakFilesTest, EveryScheduleProblemAtOnceWithLineAndKey) {
  const std::string f = WriteSoakFile("schedule.yaml",
                                      "start_s: -1\n"
                                      "cycle:\n"
                                      "  - {profile: harsh, duration_s: 0}\n"
                                      "  - {profile: ideal, duration: 10}\n"
                                      "start_s: 5\n"
                                      "extra: 1\n");
  const std::string e = ErrorOf([&] { LoadSoakSchedule(f); });
  EXPECT_NE(e.find(f + ":1:10: start_s: must be >= 0"), std::string::npos) << e;
  EXPECT_NE(e.find(f + ":3:"), std::string::npos) << e;
  EXPECT_NE(e.find("cycle[0].duration_s: must be > 0"), std::string::npos) << e;
  EXPECT_NE(e.find("cycle[1].duration: unknown key 'duration' (did you mean 'duration_s'?)"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("cycle[1].duration_s: missing required key"), std::string::npos) << e;
  EXPECT_NE(e.find(f + ":5:1: start_s: duplicate key (first given on line 1)"), std::string::npos)
      << e;
  EXPECT_NE(e.find(f + ":6:1: extra: unknown key 'extra'"), std::string::npos) << e;
  std::filesystem::remove(f);
}

TEST(SoakFilesTest, EveryThresholdProblemAtOnce) {
  const std::string f = WriteSoakFile("thresholds.yaml",
                                      "phase_rms_m: {harsh: 5, harsh: 6}\n"
                                      "phase_max_m: 3\n"
                                      "deadline_miss_rate: 1.5\n"
                                      "processes_died: two\n"
                                      "unintended_losses: -1\n"
                                      "recovery_time: 60\n");
  const std::string e = ErrorOf([&] { LoadSoakThresholds(f); });
  EXPECT_NE(e.find("phase_rms_m.harsh: duplicate key"), std::string::npos) << e;
  EXPECT_NE(e.find("phase_rms_m: needs a 'default'"), std::string::npos) << e;
  EXPECT_NE(e.find(f + ":2:14: phase_max_m: expected {default: m, <profile>: m}"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("deadline_miss_rate: must be in [0, 1]"), std::string::npos) << e;
  EXPECT_NE(e.find("processes_died: expected an integer, got 'two'"), std::string::npos) << e;
  EXPECT_NE(e.find("unintended_losses: expected a non-negative integer"), std::string::npos) << e;
  EXPECT_NE(e.find("recovery_time: unknown key 'recovery_time' (did you mean "
                   "'recovery_time_s'?)"),
            std::string::npos)
      << e;
  std::filesystem::remove(f);
}

TEST(SoakFilesTest, UnreadableAndEmptyFiles) {
  EXPECT_NE(ErrorOf([] {
              LoadSoakSchedule("/nonexistent/schedule.yaml");
            }).find("/nonexistent/schedule.yaml: cannot read the file"),
            std::string::npos);
  const std::string f = WriteSoakFile("empty.yaml", "# nothing\n");
  EXPECT_NE(ErrorOf([&] { LoadSoakThresholds(f); }).find("the file is empty"), std::string::npos);
  const std::string g = WriteSoakFile("syntax.yaml", "cycle: [\n");
  EXPECT_NE(ErrorOf([&] { LoadSoakSchedule(g); }).find("YAML syntax error"), std::string::npos);
  std::filesystem::remove(f);
  std::filesystem::remove(g);
}

}  // namespace
}  // namespace auvsim
