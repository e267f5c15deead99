// A distributed run and the in-process engine, same scenario, same degraded link profile, same
// seed: the same samples are lost, and the formation comes out the same. Real processes over
// shared-memory DDS on a private domain; the in-process side is auvsim::Engine.
//
// Why these tolerances. The profile (tests/data/profiles/loss30_jitter.yaml: 30 % Bernoulli
// loss, 2 % corruption, normal jitter, no capacity limit, no range terms) decides each fate
// from the link's seeded stream in sequence order only, so both runs must drop exactly the
// same sequence numbers: that is checked exactly. What remains different is timing: in the
// engine a sample is handed over at the first 10 ms step at or after its delivery time, in
// the distributed run at that time plus the emulator's scheduling lateness, and the agents'
// ticks are not phase-locked to the exchange. That is the ideal-link situation of
// run_launcher_test (measured differences of a few millimetres, 3 cm allowed) plus the
// jitter, which moves deliveries by up to one tick either way. So: pair RMS within 3 cm.
// (Measured: distributed pair RMS 7-8 mm above the engine's, 1.03 m against 1.02 m. The
// pair-error time series themselves differ by 1.2-3.5 cm RMS between the two, about as
// much as between two in-process seeds (2.8-4.7 cm): at this loss rate the timing noise of
// the distributed exchange moves the error as much as losing other samples does, so the
// series cannot tell realisations apart; the sequence of fates above can, exactly.)
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "common/channel/channel_link.hpp"
#include "common/channel/link_profile.hpp"
#include "common/channel/link_schedule.hpp"
#include "common/config/config.hpp"
#include "common/engine/engine.hpp"
#include "common/experiments/metrics.hpp"
#include "recording/recording.hpp"
#include "tests/integration/run_test_support.hpp"

namespace fs = std::filesystem;

namespace {

constexpr char kScenario[] = AUVSIM_SOURCE_DIR "/tests/data/prism_forward_20hz.yaml";
constexpr char kProfile[] = AUVSIM_SOURCE_DIR "/tests/data/profiles/loss30_jitter.yaml";
constexpr double kDuration = 100.0;

auvsim::Scenario Degraded(std::uint64_t seed) {
  auvsim::Scenario sc = auvsim::LoadScenario(kScenario);
  sc.duration_s = kDuration;
  sc.seed = seed;
  sc.communication.link_profile = kProfile;
  return sc;
}

TEST(RunAgreement, DegradedProfileSameSeedSameFatesSameFormation) {
  const fs::path dir = auvsim::test::FreshRunDir("agreement_test");
  ASSERT_NO_FATAL_FAILURE(auvsim::test::RunWithEventLog(dir, kScenario, kProfile, kDuration));

  const auvsim::Scenario sc = Degraded(1);
  const std::string db = (dir / "recording.sqlite").string();
  const auvsim::RunRecord dist = auvsim::ToRunRecord(auvsim::ReadRecording(db), sc, sc.record_hz);
  const std::vector<auvsim::LinkEvent> events = auvsim::ReadLinkEvents(db);
  auvsim::EngineOptions eo;
  eo.profile = auvsim::ResolveScenarioChannel(sc);  // the engine reads no files
  const auvsim::RunRecord ref = auvsim::Engine(sc, eo).Run();

  // 1. The same samples are lost: replay each link's channel (seeded as both runs seed it)
  // over the sequence numbers the distributed run decided on.
  const auvsim::channel::LinkProfile profile = auvsim::channel::LoadLinkProfile(kProfile);
  for (const auvsim::LinkKey& l : auvsim::ScenarioLinks(sc)) {
    SCOPED_TRACE("link " + std::to_string(l.src) + "->" + std::to_string(l.dst));
    std::set<std::uint32_t> dropped, decided;
    for (const auto& e : events) {
      if (e.src != l.src || e.dst != l.dst || e.fate == auvsim::LinkEvent::Fate::kDuplicate) {
        continue;
      }
      decided.insert(e.seq);
      if (e.fate == auvsim::LinkEvent::Fate::kDropped) dropped.insert(e.seq);
    }
    ASSERT_GT(decided.size(), 1900U);
    const std::uint32_t last = *decided.rbegin();
    const auvsim::LinkRecord* engine_link = nullptr;
    for (const auto& lr : ref.links) {
      if (lr.src == l.src && lr.dst == l.dst) engine_link = &lr;
    }
    ASSERT_NE(engine_link, nullptr);
    // One replay over the longer of the two runs' sequences; each run is judged on its prefix.
    const auto engine_sent = static_cast<std::uint32_t>(engine_link->counters.sent);
    auvsim::ChannelLink replay(profile, sc.seed, l.src, l.dst);
    std::set<std::uint32_t> want;   // replay drops among the distributed run's samples
    std::uint64_t want_engine = 0;  // replay drops among the engine's samples
    for (std::uint32_t seq = 1; seq <= std::max(last, engine_sent); ++seq) {
      auvsim::PositionSample s;
      s.src = l.src;
      s.seq = seq;
      s.t_tx = 0.05 * seq;
      if (replay.Send(s, s.t_tx, 0.0).delivered()) continue;
      if (seq <= last) want.insert(seq);
      if (seq <= engine_sent) ++want_engine;
    }
    EXPECT_EQ(dropped, want) << dropped.size() << " dropped in the distributed run, " << want.size()
                             << " in the replay";
    EXPECT_NEAR(static_cast<double>(want.size()) / last, 0.3 + 0.7 * 0.02, 0.05);
    // ... and the engine, over its own samples, dropped what the replay drops.
    EXPECT_EQ(engine_link->counters.dropped, want_engine);
  }

  // 2. Formation RMS per pair within 3 cm.
  const auvsim::RunMetrics md = auvsim::ComputeMetrics(sc, dist);
  const auvsim::RunMetrics mr = auvsim::ComputeMetrics(sc, ref);
  ASSERT_EQ(md.vehicles.size(), mr.vehicles.size());
  for (std::size_t i = 0; i < md.vehicles.size(); ++i) {
    if (!md.vehicles[i].leader) continue;
    EXPECT_NEAR(md.vehicles[i].tracking.rms, mr.vehicles[i].tracking.rms, 0.03)
        << "follower " << md.vehicles[i].id;
    std::printf("follower %d: pair RMS distributed %.4f m, in-process %.4f m\n", md.vehicles[i].id,
                md.vehicles[i].tracking.rms, mr.vehicles[i].tracking.rms);
  }

  fs::remove_all(dir);
}

}  // namespace
