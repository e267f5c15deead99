// The link emulator's per-sample event log (Relay, no DDS): every sample that leaves a link
// is logged exactly once with its fate, and the log agrees with the channel's counters.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <string>

#include "common/channel/channel_link.hpp"
#include "common/channel/link_profile.hpp"
#include "link_emulator/relay.hpp"

namespace auvsim {
namespace {

channel::LinkProfile EventMix() {
  return channel::LoadLinkProfile(AUVSIM_SOURCE_DIR "/tests/data/profiles/event_mix.yaml");
}

// A leader (1) and two followers (2, 3) listening to it, 20 Hz for 200 s.
struct Fixture {
  explicit Fixture(bool log) : relay({{1, 2}, {1, 3}}, Factory()) {
    if (log) relay.EnableEventLog();
    relay.UpdatePosition(1, Vec3(0, 0, 0));
    relay.UpdatePosition(2, Vec3(300, 0, 0));
    relay.UpdatePosition(3, Vec3(0, 600, 0));
  }
  static LinkFactory Factory() {
    const channel::LinkProfile p = EventMix();
    return [p](int src, int dst) { return std::make_unique<ChannelLink>(p, 7, src, dst); };
  }
  std::vector<LinkEvent> Run(double duration_s) {
    std::vector<LinkEvent> all;
    const double dt = 0.05;
    for (int k = 1; k * dt <= duration_s; ++k) {
      const double t = k * dt;
      PositionSample s;
      s.src = 1;
      s.seq = static_cast<std::uint32_t>(k);
      s.t_tx = t;
      s.p_N = Vec3(t, 0.5 * t, 5.0);
      relay.Ingest(s, t);
      relay.TakeDue(t + 0.01);
      for (LinkEvent& e : relay.TakeEvents()) all.push_back(std::move(e));
    }
    relay.TakeDue(std::numeric_limits<double>::infinity());  // everything in flight lands
    for (LinkEvent& e : relay.TakeEvents()) all.push_back(std::move(e));
    return all;
  }
  Relay relay;
};

TEST(RelayEventLog, EverySampleIsLoggedOnceAndMatchesTheCounters) {
  Fixture f(true);
  const std::vector<LinkEvent> events = f.Run(200.0);
  const std::vector<LinkStatsSample> stats = f.relay.Stats(1e9);
  ASSERT_EQ(stats.size(), 2U);
  for (const LinkStatsSample& st : stats) {
    std::uint64_t delivered = 0, duplicates = 0, dropped = 0;
    std::map<std::string, std::uint64_t> by_reason;
    std::set<std::uint32_t> seen;  // seqs whose own fate was logged (not duplicates)
    std::set<std::uint32_t> delivered_seqs;
    for (const LinkEvent& e : events) {
      if (e.src != st.src || e.dst != st.dst) continue;
      ASSERT_TRUE(std::isfinite(e.t_in)) << "seq " << e.seq;
      EXPECT_DOUBLE_EQ(e.t_in, e.t_tx);  // submitted when stamped, in this fixture
      switch (e.fate) {
        case LinkEvent::Fate::kDelivered:
          ++delivered;
          EXPECT_TRUE(seen.insert(e.seq).second) << "seq " << e.seq << " logged twice";
          delivered_seqs.insert(e.seq);
          EXPECT_GE(e.t_rx, e.t_in + 0.1) << "latency 100 ms + 0.1 s on the air at least";
          EXPECT_GE(e.t_out, e.t_rx);
          EXPECT_TRUE(e.reason.empty());
          break;
        case LinkEvent::Fate::kDuplicate:
          ++duplicates;
          EXPECT_GE(e.t_out, e.t_rx);
          break;
        case LinkEvent::Fate::kDropped:
          ++dropped;
          EXPECT_TRUE(seen.insert(e.seq).second) << "seq " << e.seq << " logged twice";
          EXPECT_FALSE(e.reason.empty());
          ++by_reason[e.reason];
          break;
      }
    }
    // Every duplicate is a copy of a delivered sample.
    for (const LinkEvent& e : events) {
      if (e.src == st.src && e.dst == st.dst && e.fate == LinkEvent::Fate::kDuplicate) {
        EXPECT_EQ(delivered_seqs.count(e.seq), 1U) << "duplicate of undelivered seq " << e.seq;
      }
    }
    EXPECT_EQ(st.in_flight, 0U);
    EXPECT_EQ(st.sent, 4000U);
    EXPECT_EQ(seen.size(), st.sent) << "every sample has exactly one fate";
    EXPECT_EQ(delivered, st.delivered);
    EXPECT_EQ(dropped, st.dropped);
    for (const auto& [reason, count] : st.dropped_by_reason) {
      EXPECT_EQ(by_reason[reason], count) << reason;
    }
    // The profile makes every kind of fate happen.
    EXPECT_GT(duplicates, 0U);
    EXPECT_GT(by_reason["queue_overflow"] + by_reason["busy"], 1000U);
    EXPECT_GT(by_reason["loss_random"], 50U);
    EXPECT_GT(by_reason["corrupted"], 20U);
  }
}

TEST(RelayEventLog, OffByDefaultAndFatesDoNotDependOnIt) {
  Fixture with(true), without(false);
  with.Run(60.0);
  EXPECT_TRUE(without.Run(60.0).empty());
  const auto a = with.relay.Stats(1e9), b = without.relay.Stats(1e9);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].delivered, b[i].delivered);
    EXPECT_EQ(a[i].dropped_by_reason, b[i].dropped_by_reason);
  }
}

}  // namespace
}  // namespace auvsim
