// The link emulator on the shared medium (Relay over a MediumChannel, no DDS): samples that reach
// it late and interleaved across senders, picked up at arbitrary clock times, give exactly the
// fates and deliveries of the medium driven on the samples' own time stamps (each sample offered at
// its stamp, after every event before it), also under ALOHA, whose fates depend on timing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "common/channel/link_profile.hpp"
#include "common/channel/link_schedule.hpp"
#include "common/channel/medium.hpp"
#include "common/channel/medium_channel.hpp"
#include "common/config/config.hpp"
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

/// How samples reach the emulator.
struct Feed {
  unsigned seed = 11;
  int quiet_node = -1;        // this node's samples stop half-way
  double stall_s = 0.0;       // > 0: now and then a node's samples arrive up to this late
  bool with_writers = false;  // one DDS writer per node (WriterId = node index + 1), matched
};

WriterId WriterOfNode(std::size_t i) {
  WriterId w{};
  w[0] = static_cast<std::uint8_t>(i + 1);
  return w;
}

/// The emulator: each sample reaches the relay 0.1-4 ms after its stamp (or, with stalls, up
/// to `stall_s` late, as an agent or the emulator descheduled on a loaded machine), senders
/// interleaved at random, and the delivery side picks up at random moments.
std::vector<Key> Emulated(Relay& relay, const Scenario& sc, long ticks, const Feed& feed) {
  std::mt19937 rng(feed.seed);
  std::uniform_real_distribution<double> latency(1e-4, 4e-3);
  std::uniform_real_distribution<double> stall(0.0, feed.stall_s);
  std::bernoulli_distribution stalls(feed.stall_s > 0.0 ? 0.02 : 0.0);
  struct Arrival {
    double t;
    PositionSample s;
    std::size_t node;
  };
  std::vector<Arrival> arrivals;
  for (std::size_t i = 0; i < sc.vehicles.size(); ++i) {
    double stalled_until = -1.0;  // a stalled sender's samples all come out after this time
    double last = -1.0;           // one writer's samples arrive in order
    for (long k = 0; k < ticks; ++k) {
      if (static_cast<int>(i) == feed.quiet_node && k > ticks / 2) continue;
      const PositionSample s = SampleOf(sc.vehicles[i].id, i, k);
      if (stalled_until < s.t_tx && stalls(rng)) stalled_until = s.t_tx + stall(rng);
      last = std::max(last, std::max(stalled_until, s.t_tx) + latency(rng));
      arrivals.push_back({last, s, i});
    }
  }
  std::stable_sort(arrivals.begin(), arrivals.end(),
                   [](const Arrival& a, const Arrival& b) { return a.t < b.t; });
  if (feed.with_writers) {
    for (std::size_t i = 0; i < sc.vehicles.size(); ++i) relay.WriterMatched(WriterOfNode(i));
  }
  std::vector<Key> got;
  std::uniform_real_distribution<double> pick(0.0, 1.0);
  const auto take = [&](double t) {
    for (const auto& d : relay.TakeDue(t)) got.push_back(KeyOf(d.dst, d.sample, d.t_rx));
  };
  for (const Arrival& a : arrivals) {
    relay.Ingest(a.s, a.t, feed.with_writers ? WriterOfNode(a.node) : WriterId{});
    if (pick(rng) < 0.3) take(a.t);
  }
  take(arrivals.back().t);
  return got;
}

void ExpectSameAsReference(const std::string& preset, long ticks, const Feed& feed = Feed{}) {
  SCOPED_TRACE(preset);
  const Scenario sc = TestScenario();
  const channel::LinkProfile p = Preset(preset);
  std::unique_ptr<channel::Medium> ref_medium;
  std::vector<Key> want = Reference(p, sc, ticks, ref_medium);
  Relay relay(std::make_unique<MediumChannel>(p, sc));
  std::vector<Key> got = Emulated(relay, sc, ticks, feed);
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
  relay.WithChannel([&](const Channel& c) {
    const auto& m = dynamic_cast<const MediumChannel&>(c);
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

// A loaded machine: now and then a sender's samples reach the emulator up to 3 s (60 sample
// periods) late, in a burst. The medium waits for them, however long: still the same fates.
TEST(RelayMedium, SamplesSecondsLateUnderLoadStillTheSameFates) {
  Feed feed;
  feed.stall_s = 3.0;
  feed.with_writers = true;
  ExpectSameAsReference("medium_tdma_evologics", 2400, feed);
  feed.seed = 12;
  ExpectSameAsReference("medium_aloha_evologics", 2400, feed);
}

TEST(RelayMedium, StatsCountOutcomesPerListenedPair) {
  const Scenario sc = TestScenario();
  Relay relay(std::make_unique<MediumChannel>(Preset("medium_aloha_evologics"), sc));
  Feed feed;
  feed.seed = 5;
  Emulated(relay, sc, 2400, feed);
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

/// The latest t_rx of the frames of senders other than node `quiet` of the scenario.
double LastOthersDelivery(const Scenario& sc, const std::vector<Key>& got, std::size_t quiet) {
  double last_t_rx = 0.0;
  for (const Key& k : got) {
    if (std::get<0>(k) != sc.vehicles[quiet].id) last_t_rx = std::max(last_t_rx, std::get<3>(k));
  }
  return last_t_rx;
}

TEST(RelayMedium, AQuietNodeWithALiveWriterHoldsTheMedium) {
  const Scenario sc = TestScenario();
  Relay relay(std::make_unique<MediumChannel>(Preset("medium_tdma_evologics"), sc));
  // Vehicle 1 (the global leader) stops sending after 60 s, its writer still alive: nothing
  // after that is settled, so nothing after it is delivered, however late the clock.
  Feed feed;
  feed.seed = 3;
  feed.quiet_node = 0;
  feed.with_writers = true;
  std::vector<Key> got = Emulated(relay, sc, 2400, feed);
  EXPECT_LT(LastOthersDelivery(sc, got, 0), 61.0);
  EXPECT_GT(LastOthersDelivery(sc, got, 0), 55.0);
  EXPECT_EQ(relay.NextDeliveryTime(), kInf) << "only a sample or a lost writer wakes it";
  for (const auto& d : relay.TakeDue(1e6)) got.push_back(KeyOf(d.dst, d.sample, d.t_rx));
  EXPECT_LT(LastOthersDelivery(sc, got, 0), 61.0);
  // Its writer is lost (the agent exited or its lease ran out): the medium goes on without it.
  relay.WriterLost(WriterOfNode(0));
  EXPECT_LT(relay.NextDeliveryTime(), 61.0);
  for (const auto& d : relay.TakeDue(120.0)) got.push_back(KeyOf(d.dst, d.sample, d.t_rx));
  EXPECT_GT(LastOthersDelivery(sc, got, 0), 115.0);
  relay.WithChannel([](const Channel& c) {
    const auto& m = dynamic_cast<const MediumChannel&>(c);
    EXPECT_EQ(m.totals().nodes_let_go, 1U);
    EXPECT_EQ(m.totals().late_inputs, 0U);
  });
}

TEST(RelayMedium, ANodeNotHeardFromIsAwaitedWhileAWriterHasCarriedNothing) {
  const Scenario sc = TestScenario();
  MediumChannel m(Preset("medium_tdma_evologics"), sc);
  const std::size_t n = sc.vehicles.size();
  for (std::size_t i = 0; i < n; ++i) m.WriterMatched(WriterOfNode(i));
  // Every node but the last sends for 20 s: the last one's writer has carried nothing yet.
  for (long k = 0; k < 400; ++k) {
    for (std::size_t i = 0; i + 1 < n; ++i) {
      const PositionSample s = SampleOf(sc.vehicles[i].id, i, k);
      m.Submit(s, s.p_N, 0.0, WriterOfNode(i), nullptr);
    }
  }
  EXPECT_TRUE(m.TakeDue(30.0, nullptr).empty()) << "held before its first sample";
  // That writer goes away without a sample: the others' 20 s are settled.
  m.WriterLost(WriterOfNode(n - 1));
  EXPECT_FALSE(m.TakeDue(30.0, nullptr).empty());
  EXPECT_EQ(m.totals().nodes_let_go, 1U);
}

/// The deliveries of 40 s of every node's samples; node kMoved's estimate is off its true
/// position by `estimate_shift`, and its true position moved by `truth_shift` (it is 600 m east
/// of the first node, its frames reach its follower 300 m further east every cycle).
constexpr std::size_t kMoved = 2;
std::vector<Key> DeliveriesWith(const Vec3& estimate_shift, const Vec3& truth_shift) {
  const Scenario sc = TestScenario();
  MediumChannel m(Preset("medium_tdma_evologics"), sc);
  std::vector<Key> got;
  for (long k = 0; k < 800; ++k) {
    for (std::size_t i = 0; i < sc.vehicles.size(); ++i) {
      PositionSample s = SampleOf(sc.vehicles[i].id, i, k);
      if (i == kMoved) s.p_N += truth_shift;
      const Vec3 p_true = s.p_N;
      if (i == kMoved) s.p_N += estimate_shift;
      m.Submit(s, p_true, 0.0, WriterId{}, nullptr);
    }
  }
  for (const PositionDelivery& d : m.TakeDue(50.0, nullptr)) {
    got.push_back({d.sample.src, d.dst, d.sample.seq, d.t_rx});
  }
  return got;
}

TEST(RelayMedium, RangesWithTheTruePositionNotTheEstimate) {
  const std::vector<Key> truth = DeliveriesWith(Vec3::Zero(), Vec3::Zero());
  ASSERT_GT(truth.size(), 25U);
  // Its estimate 150 m off (navigation drift): the same frames arrive at the same times.
  EXPECT_EQ(DeliveriesWith(Vec3(150.0, 0.0, 0.0), Vec3::Zero()), truth);
  // The same estimates, node kMoved truly 150 m further east, closer to its follower: each
  // of its frames arrives there 0.1 s earlier.
  const int moved = TestScenario().vehicles[kMoved].id;
  std::map<std::tuple<int, int, std::uint32_t>, double> t_rx;
  for (const Key& k : truth)
    t_rx[{std::get<0>(k), std::get<1>(k), std::get<2>(k)}] = std::get<3>(k);
  int earlier = 0;
  int from_it = 0;
  for (const Key& k : DeliveriesWith(Vec3::Zero(), Vec3(150.0, 0.0, 0.0))) {
    if (std::get<0>(k) != moved) continue;
    ++from_it;
    const auto it = t_rx.find({std::get<0>(k), std::get<1>(k), std::get<2>(k)});
    if (it != t_rx.end() && std::get<3>(k) < it->second - 0.05) ++earlier;
  }
  EXPECT_GT(from_it, 5);
  EXPECT_EQ(earlier, from_it) << "every frame of the moved vehicle ranged from where it truly is";
}

TEST(RelayMedium, RefusesAProfileThatDoesNotFit) {
  const Scenario sc = TestScenario();
  MediumChannel m(Preset("medium_tdma_evologics"), sc);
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
