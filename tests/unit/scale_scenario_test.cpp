// Scaling scenarios (common/experiments/scale_scenario.hpp) load through the strict loader and fly
// in-process without divergence; the engine split over two threads (tools/stage_pool.hpp)
// gives bit-identical states; ids up to the messages' 16 bits are accepted.
#include "common/experiments/scale_scenario.hpp"

#include <gtest/gtest.h>

#include <string>

#include "common/config/config.hpp"
#include "common/engine/engine.hpp"
#include "common/model/formation.hpp"
#include "tools/stage_pool.hpp"

namespace auvsim {
namespace {

const VehicleParams& Remus() {
  static const VehicleParams p = LoadVehicle(AUVSIM_SOURCE_DIR "/deploy/vehicles/remus100.yaml");
  return p;
}

// Generated, written and read back as a file would be.
Scenario Generated(int n, double duration_s) {
  ScaleSpec spec;
  spec.vehicles = n;
  spec.duration_s = duration_s;
  return ParseScenario(DumpScenario(MakeScaleScenario(spec, Remus())), "scale.yaml", ".");
}

class ScaleScenarioFlies : public ::testing::TestWithParam<int> {};

TEST_P(ScaleScenarioFlies, TenSecondsInProcessWithoutDivergence) {
  const int n = GetParam();
  const Scenario sc = Generated(n, 10.0);
  ASSERT_EQ(sc.vehicles.size(), static_cast<std::size_t>(n));
  EXPECT_EQ(sc.name, "scale_" + std::to_string(n));
  EXPECT_EQ(sc.communication.mode, CommunicationSpec::Mode::kSampled);
  EngineOptions o;
  o.record = false;
  // Every follower starts within the jitter (0.5 m) of its place: its leader's start + offset.
  for (const VehicleSpec& v : sc.vehicles) {
    if (!v.leader) continue;
    const Vec3 place = sc.Find(*v.leader)->initial.position_m + v.offset_m;
    EXPECT_LE((v.initial.position_m - place).norm(), 1.0 + 1e-9) << "vehicle " << v.id;
  }
  Engine e(sc, o);
  while (e.time() < sc.duration_s - 1e-9 && !e.diverged()) e.Step();
  EXPECT_FALSE(e.diverged()) << e.failure();
  // Still a formation after 10 s: every follower within 5 m of its leader + offset (the
  // steady lag of the paper's law is 0.68 m per pair; the transient is still running).
  for (std::size_t i = 0; i < e.size(); ++i) {
    const VehicleSpec& v = sc.vehicles[i];
    if (!v.leader) continue;
    std::size_t li = 0;
    while (sc.vehicles[li].id != *v.leader) ++li;
    const Vec3 error = e.states()[i].segment<3>(0) - e.states()[li].segment<3>(0) - v.offset_m;
    EXPECT_LT(error.norm(), 5.0) << "vehicle " << v.id;
  }
}
INSTANTIATE_TEST_SUITE_P(Sizes, ScaleScenarioFlies, ::testing::Values(6, 48, 250));

TEST(ScaleScenario, RefusesBadSizes) {
  ScaleSpec spec;
  spec.vehicles = 0;
  EXPECT_THROW(MakeScaleScenario(spec, Remus()), std::invalid_argument);
  spec.vehicles = kMaxVehicleId + 1;
  EXPECT_THROW(MakeScaleScenario(spec, Remus()), std::invalid_argument);
  spec.vehicles = 10;
  spec.branching = 0;
  EXPECT_THROW(MakeScaleScenario(spec, Remus()), std::invalid_argument);
}

TEST(ScaleScenario, RatesAreCheckedByTheLoader) {
  ScaleSpec spec;
  spec.vehicles = 4;
  spec.exchange_hz = 1000.0;  // above 1 / step (100 Hz)
  EXPECT_THROW(ParseScenario(DumpScenario(MakeScaleScenario(spec, Remus())), "s.yaml", "."),
               ConfigError);
}

TEST(ScaleScenario, AThousandVehiclesLoad) {
  const Scenario sc = Generated(1000, 1.0);
  EXPECT_EQ(sc.vehicles.size(), 1000u);
  EXPECT_EQ(sc.vehicles.back().id, 1000);
}

// The largest 16-bit id loads; one more is refused with the key path and the bound.
TEST(ScaleScenario, IdBoundIsSixteenBits) {
  Scenario sc = Generated(3, 1.0);
  sc.vehicles[2].id = 65535;
  EXPECT_NO_THROW(ParseScenario(DumpScenario(sc), "ids.yaml", "."));
  sc.vehicles[2].id = 65536;
  try {
    ParseScenario(DumpScenario(sc), "ids.yaml", ".");
    FAIL() << "id 65536 accepted";
  } catch (const ConfigError& err) {
    EXPECT_NE(std::string(err.what()).find("vehicles[2].id: id must be in 1..65535, got 65536"),
              std::string::npos)
        << err.what();
  }
}

// Two threads give exactly the states of one (every bit), in sampled and continuous mode.
TEST(ScaleEngineThreads, TwoThreadsBitIdenticalToOne) {
  for (const auto mode :
       {CommunicationSpec::Mode::kSampled, CommunicationSpec::Mode::kContinuous}) {
    Scenario sc = Generated(101, 2.0);
    sc.communication.mode = mode;
    EngineOptions single;
    single.record = false;
    EngineOptions split = single;
    cli::StagePool pool;
    int calls = 0;
    split.parallel_for = [&pool, &calls](std::size_t n, const VehicleRange& body) {
      ++calls;
      pool.Run(n, body);
    };
    split.parallel_min_vehicles = 2;
    Engine a(sc, single);
    Engine b(sc, split);
    for (int k = 0; k < 200; ++k) {
      a.Step();
      b.Step();
    }
    EXPECT_EQ(calls, 4 * 200);  // one hand-over per RK4 stage
    ASSERT_FALSE(a.diverged()) << a.failure();
    for (std::size_t i = 0; i < a.size(); ++i) {
      for (Eigen::Index j = 0; j < a.states()[i].size(); ++j) {
        ASSERT_EQ(a.states()[i](j), b.states()[i](j)) << "vehicle " << i << " element " << j;
      }
    }
  }
}

// Below the threshold the split is not used.
TEST(ScaleEngineThreads, SmallRunsStayOnTheCallingThread) {
  const Scenario sc = Generated(6, 1.0);
  EngineOptions o;
  o.record = false;
  int calls = 0;
  o.parallel_for = [&calls](std::size_t n, const VehicleRange& body) {
    ++calls;
    body(0, n);
  };
  Engine e(sc, o);
  e.Step();
  EXPECT_EQ(calls, 0);
}

}  // namespace
}  // namespace auvsim
