// The communication-design search (common/experiments/design_search.hpp): the designs it
// enumerates, the scenarios and profiles it builds (they load, run and fit the formation), the
// frontier rule (a size counts only after an unbroken run of holds) and the kept-points format.
#include "common/experiments/design_search.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "common/channel/encoding.hpp"
#include "common/channel/formation_medium.hpp"
#include "common/channel/link_schedule.hpp"
#include "common/config/config.hpp"

namespace auvsim::design {
namespace {

const std::string kRoot = AUVSIM_SOURCE_DIR;

Scenario Base() {
  Scenario sc = LoadScenario(kRoot + "/deploy/scenarios/prism_forward.yaml");
  sc.duration_s = 60.0;
  return sc;
}

channel::LinkProfile Psk() {
  return channel::LoadLinkProfile(kRoot + "/deploy/profiles/medium_tdma_psk.yaml");
}

TEST(DesignSearch, EnumeratesEveryCombinationWithDistinctNames) {
  const std::vector<Design> d =
      Designs({1, 0, 3}, {false, true}, {false, true}, {false, true},
              {LeaderInputPolicy::kPredict, LeaderInputPolicy::kAlphaBeta});
  ASSERT_EQ(d.size(), 3u * 2 * 2 * 2 * 2);
  EXPECT_EQ(d.front().Name(), "chain+all+order+fixed+predict");
  EXPECT_EQ(d.back().Name(), "tree3+listened+formation+compact+alpha_beta");
  for (std::size_t i = 0; i < d.size(); ++i) {
    for (std::size_t j = i + 1; j < d.size(); ++j) EXPECT_NE(d[i].Name(), d[j].Name());
  }
}

TEST(DesignSearch, ScenarioHasTheTopologyAndEstimatorAndLoads) {
  const Design star{0, true, true, true, LeaderInputPolicy::kAlphaBeta};
  const Scenario sc = MakeDesignScenario(Base(), 7, star, 2);
  ASSERT_EQ(sc.vehicles.size(), 7u);
  EXPECT_EQ(sc.seed, Base().seed + 2);
  for (const VehicleSpec& v : sc.vehicles) {
    if (v.id == 1) continue;
    EXPECT_EQ(v.leader.value_or(0), 1) << v.id;
    EXPECT_EQ(v.leader_input, LeaderInputPolicy::kAlphaBeta);
  }
  const Design chain{1, false, false, false, LeaderInputPolicy::kPredict};
  const Scenario c = MakeDesignScenario(Base(), 5, chain, 0);
  for (const VehicleSpec& v : c.vehicles) {
    if (v.id > 1) {
      EXPECT_EQ(v.leader.value_or(0), v.id - 1);
    }
  }
  // Written and read back, as the frontier files are.
  EXPECT_EQ(ParseScenario(DumpScenario(sc), "d.yaml", ".").vehicles.size(), 7u);
  // The leader starts on its desired path's start (as the base scenario's), the layout behind.
  EXPECT_LT((sc.vehicles[0].initial.position_m - Base().vehicles[0].initial.position_m).norm(),
            10.0);
}

TEST(DesignSearch, CompactProfileFitsTheFormationAndShortensTheFrame) {
  const Design d{2, true, true, true, LeaderInputPolicy::kPredict};
  const Scenario sc = MakeDesignScenario(Base(), 12, d, 0);
  const channel::LinkProfile p = MakeDesignProfile(Psk(), sc, d);
  ASSERT_TRUE(p.encoding.present);
  EXPECT_EQ(p.modem.packet_bits, channel::EncodedBits(p.encoding).bytes() * 8);
  EXPECT_LT(p.modem.packet_bits, Psk().modem.packet_bits);
  const channel::LinkProfile r = ResolveFormationMedium(p, sc);  // no box or guard refusal
  EXPECT_EQ(r.mac.slots.size(), ListenedVehicles(sc).size());
  // And the written profile reads back to the same one.
  EXPECT_EQ(channel::ParseLinkProfile(channel::LinkProfileToYaml(p), "p.yaml"), p);
}

TEST(DesignSearch, ADesignedStarHoldsWhereTodaysDoesNot) {
  const Scenario base = Base();
  // The 12-vehicle star: every vehicle has a slot, followers hold the newest frame.
  const Design today{0, false, false, false, LeaderInputPolicy::kHold};
  const Design designed{0, true, true, true, LeaderInputPolicy::kHold};
  const Scenario sc = MakeDesignScenario(base, 12, today, 0);
  const CaseResult a = RunCase(sc, MakeDesignProfile(Psk(), sc, today));
  const CaseResult b = RunCase(sc, MakeDesignProfile(Psk(), sc, designed));
  ASSERT_TRUE(a.error.empty()) << a.error;
  ASSERT_TRUE(b.error.empty()) << b.error;
  EXPECT_FALSE(a.holds) << a.worst_pair_max_m;
  EXPECT_TRUE(b.holds) << b.worst_pair_max_m;
  EXPECT_LT(b.update_interval_s, a.update_interval_s / 5.0);
  EXPECT_LT(b.payload_bits, a.payload_bits);
}

Point P(const std::string& design, int n, bool holds, double interval = 1.0) {
  Point p;
  p.modem = "m";
  p.design = design;
  p.vehicles = n;
  p.seeds = 3;
  p.held = holds ? 3 : 1;
  p.update_interval_s = interval;
  return p;
}

TEST(DesignSearch, FrontierCountsOnlyAnUnbrokenRunOfHolds) {
  const std::vector<Point> pts = {P("a", 2, true), P("a", 4, true, 0.5), P("a", 6, false),
                                  P("b", 2, true), P("b", 4, false),     P("b", 6, true),
                                  P("c", 2, true), P("c", 4, true, 0.2), P("c", 6, false),
                                  P("d", 2, false)};
  const std::vector<Frontier> f = ComputeFrontier(pts, {"m", "other"});
  ASSERT_EQ(f.size(), 2u);
  EXPECT_EQ(f[0].largest, 4);
  ASSERT_EQ(f[0].designs.size(), 2u);
  EXPECT_EQ(f[0].designs[0].design, "c");  // the shorter update interval first
  EXPECT_EQ(f[0].designs[1].design, "a");
  EXPECT_EQ(f[1].largest, 0);
  EXPECT_TRUE(f[1].designs.empty());
}

TEST(DesignSearch, KeptPointsRoundTrip) {
  Point p = P("star+listened+formation+compact+predict", 12, true, 0.3234);
  p.worst_pair_max_m = 1.25;
  p.airtime_share = 0.95;
  p.cycle_s = 0.323;
  p.payload_bits = 48;
  p.cpu_s = 0.5;
  p.error = "a, b\nsecond line";
  Point q;
  ASSERT_TRUE(ParsePointCsv(PointCsv(p), &q));
  EXPECT_EQ(q.design, p.design);
  EXPECT_EQ(q.vehicles, 12);
  EXPECT_EQ(q.held, 3);
  EXPECT_NEAR(q.update_interval_s, 0.3234, 1e-6);
  EXPECT_EQ(q.payload_bits, 48);
  EXPECT_EQ(q.error, "a; b");
  EXPECT_FALSE(ParsePointCsv(PointCsvHeader(), &q));
  EXPECT_FALSE(ParsePointCsv("m,d,notanumber,3,3,0,0,0,0,0,0,", &q));
}

}  // namespace
}  // namespace auvsim::design
