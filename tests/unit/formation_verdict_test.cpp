// The one verdict of a run (metrics.hpp FormationHolds): what summary.json, sweeps, soak and the
// design search call `converged`, and the scale scenarios' thresholds an ideal link can meet.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "common/config/config.hpp"
#include "common/engine/engine.hpp"
#include "common/experiments/metrics.hpp"
#include "common/experiments/scale_scenario.hpp"

namespace auvsim {
namespace {

TEST(FormationHolds, WorstPairMaxStrictlyBelowTheLimit) {
  MetricsSpec spec;
  spec.hold_limit_m = 2.0;
  EXPECT_TRUE(FormationHolds(false, 1.999, spec));
  EXPECT_FALSE(FormationHolds(false, 2.0, spec));
  EXPECT_FALSE(FormationHolds(false, 2.5, spec));
  spec.hold_limit_m = 3.0;
  EXPECT_TRUE(FormationHolds(false, 2.5, spec));
}

TEST(FormationHolds, DivergedOrNonFiniteNeverHolds) {
  const MetricsSpec spec;
  EXPECT_FALSE(FormationHolds(true, 0.1, spec));
  EXPECT_FALSE(FormationHolds(false, std::numeric_limits<double>::quiet_NaN(), spec));
  EXPECT_FALSE(FormationHolds(false, std::numeric_limits<double>::infinity(), spec));
}

TEST(FormationHolds, CriterionTextNamesLimitAndWindow) {
  MetricsSpec spec;
  spec.hold_limit_m = 1.5;
  spec.transient_s = 20.0;
  const std::string text = HoldCriterionText(spec);
  EXPECT_NE(text.find("1.5 m"), std::string::npos) << text;
  EXPECT_NE(text.find("20 s"), std::string::npos) << text;
}

TEST(FormationHolds, HoldLimitIsAScenarioKeyAndRefusedWhenNotPositive) {
  const VehicleParams vehicle = LoadVehicle(AUVSIM_SOURCE_DIR "/deploy/vehicles/remus100.yaml");
  ScaleSpec spec;
  spec.vehicles = 2;
  Scenario sc = MakeScaleScenario(spec, vehicle);
  sc.metrics.hold_limit_m = 3.25;
  const std::string text = DumpScenario(sc);
  EXPECT_EQ(ParseScenario(text, "s.yaml", ".").metrics.hold_limit_m, 3.25);
  std::string bad = text;
  const auto at = bad.find("hold_limit_m: 3.25");
  ASSERT_NE(at, std::string::npos);
  bad.replace(at, 18, "hold_limit_m: 0");
  try {
    (void)ParseScenario(bad, "s.yaml", ".");
    FAIL() << "hold_limit_m: 0 accepted";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("s.yaml"), std::string::npos) << what;
    EXPECT_NE(what.find("hold_limit_m"), std::string::npos) << what;
  }
}

// The measurement: a 12-vehicle star on an ideal link lags by ~0.69 m per pair, above
// the old 0.5 m settle threshold. The generated scenario's thresholds are ones it can meet, and
// its verdict and the sweeps' are the same function of the same numbers.
TEST(FormationHolds, ScaleStarOnAnIdealLinkHoldsAndSettles) {
  const VehicleParams vehicle = LoadVehicle(AUVSIM_SOURCE_DIR "/deploy/vehicles/remus100.yaml");
  ScaleSpec spec;
  spec.vehicles = 12;
  spec.branching = 11;
  const Scenario sc = MakeScaleScenario(spec, vehicle);
  EngineOptions o;
  o.record = true;
  Engine engine(sc, o);
  const RunRecord rec = engine.Run();
  const RunMetrics m = ComputeMetrics(sc, rec);
  EXPECT_GT(m.worst_pair_max, MetricsSpec{}.settle_threshold_m) << "the lag the issue measured";
  EXPECT_LT(m.worst_pair_max, sc.metrics.settle_threshold_m);
  EXPECT_TRUE(m.settled);
  EXPECT_TRUE(m.converged);
  EXPECT_EQ(m.converged, FormationHolds(rec.diverged, m.worst_pair_max, sc.metrics));
}

}  // namespace
}  // namespace auvsim
