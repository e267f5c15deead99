// The robustness sweep (common/experiments/sweep.hpp, the pool of tools/sweep_command.hpp): range
// parsing and its errors, the grid, the channel of a point, determinism across job counts, and a
// tiny real sweep of the paper scenario whose physical facts (no exact numbers) are asserted.
#include "common/experiments/sweep.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <set>

#include "common/config/config.hpp"
#include "tools/sweep_command.hpp"

namespace auvsim::sweep {
namespace {

Scenario PrismForward() {
  return LoadScenario(AUVSIM_SOURCE_DIR "/deploy/scenarios/prism_forward.yaml");
}

// Expects fn to throw a SweepError naming `option` whose message contains `needle`.
template <class Fn>
void ExpectSweepError(Fn fn, const std::string& option, const std::string& needle) {
  try {
    fn();
    ADD_FAILURE() << "no SweepError for " << option;
  } catch (const SweepError& e) {
    EXPECT_EQ(e.option(), option) << e.what();
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(SweepRangeTest, ParsesStartStopStep) {
  const Range r = ParseRange("0:0.9:0.1", "--loss");
  EXPECT_EQ(r.start, 0.0);
  EXPECT_EQ(r.stop, 0.9);
  EXPECT_EQ(r.step, 0.1);
  const std::vector<double> v = Expand(r);
  ASSERT_EQ(v.size(), 10u);
  EXPECT_EQ(v[3], 0.3);  // snapped to 12 digits, not 0.30000000000000004
  EXPECT_EQ(v.back(), 0.9);
}

TEST(SweepRangeTest, StopNeedNotBeOnTheGrid) {
  EXPECT_EQ(Expand(ParseRange("1:20:5", "--burst")), (std::vector<double>{1, 6, 11, 16}));
  EXPECT_EQ(Expand(ParseRange("0:2000:250", "--delay-ms")).size(), 9u);
}

TEST(SweepRangeTest, SingleValue) {
  EXPECT_EQ(Expand(ParseRange("0.25", "--loss")), (std::vector<double>{0.25}));
  EXPECT_EQ(Expand(ParseRange(" 2 : 2 : 1 ", "--period-s")), (std::vector<double>{2}));
}

TEST(SweepRangeTest, Errors) {
  ExpectSweepError([] { ParseRange("0:1:0", "--loss"); }, "--loss", "STEP must be > 0");
  ExpectSweepError([] { ParseRange("0:1:-0.1", "--loss"); }, "--loss", "STEP must be > 0");
  ExpectSweepError([] { ParseRange("1:0:0.1", "--delay-ms"); }, "--delay-ms", "stop B");
  ExpectSweepError([] { ParseRange("a:1:0.1", "--loss"); }, "--loss", "not a finite number");
  ExpectSweepError([] { ParseRange("0:1:x", "--loss"); }, "--loss", "STEP 'x'");
  ExpectSweepError([] { ParseRange("0:1", "--burst"); }, "--burst", "expected A:B:STEP");
  ExpectSweepError([] { ParseRange("0:1:0.1:3", "--burst"); }, "--burst", "expected A:B:STEP");
  ExpectSweepError([] { ParseRange("", "--loss"); }, "--loss", "not a finite number");
  ExpectSweepError([] { ParseRange("0:inf:1", "--loss"); }, "--loss", "not a finite number");
  ExpectSweepError([] { Expand(ParseRange("0:1e9:1e-3", "--loss"), "--loss"); }, "--loss",
                   "per axis");
  ExpectSweepError([] { ParsePolicies("hold,wait"); }, "--policy", "unknown policy 'wait'");
  EXPECT_EQ(
      ParsePolicies("predict, hold,predict"),
      (std::vector<LeaderInputPolicy>{LeaderInputPolicy::kPredict, LeaderInputPolicy::kHold}));
}

SweepSpec Spec(std::vector<AxisValues> axes, bool grid = false) {
  SweepSpec s;
  s.axes = std::move(axes);
  s.grid = grid;
  return s;
}

TEST(SweepSpecTest, ValueRangesAndCaps) {
  const Scenario sc = PrismForward();
  ExpectSweepError(
      [&] {
        MakeBaseline(sc, Spec({{Axis::kLoss, {0.0, 1.0}}}));
      },
      "--loss", "outside [0, 1)");
  ExpectSweepError([&] { MakeBaseline(sc, Spec({{Axis::kBurst, {0.5}}})); }, "--burst", ">= 1");
  ExpectSweepError([&] { MakeBaseline(sc, Spec({{Axis::kPeriodS, {0.0}}})); }, "--period-s", "> 0");
  ExpectSweepError(
      [&] {
        MakeBaseline(sc, Spec({{Axis::kDelayMs, {-1.0}}}));
      },
      "--delay-ms", "negative");
  ExpectSweepError([&] { MakeBaseline(sc, Spec({})); }, "--loss/--delay-ms/--period-s/--burst",
                   "nothing to sweep");
  SweepSpec s = Spec({{Axis::kLoss, {0.0}}});
  s.seeds = 0;
  ExpectSweepError([&] { MakeBaseline(sc, s); }, "--seeds", ">= 1");
  s.seeds = 1;
  s.duration_s = 20.0;  // the metrics window starts at 30 s
  ExpectSweepError([&] { MakeBaseline(sc, s); }, "--duration", "transient");
  s.duration_s.reset();
  s.burst_loss = 1.0;
  ExpectSweepError([&] { MakeBaseline(sc, s); }, "--burst-loss", "outside [0, 1)");
  // 101 x 101 grid points x 2 policies = 20402 runs: above the cap unless confirmed.
  std::vector<double> many(101, 0.0);
  SweepSpec g = Spec({{Axis::kLoss, many}, {Axis::kDelayMs, many}}, true);
  ExpectSweepError([&] { MakeBaseline(sc, g); }, "--grid", "--grid-limit-free");
  g.allow_many_runs = true;
  EXPECT_NO_THROW(MakeBaseline(sc, g));
}

TEST(SweepSpecTest, BaselineOfAContinuousScenarioIsSampledAt10Hz) {
  Scenario sc = PrismForward();
  ASSERT_EQ(sc.communication.mode, CommunicationSpec::Mode::kContinuous);
  Baseline b = MakeBaseline(sc, Spec({{Axis::kLoss, {0.0}}}));
  EXPECT_TRUE(b.was_continuous);
  EXPECT_EQ(b.scenario.communication.mode, CommunicationSpec::Mode::kSampled);
  EXPECT_DOUBLE_EQ(b.period_s, 0.1);
  // A sampled scenario keeps its rate.
  sc.communication.mode = CommunicationSpec::Mode::kSampled;
  sc.communication.rate_hz = 4.0;
  b = MakeBaseline(sc, Spec({{Axis::kLoss, {0.0}}}));
  EXPECT_FALSE(b.was_continuous);
  EXPECT_DOUBLE_EQ(b.period_s, 0.25);
}

TEST(SweepGridTest, OneAxisAtATimeFromTheBaseline) {
  const SweepSpec s = Spec({{Axis::kLoss, {0.0, 0.5}}, {Axis::kDelayMs, {100, 200, 300}}});
  const std::vector<SweepPoint> pts = BuildPoints(s, 0.1);
  ASSERT_EQ(pts.size(), 5u);
  EXPECT_EQ(pts[1].axis, "loss");
  EXPECT_EQ(pts[1].params.loss, 0.5);
  EXPECT_EQ(pts[1].params.delay_ms, 0.0);  // the other axis at its baseline
  EXPECT_EQ(pts[4].axis, "delay_ms");
  EXPECT_EQ(pts[4].value, 300.0);
  EXPECT_EQ(pts[4].params.loss, 0.0);
  EXPECT_EQ(pts[4].params.period_s, 0.1);
  EXPECT_FALSE(pts[4].params.burst);
}

TEST(SweepGridTest, GridIsTheCartesianProduct) {
  const SweepSpec s =
      Spec({{Axis::kDelayMs, {0, 500}}, {Axis::kPeriodS, {1, 2, 3}}, {Axis::kBurst, {1, 4}}}, true);
  const std::vector<SweepPoint> pts = BuildPoints(s, 0.1);
  ASSERT_EQ(pts.size(), 12u);
  std::set<std::tuple<double, double, double>> seen;
  for (const SweepPoint& p : pts) {
    EXPECT_EQ(p.axis, "grid");
    ASSERT_TRUE(p.params.burst);
    seen.insert({p.params.delay_ms, p.params.period_s, *p.params.burst});
  }
  EXPECT_EQ(seen.size(), 12u);  // every combination exactly once
  ExpectSweepError(
      [] {
        BuildPoints(Spec({{Axis::kLoss, {0}}, {Axis::kBurst, {1}}}, true), 0.1);
      },
      "--grid", "cannot be combined");
}

TEST(SweepGridTest, ProfileOfAPoint) {
  PointParams p;
  p.loss = 0.2;
  p.delay_ms = 750;
  channel::LinkProfile prof = MakeProfile(p, 0.3);
  EXPECT_EQ(prof.loss.model, channel::RandomLossModel::kBernoulli);
  EXPECT_DOUBLE_EQ(prof.loss.probability, 0.2);
  EXPECT_DOUBLE_EQ(prof.latency_s, 0.75);
  EXPECT_FALSE(prof.propagation);
  p = PointParams{};
  p.burst = 5.0;
  prof = MakeProfile(p, 0.3);
  ASSERT_EQ(prof.loss.model, channel::RandomLossModel::kGilbertElliott);
  const double pr = prof.loss.p_good_to_bad, r = prof.loss.r_bad_to_good;
  EXPECT_DOUBLE_EQ(r, 0.2);                // mean burst 1 / r = 5 packets
  EXPECT_NEAR(pr / (pr + r), 0.3, 1e-12);  // stationary loss = burst_loss
  EXPECT_EQ(prof.loss.loss_bad, 1.0);
  EXPECT_EQ(prof.loss.loss_good, 0.0);
}

TEST(SweepAggregateTest, StatsFrontierAndDivergedRuns) {
  RunResult ok{1, 0.2, 0.3, 0.5, 10.0, false, true, ""};
  RunResult bad{2, 0.9, 1.5, 3.0, std::nullopt, false, false, ""};
  RunResult div{3, 0.0, 0.0, 0.0, std::nullopt, true, false, ""};
  const SeedStats s = Aggregate({ok, bad, div});
  EXPECT_EQ(s.runs, 3);
  EXPECT_EQ(s.converged, 1);
  EXPECT_EQ(s.diverged, 1);
  EXPECT_DOUBLE_EQ(*s.mean_rms, 0.55);  // the diverged run is left out
  EXPECT_DOUBLE_EQ(*s.worst_max, 3.0);
  EXPECT_DOUBLE_EQ(*s.min_rms, 0.2);
  EXPECT_FALSE(Aggregate({div}).mean_rms);
  const SeedStats good = Aggregate({ok, ok});
  EXPECT_EQ(Frontier({0.0, 0.1, 0.2}, {good, s, good}), 0.1);
  EXPECT_FALSE(Frontier({0.0, 0.1}, {good, good}));
}

// The tiny real sweep: prism_forward shortened to 40 s (window 30-40 s), loss 0, 0.5, 0.95,
// one seed, hold only (and predict at one point, for the determinism check).
struct TinySweep {
  SweepSpec spec;
  Baseline base;
  std::vector<SweepPoint> points;
  std::vector<Job> jobs;
};

TinySweep MakeTiny(std::vector<LeaderInputPolicy> policies) {
  TinySweep t;
  t.spec = Spec({{Axis::kLoss, {0.0, 0.5, 0.95}}});
  t.spec.policies = std::move(policies);
  t.spec.duration_s = 40.0;
  t.base = MakeBaseline(PrismForward(), t.spec);
  t.points = BuildPoints(t.spec, t.base.period_s);
  t.jobs = MakeJobs(t.points.size(), t.spec.policies.size(), t.spec.seeds);
  return t;
}

std::vector<RunResult> RunAll(const TinySweep& t, int jobs) {
  std::vector<RunResult> out(t.jobs.size());
  cli::ParallelFor(t.jobs.size(), jobs,
                   [&](std::size_t i) { out[i] = RunOne(t.base, t.spec, t.points, t.jobs[i]); });
  return out;
}

TEST(SweepRunTest, LossZeroConvergesAndHeavyLossIsWorse) {
  const TinySweep t = MakeTiny({LeaderInputPolicy::kHold});
  const std::vector<RunResult> r = RunAll(t, 2);
  ASSERT_EQ(r.size(), 3u);
  for (const RunResult& x : r) EXPECT_TRUE(x.error.empty()) << x.error;
  EXPECT_FALSE(r[0].diverged);
  EXPECT_TRUE(r[0].converged) << "loss 0: worst pair max " << r[0].worst_pair_max << " m";
  EXPECT_LT(r[0].worst_pair_rms, MetricsSpec{}.hold_limit_m);
  // 95 % loss: the leader information is seconds old; the error grows (or the run diverges).
  EXPECT_TRUE(r[2].diverged || r[2].worst_pair_rms > r[0].worst_pair_rms)
      << r[2].worst_pair_rms << " vs " << r[0].worst_pair_rms;
  EXPECT_TRUE(r[2].diverged || r[2].worst_pair_max >= r[0].worst_pair_max);

  const std::vector<Curve> curves = MakeCurves(t.spec, t.points, r);
  ASSERT_EQ(curves.size(), 1u);
  EXPECT_EQ(curves[0].values, (std::vector<double>{0.0, 0.5, 0.95}));
  if (curves[0].frontier) {
    EXPECT_GT(*curves[0].frontier, 0.0);
  }

  // The outputs: a row per run and the frontier in the JSON.
  const std::string csv = ToCsv(t.spec, t.points, r);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 4);
  EXPECT_EQ(csv.rfind("axis,value,policy,seed,worst_pair_rms_m,", 0), 0u);
  const nlohmann::json j = nlohmann::json::parse(ToJson(t.base, t.spec, t.points, r, 1.0));
  EXPECT_EQ(j["axes"]["loss"]["values"].size(), 3u);
  EXPECT_TRUE(j["axes"]["loss"]["policies"]["hold"].contains("frontier"));
  EXPECT_EQ(j["baseline"]["period_s"], 0.1);
}

TEST(SweepRunTest, SameResultsWithOneAndTwoJobs) {
  TinySweep t = MakeTiny({LeaderInputPolicy::kHold, LeaderInputPolicy::kPredict});
  t.spec.axes[0].values = {0.5};  // a lossy point: the channel draws matter
  t.spec.seeds = 2;
  t.points = BuildPoints(t.spec, t.base.period_s);
  t.jobs = MakeJobs(t.points.size(), t.spec.policies.size(), t.spec.seeds);
  const std::vector<RunResult> a = RunAll(t, 1), b = RunAll(t, 2);
  ASSERT_EQ(a.size(), 4u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].seed, b[i].seed);
    EXPECT_EQ(a[i].worst_pair_rms, b[i].worst_pair_rms) << i;  // bit for bit
    EXPECT_EQ(a[i].worst_pair_max, b[i].worst_pair_max) << i;
    EXPECT_EQ(a[i].converged, b[i].converged) << i;
  }
  EXPECT_EQ(a[0].seed + 1, a[1].seed);  // seeds seed, seed + 1
  // Different seeds draw different losses.
  EXPECT_NE(a[0].worst_pair_rms, a[1].worst_pair_rms);
}

TEST(SweepPoolTest, EveryIndexOnceAndErrorsPropagate) {
  std::vector<int> hits(100, 0);
  std::size_t last_done = 0;
  cli::ParallelFor(
      hits.size(), 3, [&](std::size_t i) { ++hits[i]; },
      [&](std::size_t done) { last_done = std::max(last_done, done); });
  EXPECT_EQ(std::count(hits.begin(), hits.end(), 1), 100);
  EXPECT_EQ(last_done, 100u);
  EXPECT_THROW(cli::ParallelFor(10, 2,
                                [](std::size_t i) {
                                  if (i == 3) throw std::runtime_error("boom");
                                }),
               std::runtime_error);
  cli::ParallelFor(0, 2, [](std::size_t) { FAIL(); });  // nothing to do
}

}  // namespace
}  // namespace auvsim::sweep
