// The sweeps' runs as self-contained tasks (tools/sweep_tasks.hpp) and the run store
// (tools/run_store.hpp): a task's text, parsed and run as a worker runs it, gives the record the
// local pool makes from the in-memory baseline, bit for bit, for every kind; records keep
// non-finite numbers; the store resumes what finished, drops a line cut short and refuses
// another sweep's directory.
#include "tools/sweep_tasks.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "common/channel/link_schedule.hpp"
#include "common/config/config.hpp"
#include "tools/run_store.hpp"

namespace auvsim::cli {
namespace {

namespace fs = std::filesystem;
using tasks::json;

const std::string kScenario = AUVSIM_SOURCE_DIR "/deploy/scenarios/prism_forward.yaml";

/// What a worker does: the task as text, parsed, run.
json AsWorker(const tasks::TaskSet& set, std::size_t i) {
  return tasks::RunTask(json::parse(tasks::TaskText(set, i)));
}

TEST(SweepTasksTest, NumbersReadBackExactly) {
  for (const double v : {0.1, 1.0 / 3.0, 1e-300, -2.5e17, 0.0, -0.0}) {
    const double back = tasks::NumFrom(json::parse(tasks::Num(v).dump()), "v");
    EXPECT_EQ(back, v);
    EXPECT_EQ(std::signbit(back), std::signbit(v));
  }
  EXPECT_TRUE(std::isnan(tasks::NumFrom(tasks::Num(std::nan("")), "v")));
  EXPECT_TRUE(std::signbit(tasks::NumFrom(tasks::Num(-std::nan("")), "v")));
  EXPECT_EQ(tasks::NumFrom(tasks::Num(-HUGE_VAL), "v"), -HUGE_VAL);
  EXPECT_THROW(tasks::NumFrom(json("x"), "v"), tasks::TaskError);
}

TEST(SweepTasksTest, SweepTaskGivesTheLocalRecord) {
  sweep::SweepSpec spec;
  spec.axes = {{sweep::Axis::kLoss, {0.3}},
               {sweep::Axis::kBurst, {4.0}},
               {sweep::Axis::kCurrentMps, {0.2}},
               {sweep::Axis::kPeriodS, {1.5}}};
  spec.duration_s = 32.0;
  spec.link_profile = "nominal";  // a baseline profile to carry
  const Scenario loaded = LoadScenario(kScenario);
  const sweep::Baseline base = sweep::MakeBaseline(loaded, spec);
  const auto points = sweep::BuildPoints(spec, base.period_s);
  const auto jobs = sweep::MakeJobs(points.size(), spec.policies.size(), 1);
  const tasks::TaskSet set = tasks::SweepTasks(base, spec, points, jobs);
  ASSERT_EQ(set.runs.size(), jobs.size());
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const json local = tasks::SweepRecord(sweep::RunOne(base, spec, points, jobs[i]));
    EXPECT_EQ(AsWorker(set, i), local) << "run " << i;
    const sweep::RunResult back = tasks::SweepResult(local);
    EXPECT_EQ(tasks::SweepRecord(back), local);
  }
}

TEST(SweepTasksTest, MediumTaskGivesTheLocalRecord) {
  const Scenario base = LoadScenario(kScenario);
  medium_sweep::Spec spec;
  spec.profiles = {"medium_tdma_evologics"};
  spec.vehicles = {3};
  spec.slot_s = {1.5};
  spec.duration_s = 32.0;
  const auto dirs = ProfileSearchDirs(kScenario);
  const std::vector<channel::LinkProfile> profiles = {LoadProfileRef(spec.profiles[0], dirs)};
  const auto cases = medium_sweep::BuildCases(spec, base, profiles);
  const tasks::TaskSet set = tasks::MediumTasks(base, spec, profiles, cases);
  ASSERT_EQ(set.runs.size(), 2u);
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const json local = tasks::MediumRecord(base, cases[i], spec.duration_s);
    EXPECT_EQ(AsWorker(set, i), local) << "case " << i;
    std::string error;
    const medium_sweep::Result r = tasks::MediumResult(local, cases[i], &error);
    EXPECT_EQ(error, "");
    EXPECT_EQ(medium_sweep::Csv({r}),
              medium_sweep::Csv({medium_sweep::RunCase(base, cases[i], spec.duration_s)}));
  }
}

TEST(SweepTasksTest, DesignTaskGivesTheLocalPoint) {
  Scenario base = LoadScenario(kScenario);
  base.duration_s = 40.0;
  const auto dirs = ProfileSearchDirs(kScenario);
  const channel::LinkProfile modem = LoadProfileRef("medium_tdma_evologics", dirs);
  const design::Design d{0, true, true, true, LeaderInputPolicy::kPredict};
  tasks::TaskSet set;
  set.kind = tasks::Kind::kDesign;
  set.common = tasks::DesignCommon(base, 2, {"evo"}, {modem});
  set.runs = {tasks::DesignRun("evo", d, 4)};
  design::Point local = tasks::RunDesignPoint(base, "evo", modem, d, 4, 2);
  design::Point remote = tasks::DesignResult(AsWorker(set, 0));
  local.cpu_s = remote.cpu_s = 0.0;  // the one figure that is not the run's
  EXPECT_EQ(design::PointCsv(remote), design::PointCsv(local));
  EXPECT_EQ(remote.design, d.Name());
}

TEST(SweepTasksTest, BadTasksNameTheKey) {
  try {
    tasks::RunTask(json{{"kind", "sweep"}, {"common", json::object()}, {"run", json::object()}});
    ADD_FAILURE() << "no TaskError";
  } catch (const tasks::TaskError& e) {
    EXPECT_NE(std::string(e.what()).find("'scenario'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(tasks::RunTask(json{{"kind", "nope"}}), tasks::TaskError);
}

class RunStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("run_store_test_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    set_.kind = tasks::Kind::kSweep;
    set_.common = {{"scenario", "x"}};
    for (int i = 0; i < 4; ++i) set_.runs.push_back({{"seed_offset", i}});
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
  tasks::TaskSet set_;
};

TEST_F(RunStoreTest, ResumeKeepsFinishedRunsAndDropsALineCutShort) {
  {
    RunStore store(dir_, set_, "v1", false);
    store.Add(2, {{"x", 2}});
    store.Add(0, {{"x", 0}});
    store.Add(0, {{"x", 99}});  // a run redone elsewhere: the first record stays
    EXPECT_EQ(store.done(), 2u);
  }
  { std::ofstream(dir_ / "runs.jsonl", std::ios::app) << R"({"i":1,"key":"12)"; }
  RunStore store(dir_, set_, "v1", true);
  EXPECT_EQ(store.resumed(), 2u);
  EXPECT_EQ(store.Record(0), (json{{"x", 0}}));
  EXPECT_EQ(store.Pending(), (std::vector<std::size_t>{1, 3}));
  store.Add(1, {{"x", 1}});  // appended after the valid lines, not after the cut one
  RunStore again(dir_, set_, "v1", true);
  EXPECT_EQ(again.resumed(), 3u);
}

TEST_F(RunStoreTest, RefusesAnotherSweepOrBuild) {
  { RunStore store(dir_, set_, "v1", false); }
  const auto refused = [&](const tasks::TaskSet& set, const std::string& version,
                           const std::string& needle) {
    try {
      RunStore store(dir_, set, version, true);
      ADD_FAILURE() << "not refused: " << needle;
    } catch (const StoreError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  tasks::TaskSet other = set_;
  other.runs.pop_back();
  refused(other, "v1", "is not this sweep's: it holds another sweep (4 runs");
  refused(set_, "v2", "made by 'v1', this is 'v2'");
  other = set_;
  other.kind = tasks::Kind::kMedium;
  refused(other, "v1", "auvsim sweep");
  fs::remove(dir_ / "runs.jsonl");
  refused(set_, "v1", "nothing to resume");
}

}  // namespace
}  // namespace auvsim::cli
