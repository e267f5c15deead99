// The shared medium, distributed against in-process: same scenario, same TDMA profile, same
// seed, and every emission gets the same fate at every receiver, carrying the same sample.
// Real processes over shared-memory DDS on a private domain (`auvsim run --event-log`); the
// in-process side is auvsim::Engine with the medium's records on.
//
// Why exact. Under TDMA a node transmits at its slot starts (the schedule locked to the run's
// epoch) the newest sample stamped at or before the slot start; the fate at each receiver
// follows from the geometry (ranges of a few metres here: no collision, no range loss) and a
// keyed draw per (pair, emission) for the 30 % loss on top. The vehicles navigate by dead
// reckoning, so what they send (their estimates) drifts from where they are (up to 9 m between
// two vehicles here): both engines range with the true positions (the emulator gets them with
// each position_tx sample and never relays them). Each distributed delivery's propagation time
// is checked against the true range in the run's own recording (within 0.15 m measured, 0.5 m
// allowed; an emulator that ranged with the estimates was off by up to 9.2 m at 36 of 74).
// Arrival times of samples at the emulator do not enter: the emulator offers each sample at its
// own stamp and advances the medium only as far as every node's newest sample is known
// (common/channel/medium_channel.hpp), and the engine offers at the same stamps in the same order
// (Medium::SettledBefore); an agent that misses deadlines on a loaded machine still sends every
// sample, late, with its own stamp (agents/agent_node.cpp), and the emulator waits for it as long
// as that agent's writer is alive. Slot starts that fall on a sample stamp (every 2.5 s here) are
// where an engine that offered a sample before the events just ahead of it would carry a different
// sample.
//
// The counts (medium_stats -> recording -> summary.json "medium") add up on the distributed
// run: per emission one fate at each of the 5 others, per vehicle the sums over the pairs into
// it, deliveries = from the leader + overheard; and they are the event log's, fate by fate.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "common/channel/channel_link.hpp"
#include "common/channel/medium.hpp"
#include "common/config/config.hpp"
#include "common/engine/engine.hpp"
#include "recording/recording.hpp"
#include "tests/integration/run_test_support.hpp"

namespace fs = std::filesystem;

namespace {

constexpr char kScenario[] = AUVSIM_SOURCE_DIR "/tests/data/prism_forward_20hz.yaml";
constexpr char kProfile[] = AUVSIM_SOURCE_DIR "/tests/data/profiles/medium_tdma_loss30.yaml";
constexpr double kDuration = 100.0;
// Emissions after this are left out: the distributed run may stop before their fates.
constexpr double kCompareUntil = kDuration - 3.0;
// A delivered frame's propagation time gives the range the emulator used. Against the two
// vehicles' recorded true positions at the emission, it may differ by their motion since their
// latest samples (50 ms at 20 Hz, about 1 m/s each) and the recording's interpolation (10 Hz).
constexpr double kRangeTolerance = 0.5;  // m

struct Fate {
  std::string reason;  // "" delivered to a listener, else the outcome or "overheard"
  double t_tx = 0.0;   // the sample carried
  double t_emit = 0.0;
};
using Key = std::tuple<int, int, std::uint32_t>;  // src, dst, seq carried

std::vector<auvsim::LinkEvent> ReadLinkEventsAll(const fs::path& dir) {
  return auvsim::ReadLinkEvents((dir / "recording.sqlite").string());
}

std::uint64_t CountOf(const std::map<std::string, std::uint64_t>& m, const std::string& k) {
  const auto it = m.find(k);
  return it == m.end() ? 0 : it->second;
}

/// The distributed run's medium counts: in summary.json as in the recording, adding up, and
/// equal to the event log's fates (a delivered frame is logged once handed over: at most one
/// per pair may be decided but not handed over when the emulator stops).
void CheckCounts(const fs::path& dir, const std::vector<auvsim::LinkEvent>& log) {
  const auvsim::MediumRecord rec =
      auvsim::ReadRecording((dir / "recording.sqlite").string()).medium.medium;
  ASSERT_TRUE(rec.present) << "no medium_stats recorded";
  ASSERT_EQ(rec.nodes.size(), 6U);
  const std::vector<std::string> problems = auvsim::MediumCountProblems(rec, 2);
  for (const std::string& p : problems) ADD_FAILURE() << p;
  const nlohmann::json summary =
      nlohmann::json::parse(auvsim::test::Slurp((dir / "summary.json").string()));
  const nlohmann::json& m = summary.at("medium");
  ASSERT_EQ(m.at("nodes").size(), rec.nodes.size());
  ASSERT_EQ(m.at("pairs").size(), rec.pairs.size());
  std::map<std::pair<int, int>, std::map<std::string, std::uint64_t>> logged;
  for (const auvsim::LinkEvent& e : log) {
    ++logged[{e.src, e.dst}][e.reason.empty() ? "delivered" : e.reason];
  }
  std::map<std::string, std::uint64_t> total;
  for (std::size_t i = 0; i < rec.pairs.size(); ++i) {
    const auvsim::MediumPairRecord& p = rec.pairs[i];
    SCOPED_TRACE(std::to_string(p.src) + "->" + std::to_string(p.dst));
    EXPECT_EQ(m.at("pairs")[i].at("outcomes").get<decltype(p.outcomes)>(), p.outcomes);
    std::map<std::string, std::uint64_t>& l = logged[{p.src, p.dst}];
    for (const auto& [o, n] : p.outcomes) {
      total[o] += n;
      if (o == "delivered" && p.listened) {
        EXPECT_LE(CountOf(l, "delivered"), n);
        EXPECT_LE(n, CountOf(l, "delivered") + 1);
      } else {
        EXPECT_EQ(CountOf(l, o == "delivered" ? "overheard" : o), n) << o;
      }
    }
  }
  for (std::size_t i = 0; i < rec.nodes.size(); ++i) {
    const auvsim::MediumNodeRecord& n = rec.nodes[i];
    EXPECT_EQ(m.at("nodes")[i].at("overheard").get<std::uint64_t>(), n.overheard);
    std::printf(
        "vehicle %d: emissions %llu, no_fit %llu, delivered %llu (overheard %llu), "
        "link_loss %llu, collision %llu, half_duplex %llu\n",
        n.id, static_cast<unsigned long long>(CountOf(n.sender, "emissions")),
        static_cast<unsigned long long>(CountOf(n.sender, "no_fit")),
        static_cast<unsigned long long>(CountOf(n.received, "delivered")),
        static_cast<unsigned long long>(n.overheard),
        static_cast<unsigned long long>(CountOf(n.received, "link_loss")),
        static_cast<unsigned long long>(CountOf(n.received, "collision")),
        static_cast<unsigned long long>(CountOf(n.received, "half_duplex")));
  }
  for (const auto& [o, n] : total) {
    std::printf("summary.json medium, all pairs: %-12s %llu\n", o.c_str(),
                static_cast<unsigned long long>(n));
  }
}

/// Vehicle `id`'s recorded true position and estimate at t, linearly interpolated (none
/// outside the recording).
std::optional<std::pair<auvsim::Vec3, auvsim::Vec3>> TrackAt(
    const std::map<int, std::vector<auvsim::VehicleTruth>>& tracks, int id, double t) {
  const auto it = tracks.find(id);
  if (it == tracks.end()) return std::nullopt;
  const std::vector<auvsim::VehicleTruth>& v = it->second;
  const auto hi = std::lower_bound(v.begin(), v.end(), t,
                                   [](const auvsim::VehicleTruth& a, double x) { return a.t < x; });
  if (hi == v.begin() || hi == v.end()) return std::nullopt;
  const auvsim::VehicleTruth& a = *(hi - 1);
  const double w = (t - a.t) / (hi->t - a.t);
  const auvsim::Vec3 p = (1.0 - w) * a.eta.head<3>() + w * hi->eta.head<3>();
  return std::make_pair(p, ((1.0 - w) * a.p_estimate + w * hi->p_estimate).eval());
}

/// The distributed medium ranged with the true positions: each delivered frame's propagation
/// time (t_rx - t_emit - airtime - latency) is the true range between the two vehicles (the
/// recording's truth at the emission), not the range between their drifting estimates.
void CheckRangesAreTrue(const fs::path& dir, const std::vector<auvsim::LinkEvent>& log,
                        const auvsim::channel::Medium& medium) {
  std::map<int, std::vector<auvsim::VehicleTruth>> tracks;
  for (const auvsim::VehicleTruth& v :
       auvsim::ReadRecording((dir / "recording.sqlite").string()).truth) {
    tracks[v.id].push_back(v);  // ordered by t
  }
  const auvsim::channel::LinkProfile& p = medium.profile();
  double worst = 0.0;
  double drift = 0.0;  // the largest |estimated range - true range| at a delivery
  int checked = 0;
  for (const auvsim::LinkEvent& e : log) {
    if (e.fate != auvsim::LinkEvent::Fate::kDelivered) continue;
    const auto a = TrackAt(tracks, e.src, e.t_in);
    const auto b = TrackAt(tracks, e.dst, e.t_in);
    if (!a || !b) continue;
    const double used = (e.t_rx - e.t_in - medium.airtime_s() - p.latency_s) * p.sound_speed_mps;
    const double truth = (a->first - b->first).norm();
    EXPECT_NEAR(used, truth, kRangeTolerance)
        << e.src << "->" << e.dst << " seq " << e.seq << " emitted at " << e.t_in;
    worst = std::max(worst, std::abs(used - truth));
    drift = std::max(drift, std::abs((a->second - b->second).norm() - truth));
    ++checked;
  }
  std::printf(
      "%d deliveries: range used - true range at most %.3f m; the estimates' range was "
      "up to %.2f m off\n",
      checked, worst, drift);
  EXPECT_GT(checked, 40);
  EXPECT_GT(drift, 4.0 * kRangeTolerance) << "the estimates drift enough to tell";
}

/// The fates of the in-process medium's emissions before kCompareUntil (`engine` has run).
void InProcessFates(auvsim::Engine& engine, std::map<Key, Fate>& want) {
  for (const auvsim::channel::ArrivalRecord& r : engine.medium()->TakeRecords()) {
    if (r.t_emit >= kCompareUntil) continue;
    std::string reason;
    if (r.outcome != auvsim::channel::Outcome::kDelivered) {
      reason = std::string(auvsim::channel::OutcomeName(r.outcome));
    } else if (!r.wanted) {
      reason = "overheard";
    }
    ASSERT_TRUE(want.emplace(Key{r.src, r.dst, r.sample.seq}, Fate{reason, r.sample.t_tx, r.t_emit})
                    .second);
  }
}

/// The fates in the distributed run's event log before kCompareUntil, each logged once.
void LoggedFates(const fs::path& dir, std::map<Key, Fate>& got) {
  for (const auvsim::LinkEvent& e : auvsim::ReadLinkEvents((dir / "recording.sqlite").string())) {
    if (e.t_in >= kCompareUntil) continue;
    ASSERT_NE(e.fate, auvsim::LinkEvent::Fate::kDuplicate);
    ASSERT_TRUE(got.emplace(Key{e.src, e.dst, e.seq}, Fate{e.reason, e.t_tx, e.t_in}).second)
        << e.src << "->" << e.dst << " seq " << e.seq << " logged twice";
  }
}

/// Every in-process emission has the same fate, sample and slot in the event log; counts
/// (and prints) them by fate into `by_reason`.
void CompareFates(const std::map<Key, Fate>& want, const std::map<Key, Fate>& got,
                  std::map<std::string, int>& by_reason) {
  // 6 vehicles x one 0.83 s slot each per 5 s cycle, 5 receivers per emission.
  const std::size_t emissions = 6 * static_cast<std::size_t>(std::ceil(kCompareUntil / 5.0));
  EXPECT_NEAR(static_cast<double>(want.size()), 5.0 * emissions, 30.0);
  ASSERT_EQ(got.size(), want.size());
  for (const auto& [key, w] : want) {
    const auto [src, dst, seq] = key;
    SCOPED_TRACE(std::to_string(src) + "->" + std::to_string(dst) + " seq " + std::to_string(seq));
    const auto it = got.find(key);
    ASSERT_NE(it, got.end()) << "emitted at " << w.t_emit << " in-process, not in the event log";
    EXPECT_EQ(it->second.reason, w.reason);
    EXPECT_EQ(it->second.t_tx, w.t_tx);
    EXPECT_NEAR(it->second.t_emit, w.t_emit, 1e-9) << "the same slot";
    ++by_reason[w.reason];
  }
  for (const auto& [reason, n] : by_reason) {
    std::printf("fate %-10s %d\n", reason.empty() ? "delivered" : reason.c_str(), n);
  }
}

/// How loaded the machine was: agents' missed deadlines (their samples then go out late,
/// stamped with their own times, and the emulator waits for them).
void PrintOverruns(const fs::path& dir, const auvsim::Scenario& sc) {
  long overruns = 0;
  for (const auto& v : sc.vehicles) {
    const fs::path stats = dir / "logs" / ("agent_" + std::to_string(v.id) + "_stats.json");
    overruns += nlohmann::json::parse(auvsim::test::Slurp(stats.string())).value("overruns", 0L);
  }
  std::printf("agents' overruns (missed 10 ms wall deadlines): %ld\n", overruns);
}

TEST(RunMediumAgreement, TdmaSameSeedSameFatesInProcessAndDistributed) {
  const fs::path dir = auvsim::test::FreshRunDir("medium_agreement_test");
  // Dead reckoning without fixes: the estimates drift by metres over the run.
  auvsim::Scenario sc = auvsim::LoadScenario(kScenario);
  sc.navigation.model = auvsim::NavigationSpec::Model::kDeadReckoning;
  sc.navigation.bias_sigma_mps = 0.05;
  sc.navigation.noise_mps_rthz = 0.01;
  const std::string scenario = dir.string() + ".yaml";
  {
    std::ofstream f(scenario);
    f << auvsim::DumpScenario(sc);
  }
  ASSERT_NO_FATAL_FAILURE(auvsim::test::RunWithEventLog(dir, scenario, kProfile, kDuration));

  // In-process, same scenario, profile and seed.
  sc.duration_s = kDuration;
  sc.communication.link_profile = kProfile;
  auvsim::EngineOptions eo;
  eo.profile = auvsim::ResolveScenarioChannel(sc);  // the engine reads no files
  auvsim::Engine engine(sc, eo);
  ASSERT_NE(engine.medium(), nullptr);
  engine.medium()->EnableRecords();
  engine.Run();
  std::map<Key, Fate> want;
  ASSERT_NO_FATAL_FAILURE(InProcessFates(engine, want));
  std::map<Key, Fate> got;
  ASSERT_NO_FATAL_FAILURE(LoggedFates(dir, got));

  std::map<std::string, int> by_reason;
  ASSERT_NO_FATAL_FAILURE(CompareFates(want, got, by_reason));
  PrintOverruns(dir, sc);
  // Every kind of fate this profile gives happened: deliveries, losses on top, overhearing.
  EXPECT_GT(by_reason[""], 40);
  EXPECT_GT(by_reason["link_loss"], 40);
  EXPECT_GT(by_reason["overheard"], 150);

  const std::vector<auvsim::LinkEvent> log = ReadLinkEventsAll(dir);
  CheckCounts(dir, log);
  CheckRangesAreTrue(dir, log, engine.medium()->medium());

  fs::remove_all(dir);
  fs::remove(scenario);
}

}  // namespace
