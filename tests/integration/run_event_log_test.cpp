// `auvsim run --event-log`: the per-sample event log in recording.sqlite, end to end with real
// processes (agents, link emulator, monitor) over shared-memory DDS on a private domain. Every
// sample of every link is in it once with its fate, and it agrees with the final link counters.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "recording/recording.hpp"
#include "tests/integration/run_test_support.hpp"

namespace fs = std::filesystem;

namespace {

TEST(RunEventLog, EverySampleOfEveryLinkIsRecordedWithItsFate) {
  const fs::path dir = auvsim::test::FreshRunDir("event_log_test");
  const std::string out = dir.string() + ".out";
  const pid_t pid = auvsim::test::StartAuvsim(
      {"run", AUVSIM_SOURCE_DIR "/tests/data/prism_forward_20hz.yaml", "--profile",
       AUVSIM_SOURCE_DIR "/tests/data/profiles/event_mix.yaml", "--time-scale", "5", "--duration",
       "60", "--event-log", "-q", "--out", dir.string(), auvsim::test::kTimeScaledInsecure},
      out);
  const int rc = auvsim::test::WaitExit(pid);
  const std::string output = auvsim::test::Slurp(out);
  ASSERT_EQ(rc, 0) << output;
  std::ifstream js(dir / "summary.json");
  const nlohmann::json summary = nlohmann::json::parse(js, nullptr, false);
  ASSERT_TRUE(summary.is_object()) << output;
  EXPECT_TRUE(summary["complete"].get<bool>());

  const std::string db = (dir / "recording.sqlite").string();
  const auvsim::Recording rec = auvsim::ReadRecording(db);
  EXPECT_EQ(rec.meta.at("link_event_batches_lost"), "0");
  const std::vector<auvsim::LinkEvent> events = auvsim::ReadLinkEvents(db);
  EXPECT_EQ(rec.meta.at("link_events"), std::to_string(events.size()));

  ASSERT_EQ(summary["links"].size(), 5U);
  for (const auto& l : summary["links"]) {
    const int src = l["src"].get<int>(), dst = l["dst"].get<int>();
    SCOPED_TRACE("link " + std::to_string(src) + "->" + std::to_string(dst));
    std::uint64_t delivered = 0, dropped = 0, duplicates = 0;
    std::map<std::string, std::uint64_t> by_reason;
    std::set<std::uint32_t> fates;
    for (const auto& e : events) {
      if (e.src != src || e.dst != dst) continue;
      ASSERT_TRUE(std::isfinite(e.t_in)) << "seq " << e.seq;
      EXPECT_GE(e.t_in, e.t_tx - 1e-9) << "seq " << e.seq << ": submitted before it was stamped";
      if (e.fate == auvsim::LinkEvent::Fate::kDuplicate) {
        ++duplicates;
        continue;
      }
      EXPECT_TRUE(fates.insert(e.seq).second) << "seq " << e.seq << " has two fates";
      if (e.fate == auvsim::LinkEvent::Fate::kDelivered) {
        ++delivered;
        EXPECT_GE(e.t_rx, e.t_in + 0.1) << "100 ms latency + 0.1 s on the air, at least";
        EXPECT_GE(e.t_out, e.t_rx) << "handed over before its delivery time";
      } else {
        ++dropped;
        ++by_reason[e.reason];
      }
    }
    // The final counters (the emulator stops before the monitor, which records them).
    const auto sent = l["sent"].get<std::uint64_t>();
    EXPECT_EQ(delivered, l["delivered"].get<std::uint64_t>());
    EXPECT_EQ(dropped, l["dropped"].get<std::uint64_t>());
    EXPECT_EQ(delivered + dropped + l["in_flight"].get<std::uint64_t>(), sent);
    for (const auto& [reason, count] : l["dropped_by_reason"].items()) {
      EXPECT_EQ(by_reason[reason], count.get<std::uint64_t>()) << reason;
    }
    EXPECT_EQ(l["unintended_gaps"].get<std::uint64_t>(), 0U);
    // 60 s at 20 Hz is 1200 samples; the last few of the run may still be on their way to
    // the emulator when the agents stop (they are then neither counted nor logged).
    EXPECT_GE(sent, 1150U);
    EXPECT_GT(by_reason["queue_overflow"] + by_reason["busy"], 300U);
    EXPECT_GT(by_reason["loss_random"], 10U);
    EXPECT_GT(delivered, 200U);
    testing::Test::RecordProperty("duplicates_" + std::to_string(dst), std::to_string(duplicates));
  }
  fs::remove_all(dir);
  fs::remove(out);
}

}  // namespace
