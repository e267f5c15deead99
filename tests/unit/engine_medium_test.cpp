// The in-process engine on the shared medium (common/engine/engine.cpp,
// common/channel/channel_link.hpp): the paper's formation on a TDMA preset gets one leader frame
// per cycle, the fates are the same for the same seed, and live changes (a blackout on one link, a
// MAC switch, a refused profile) act on the running medium.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "common/channel/channel_link.hpp"
#include "common/channel/link_profile.hpp"
#include "common/channel/link_schedule.hpp"
#include "common/config/config.hpp"
#include "common/engine/engine.hpp"
#include "common/experiments/metrics.hpp"
#include "common/experiments/run_output.hpp"

namespace auvsim {
namespace {

const std::string kRoot = AUVSIM_SOURCE_DIR;

Scenario Paper(double duration_s) {
  Scenario sc = LoadScenario(kRoot + "/deploy/scenarios/paper_prism.yaml");
  sc.communication.mode = CommunicationSpec::Mode::kSampled;
  sc.communication.rate_hz = 10.0;
  sc.duration_s = duration_s;
  return sc;
}

channel::LinkProfile Preset(const std::string& name) {
  return channel::LoadLinkProfile(kRoot + "/deploy/profiles/" + name + ".yaml");
}

RunRecord RunWith(const Scenario& sc, const channel::LinkProfile& profile, bool record = false) {
  EngineOptions eo;
  eo.profile = profile;
  eo.record = record;  // summary.json's simulated time and intervals need the record
  Engine engine(sc, eo);
  return engine.Run();
}

const LinkRecord& LinkOf(const RunRecord& rec, int src, int dst) {
  for (const LinkRecord& l : rec.links) {
    if (l.src == src && l.dst == dst) return l;
  }
  throw std::runtime_error("no link");
}

TEST(EngineMedium, TdmaGivesEachFollowerOneFramePerCycle) {
  const Scenario sc = Paper(100.0);
  const RunRecord rec = RunWith(sc, Preset("medium_tdma_evologics"));
  ASSERT_TRUE(rec.medium.present);
  EXPECT_EQ(rec.medium.mac, "tdma");
  const double cycle = 6 * (0.5 + 500.0 / 1500.0);  // one slot per vehicle: 5.0 s
  EXPECT_NEAR(rec.medium.cycle_s, cycle, 1e-12);
  for (const LinkRecord& l : rec.links) {
    // Vehicle k's slot starts at (k - 1) x 0.833 s in each 5 s cycle: 20 frames in 100 s, all
    // decoded (the formation spans ~30 m: no collision, no noise loss at 180 dB).
    EXPECT_EQ(l.counters.sent, 20U) << l.src << "-" << l.dst;
    EXPECT_GE(l.counters.delivered, 19U) << l.src << "-" << l.dst;
    EXPECT_EQ(l.counters.dropped, 0U) << l.src << "-" << l.dst;
    // Delay = wait for the slot (< 0.1 s sample period) + 0.5 s airtime + 50 ms latency.
    EXPECT_LT(l.counters.delay_max_s, 0.5 + 0.05 + 0.1 + 0.02 + 1e-9);
  }
  ASSERT_EQ(rec.medium.nodes.size(), 6U);
  for (const MediumNodeRecord& n : rec.medium.nodes) {
    EXPECT_EQ(n.sender.at("emissions"), 20U);
    EXPECT_EQ(n.received.at("collision"), 0U);
    // Every decoded frame not from its leader is overheard (the leader listens to nobody).
    const std::uint64_t from_leader =
        n.id == 1 ? 0U : LinkOf(rec, n.id - 1, n.id).counters.delivered;
    EXPECT_EQ(n.overheard + from_leader, n.received.at("delivered"));
  }
}

TEST(EngineMedium, SummaryJsonCountsOutcomesPerPairAndNode) {
  const Scenario sc = Paper(30.0);
  const RunRecord rec = RunWith(sc, Preset("medium_tdma_evologics"), true);
  const std::string path =
      (std::filesystem::temp_directory_path() / "engine_medium_summary.json").string();
  const nlohmann::json j =
      nlohmann::json::parse(WriteSummaryJson(path, sc, rec, ComputeMetrics(sc, rec)));
  std::filesystem::remove(path);
  const nlohmann::json& m = j.at("medium");
  EXPECT_EQ(m.at("mac"), "tdma");
  EXPECT_EQ(m.at("nodes").size(), 6U);
  EXPECT_EQ(m.at("nodes")[0].at("sender").at("emissions"), 6U);  // 30 s / 5 s cycle
  EXPECT_DOUBLE_EQ(m.at("nodes")[0].at("sender").at("airtime_s"), 3.0);
  // Every ordered pair heard something: 30 pairs, 5 of them listened (leader -> follower).
  EXPECT_EQ(m.at("pairs").size(), 30U);
  int listened = 0;
  for (const auto& p : m.at("pairs")) {
    if (!p.at("listened")) continue;
    ++listened;
    EXPECT_NEAR(p.at("update_interval_s").get<double>(), 5.0, 1.0);
    EXPECT_EQ(p.at("outcomes").at("collision"), 0U);
  }
  EXPECT_EQ(listened, 5);
  EXPECT_EQ(j.at("links")[0].at("dropped_by_reason").count("half_duplex"), 1U);
}

TEST(EngineMedium, SameSeedSameFatesAndStates) {
  Scenario sc = Paper(60.0);
  const channel::LinkProfile p = Preset("medium_aloha_evologics");
  const RunRecord a = RunWith(sc, p);
  const RunRecord b = RunWith(sc, p);
  ASSERT_EQ(a.medium.pairs.size(), b.medium.pairs.size());
  for (std::size_t i = 0; i < a.medium.pairs.size(); ++i) {
    EXPECT_EQ(a.medium.pairs[i].outcomes, b.medium.pairs[i].outcomes);
  }
  std::uint64_t collisions = 0;
  for (const MediumNodeRecord& n : a.medium.nodes) collisions += n.received.at("collision");
  EXPECT_GT(collisions, 0U);  // ALOHA among 6 vehicles does collide
  sc.seed = 2;
  const RunRecord c = RunWith(sc, p);
  bool differ = false;
  for (std::size_t i = 0; i < a.medium.pairs.size() && i < c.medium.pairs.size(); ++i) {
    differ = differ || a.medium.pairs[i].outcomes != c.medium.pairs[i].outcomes;
  }
  EXPECT_TRUE(differ);
}

LinkScheduleEntry Entry(double at, std::optional<double> duration, const std::string& links,
                        const channel::LinkProfile& p) {
  LinkScheduleEntry e;
  e.at_s = at;
  e.duration_s = duration;
  e.links = links;
  e.profile_yaml = channel::LinkProfileToYaml(p);
  return e;
}

TEST(EngineMedium, LiveBlackoutOnOneLinkMacSwitchAndRefusedChange) {
  Scenario sc = Paper(60.0);
  const channel::LinkProfile tdma = Preset("medium_tdma_evologics");
  channel::LinkProfile bad = channel::ParseLinkProfile(
      channel::LinkProfileToYaml(tdma) + "  slots:\n    - {owner: 9, length_s: 1}\n", "bad.yaml");
  sc.link_schedule.push_back(Entry(10.0, 20.0, "1-2", Preset("blackout")));
  sc.link_schedule.push_back(Entry(35.0, std::nullopt, "all", bad));
  sc.link_schedule.push_back(Entry(40.0, std::nullopt, "all", Preset("medium_csma_evologics")));
  const RunRecord rec = RunWith(sc, tdma);
  // 20 s of blackout on 1-2 = 4 cycles of frames lost on top of the medium; 2-3 untouched.
  const auto& l12 = LinkOf(rec, 1, 2);
  EXPECT_EQ(l12.counters.dropped_by_reason.at("link_loss"), 4U);
  EXPECT_EQ(LinkOf(rec, 2, 3).counters.dropped_by_reason.at("link_loss"), 0U);
  int refused = 0;
  for (const RunEvent& e : rec.events) {
    if (e.kind != "link_profile_refused") continue;
    ++refused;
    EXPECT_NE(e.text.find("slot owner 9 is not a vehicle"), std::string::npos) << e.text;
  }
  EXPECT_EQ(refused, 5);              // one per link of the "all" selection
  EXPECT_EQ(rec.medium.mac, "csma");  // the later switch went through
  // After the refusal (35-40 s) TDMA kept running: every vehicle still sent once per cycle.
  for (const MediumNodeRecord& n : rec.medium.nodes) EXPECT_GE(n.sender.at("emissions"), 8U);
}

std::string Lines(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& x : v) s += x + "\n";
  return s;
}

// The counts add up, on MACs that collide (ALOHA), back off (CSMA) and take turns (TDMA):
// every emission gets one fate at each of the N - 1 other vehicles (all but a sender's last
// frames, which may still be arriving when the run ends), a vehicle's arrivals by outcome are
// the sums over the pairs into it, and its decoded frames are those from its leader plus the
// overheard ones.
TEST(EngineMedium, CountsAddUpPerEmissionPerNodeAndPair) {
  for (const char* preset :
       {"medium_aloha_evologics", "medium_csma_evologics", "medium_tdma_evologics"}) {
    SCOPED_TRACE(preset);
    EngineOptions eo;
    eo.profile = Preset(preset);
    Engine engine(Paper(60.0), eo);
    ASSERT_NE(engine.medium(), nullptr);
    engine.medium()->EnableRecords();
    engine.Run();
    const MediumRecord rec = engine.medium()->Record();
    const std::size_t n = rec.nodes.size();
    ASSERT_EQ(n, 6U);
    EXPECT_EQ(MediumCountProblems(rec, 2), std::vector<std::string>{})
        << Lines(MediumCountProblems(rec, 2));
    std::map<std::pair<int, std::uint64_t>, std::set<int>> receivers;  // (src, emission)
    std::map<std::string, std::uint64_t> by_outcome;
    for (const channel::ArrivalRecord& r : engine.medium()->TakeRecords()) {
      const std::pair<int, std::uint64_t> key(r.src, r.emission);
      EXPECT_TRUE(receivers[key].insert(r.dst).second) << "fated twice";
      EXPECT_NE(r.src, r.dst);
      ++by_outcome[std::string(channel::OutcomeName(r.outcome))];
    }
    for (const MediumNodeRecord& node : rec.nodes) {
      const std::uint64_t emissions = node.sender.at("emissions");
      ASSERT_GT(emissions, 5U);
      for (std::uint64_t e = 1; e + 2 <= emissions; ++e) {
        const std::pair<int, std::uint64_t> key(node.id, e);
        EXPECT_EQ(receivers[key].size(), n - 1) << "vehicle " << node.id << " #" << e;
      }
      for (const auto& [o, count] : node.received) by_outcome[o + " (nodes)"] += count;
    }
    // The records, the pairs and the nodes count the same fates.
    for (const auto& [o, count] : by_outcome) {
      if (o.find(" (nodes)") != std::string::npos) continue;
      EXPECT_EQ(by_outcome[o + " (nodes)"], count) << o;
    }
    if (std::string(preset) == "medium_aloha_evologics") {
      EXPECT_GT(by_outcome["collision"], 0U);
    }
  }
}

TEST(EngineMedium, CountProblemsNameWhatDoesNotAddUp) {
  EngineOptions eo;
  eo.profile = Preset("medium_tdma_evologics");
  Engine engine(Paper(30.0), eo);
  engine.Run();
  const MediumRecord good = engine.medium()->Record();
  ASSERT_TRUE(MediumCountProblems(good, 2).empty()) << Lines(MediumCountProblems(good, 2));
  const auto only = [](const MediumRecord& r) {
    const std::vector<std::string> p = MediumCountProblems(r, 2);
    if (p.size() == 1) return p[0];
    std::string all = std::to_string(p.size());
    all += " problems: ";
    all += Lines(p);
    return all;
  };
  MediumRecord r = good;
  ++r.nodes[2].overheard;  // vehicle 3
  EXPECT_NE(only(r).find("vehicle 3: overheard"), std::string::npos) << only(r);
  r = good;
  r.nodes[1].received["noise"] += 1;  // vehicle 2
  EXPECT_NE(only(r).find("vehicle 2: received noise 1, but the pairs into it sum to 0"),
            std::string::npos)
      << only(r);
  r = good;
  r.nodes[0].sender["emissions"] += 3;  // 3 frames no receiver heard
  EXPECT_NE(only(r).find("vehicle 1: "), std::string::npos) << only(r);
  EXPECT_NE(only(r).find("fates at the receivers"), std::string::npos) << only(r);
}

// A live noise change (`auvsim link set --noise-offset-db`) changes the noise, not the MAC:
// TDMA goes on sending every cycle; 100 dB more noise loses every frame as out of range.
TEST(EngineMedium, LiveNoiseOffsetChangesOnlyTheNoise) {
  Scenario sc = Paper(60.0);
  const channel::LinkProfile tdma = Preset("medium_tdma_evologics");
  const channel::LinkProfile noisy = WithNoiseOffset(tdma, "100", "--noise-offset-db");
  EXPECT_EQ(noisy.name, "medium_tdma_evologics_noise100dB");
  // At 32.3 s: vehicle k's slot starts at 5 m + (k - 1) x 0.833 s, its 0.5 s frame heard
  // over metres; vehicles 1-3 have sent 7 frames by then, the others 6 (39 of 72 frames).
  sc.link_schedule.push_back(Entry(32.3, std::nullopt, "all", noisy));
  const RunRecord rec = RunWith(sc, tdma);
  EXPECT_EQ(rec.medium.profile, "medium_tdma_evologics_noise100dB");
  std::uint64_t delivered = 0, out_of_range = 0, others = 0;
  for (const MediumNodeRecord& n : rec.medium.nodes) {
    EXPECT_EQ(n.sender.at("emissions"), 12U) << n.id;  // 60 s / 5 s cycle, unbroken
    delivered += n.received.at("delivered");
    out_of_range += n.received.at("out_of_range");
    for (const auto& [o, count] : n.received) {
      if (o != "delivered" && o != "out_of_range") others += count;
    }
  }
  EXPECT_EQ(delivered, 5U * 39U);  // each frame before, at the 5 others
  EXPECT_EQ(out_of_range, 5U * (72U - 39U));
  EXPECT_EQ(others, 0U);
}

TEST(EngineMedium, SlotOwnerThatIsNoVehicleIsRefusedBeforeTheRun) {
  const channel::LinkProfile tdma = Preset("medium_tdma_evologics");
  const channel::LinkProfile bad = channel::ParseLinkProfile(
      channel::LinkProfileToYaml(tdma) + "  slots:\n    - {owner: 9, length_s: 1}\n", "bad.yaml");
  EngineOptions eo;
  eo.profile = bad;
  try {
    Engine engine(Paper(10.0), eo);
    FAIL() << "accepted";
  } catch (const channel::ProfileError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.yaml:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("mac.slots[0].owner"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace auvsim
