// The link emulator on the shared medium (MediumRelay, no DDS): samples that reach it late and
// interleaved across senders, picked up at arbitrary clock times, give exactly the fates and
// deliveries of the medium driven on the samples' own time stamps (each sample offered at its
// stamp, after every event before it), also under ALOHA, whose fates depend on timing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "common/channel/link_profile.hpp"
#include "common/channel/medium.hpp"
#include "common/config.hpp"
#include "common/link_schedule.hpp"
#include "link_emulator/relay.hpp"

namespace auvsim {
namespace {

constexpr double kPeriod = 0.05;  // the scenario's 20 Hz exchange
constexpr double kInf = std::numeric_limits<double>::infinity();

Scenario TestScenario() {
  return LoadScenario(AUVSIM_SOURCE_DIR "/tests/data/prism_forward_20hz.yaml");
}

channel::LinkProfile Preset(const std::string& name) {
  return channel::LoadLinkProfile(AUVSIM_SOURCE_DIR "/deploy/profiles/" + name + ".yaml");
}

/// Vehicle i at time t: spread out (hundreds of metres, so propagation matters) and moving.
Vec3 PositionOf(std::size_t i, double t) {
  const double a = static_cast<double>(i);
  return Vec3(300.0 * a + t, 150.0 * std::sin(a) + 0.5 * t, 5.0 + a);
}

PositionSample SampleOf(int id, std::size_t i, long k) {
  PositionSample s;
  s.src = id;
  s.seq = static_cast<std::uint32_t>(k + 1);
  s.t_tx = static_cast<double>(k) * kPeriod;
  s.p_N = PositionOf(i, s.t_tx);
  return s;
}

using Key = std::tuple<int, int, std::uint32_t, double>;  // src, dst, seq, t_rx

Key KeyOf(int dst, const PositionSample& s, double t_rx) { return {s.src, dst, s.seq, t_rx}; }

/// The reference: the medium advanced to just before each stamp (Medium::SettledBefore), then
/// offered every node's sample at that stamp, then advanced to it.
std::vector<Key> Reference(const channel::LinkProfile& p, const Scenario& sc, long ticks,
                           std::unique_ptr<channel::Medium>& medium) {
  std::vector<int> ids;
  for (const auto& v : sc.vehicles) ids.push_back(v.id);
  std::vector<std::pair<int, int>> listens;
  for (const LinkKey& k : ScenarioLinks(sc)) listens.emplace_back(k.src, k.dst);
  medium = std::make_unique<channel::Medium>(p, ids, listens, sc.seed);
  channel::Medium& m = *medium;
  std::vector<Key> got;
  std::vector<Vec3> pos(ids.size());
  for (long k = 0; k < ticks; ++k) {
    const double t = static_cast<double>(k) * kPeriod;
    for (const auto& d : m.Advance(channel::Medium::SettledBefore(t), pos)) {
      got.push_back(KeyOf(d.dst, d.sample, d.t_rx));
    }
    for (std::size_t i = 0; i < ids.size(); ++i) {
      pos[i] = PositionOf(i, t);
      m.Offer(ids[i], SampleOf(ids[i], i, k), t);
    }
    for (const auto& d : m.Advance(t, pos)) got.push_back(KeyOf(d.dst, d.sample, d.t_rx));
  }
  return got;
}

/// The emulator: each sample reaches the relay 0.1-4 ms after its stamp, senders interleaved
/// at random, and the delivery side picks up at random moments.
std::vector<Key> Emulated(Relay& relay, const Scenario& sc, long ticks, unsigned seed,
                          int quiet_node = -1) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> latency(1e-4, 4e-3);
  struct Arrival {
    double t;
    PositionSample s;
  };
  std::vector<Arrival> arrivals;
  for (long k = 0; k < ticks; ++k) {
    for (std::size_t i = 0; i < sc.vehicles.size(); ++i) {
      if (static_cast<int>(i) == quiet_node && k > ticks / 2) continue;
      const PositionSample s = SampleOf(sc.vehicles[i].id, i, k);
      arrivals.push_back({s.t_tx + latency(rng), s});
    }
  }
  std::sort(arrivals.begin(), arrivals.end(),
            [](const Arrival& a, const Arrival& b) { return a.t < b.t; });
  std::vector<Key> got;
  std::uniform_real_distribution<double> pick(0.0, 1.0);
  for (const Arrival& a : arrivals) {
    relay.Ingest(a.s, a.t);
    if (pick(rng) < 0.3) {
      for (const auto& d : relay.TakeDue(a.t)) got.push_back(KeyOf(d.dst, d.sample, d.t_rx));
    }
  }
  return got;
}

void ExpectSameAsReference(const std::string& preset, long ticks) {
  SCOPED_TRACE(preset);
  const Scenario sc = TestScenario();
  const channel::LinkProfile p = Preset(preset);
  std::unique_ptr<channel::Medium> ref_medium;
  std::vector<Key> want = Reference(p, sc, ticks, ref_medium);
  Relay relay(ScenarioLinks(sc), IdealLinkFactory());
  relay.UseMedium(std::make_unique<MediumRelay>(p, sc, 1.0));
  std::vector<Key> got = Emulated(relay, sc, ticks, 11);
  // The reference delivered up to the last stamp; the emulator settles up to there too.
  const double t_last = static_cast<double>(ticks - 1) * kPeriod;
  want.erase(std::remove_if(want.begin(), want.end(),
                            [&](const Key& k) { return std::get<3>(k) >= t_last - 1.0; }),
             want.end());
  got.erase(std::remove_if(got.begin(), got.end(),
                           [&](const Key& k) { return std::get<3>(k) >= t_last - 1.0; }),
            got.end());
  ASSERT_GT(want.size(), 30U);
  EXPECT_EQ(got, want);
  // The same fates on every pair, counted by outcome.
  relay.WithMedium([&](const MediumRelay& m) {
    for (const int src : m.medium().node_ids()) {
      for (const int dst : m.medium().node_ids()) {
        if (src == dst) continue;
        const auto& a = m.medium().pair(src, dst).outcomes;
        const auto& b = ref_medium->pair(src, dst).outcomes;
        for (std::size_t o = 0; o < channel::kOutcomeCount; ++o) {
          // Fates decided after the emulator's last pick-up may be missing: at most one frame.
          EXPECT_LE(b[o] - std::min(a[o], b[o]), 1U) << src << "->" << dst << " outcome " << o;
        }
      }
    }
  });
}

TEST(RelayMedium, TdmaSameDeliveriesAsOnTheStamps) {
  ExpectSameAsReference("medium_tdma_evologics", 2400);
}

TEST(RelayMedium, AlohaTimingDependentFatesStillTheSame) {
  ExpectSameAsReference("medium_aloha_evologics", 2400);
}

TEST(RelayMedium, StatsCountOutcomesPerListenedPair) {
  const Scenario sc = TestScenario();
  Relay relay(ScenarioLinks(sc), IdealLinkFactory());
  relay.UseMedium(std::make_unique<MediumRelay>(Preset("medium_aloha_evologics"), sc, 1.0));
  Emulated(relay, sc, 2400, 5);
  const std::vector<LinkStatsSample> stats = relay.Stats(120.0);
  ASSERT_EQ(stats.size(), ScenarioLinks(sc).size());
  std::uint64_t collisions = 0;
  for (const LinkStatsSample& s : stats) {
    EXPECT_EQ(s.profile, "medium_aloha_evologics");
    EXPECT_GT(s.sent, 20U);
    EXPECT_EQ(s.sent, s.delivered + s.dropped + s.in_flight) << s.src << "->" << s.dst;
    std::uint64_t sum = 0;
    for (const auto& [reason, n] : s.dropped_by_reason) sum += n;
    EXPECT_EQ(sum, s.dropped);
    const auto it = s.dropped_by_reason.find("collision");
    if (it != s.dropped_by_reason.end()) collisions += it->second;
  }
  EXPECT_GT(collisions, 0U) << "ALOHA among 6 nodes collides";
}

TEST(RelayMedium, AQuietNodeHoldsTheMediumOnlyForTheHold) {
  const Scenario sc = TestScenario();
  Relay relay(ScenarioLinks(sc), IdealLinkFactory());
  relay.UseMedium(std::make_unique<MediumRelay>(Preset("medium_tdma_evologics"), sc, 0.5));
  // Vehicle 1 (the global leader) stops after 60 s: the others' frames keep being delivered.
  const std::vector<Key> got = Emulated(relay, sc, 2400, 3, 0);
  double last_t_rx = 0.0;
  for (const Key& k : got) {
    if (std::get<0>(k) != sc.vehicles[0].id) last_t_rx = std::max(last_t_rx, std::get<3>(k));
  }
  EXPECT_GT(last_t_rx, 110.0);
  EXPECT_LE(relay.NextDeliveryTime(), kInf);
}

TEST(RelayMedium, RefusesAProfileThatDoesNotFit) {
  const Scenario sc = TestScenario();
  MediumRelay m(Preset("medium_tdma_evologics"), sc, 1.0);
  EXPECT_TRUE(m.Check(Preset("nominal")).empty()) << "a pipe profile only adds loss on top";
  EXPECT_TRUE(m.Check(Preset("medium_aloha_evologics")).empty());
  channel::LinkProfile bad = Preset("medium_tdma_fsk80");
  channel::TdmaSlot slot;
  slot.owner = 99;
  slot.length_s = 4.0;
  bad.mac.slots.push_back(slot);
  EXPECT_NE(m.Check(bad).find("99"), std::string::npos) << m.Check(bad);
  LinkProfileChange c;
  c.key = {1, 2};
  c.profile = std::make_shared<const channel::LinkProfile>(bad);
  EXPECT_FALSE(m.Apply(c).empty());
  EXPECT_EQ(m.medium().profile().name, "medium_tdma_evologics") << "kept as it was";
}

}  // namespace
}  // namespace auvsim
