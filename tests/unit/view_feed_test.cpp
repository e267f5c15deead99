// The view's feed (view/feed.hpp): ticks grouped exactly, pair errors of the same tick, silent
// vehicles, frames of a shared medium, what is latched for new subscribers, and the same
// messages whatever order the samples arrive in (what makes a replay equal the live run).
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "view/channels.hpp"
#include "view/feed.hpp"

namespace auvsim::view {
namespace {

using nlohmann::json;

/// Three vehicles: 1 leads 2 (d = [0, 8, 0]), 2 leads 3 (d = [-8, 0, 0]); truth at 10 Hz.
FeedConfig Three(bool medium = false) {
  FeedConfig c;
  c.scenario = "three";
  c.duration_s = 60.0;
  c.monitor_hz = 10.0;
  c.ids = {1, 2, 3};
  c.leader = {{2, 1}, {3, 2}};
  c.offset = {{2, Vec3(0.0, 8.0, 0.0)}, {3, Vec3(-8.0, 0.0, 0.0)}};
  c.medium = medium;
  c.frame_airtime_s = 0.5;
  c.grace_s = 0.95;  // not 1.0: tick times are sums of 0.1, not exact
  c.silence_s = 2.0;
  c.scene_every = 2;
  return c;
}

VehicleTruth Truth(int id, double t) {
  VehicleTruth v;
  v.id = id;
  v.t = t;
  // A position that differs per vehicle and tick, not a round number.
  v.eta << 1.25 * t + 0.1 * id, 0.5 * t + 8.0 * (id - 1) + 0.03, 5.0 + 0.001 * id, 0.0, 0.0, 0.46;
  v.p_desired = v.eta.head<3>() + Vec3(0.2, -0.1, 0.0);
  v.p_estimate = v.eta.head<3>() + Vec3(0.01, 0.02, 0.0);
  v.ticks = static_cast<std::uint64_t>(t * 100.0);
  v.info_age_s = id == 1 ? -1.0 : 0.05 * id;
  v.leader_id = id == 1 ? 0 : id - 1;
  return v;
}

std::vector<Message> Take(ViewFeed& feed) {
  std::vector<Message> out;
  feed.Take(out);
  return out;
}

std::vector<json> On(const std::vector<Message>& messages, std::uint32_t channel) {
  std::vector<json> out;
  for (const Message& m : messages) {
    if (m.channel == channel) out.push_back(json::parse(m.payload));
  }
  return out;
}

TEST(ViewFeed, ATickIsEmittedWhenEveryVehicleIsIn) {
  ViewFeed feed(Three());
  feed.Add(Truth(1, 0.1));
  feed.Add(Truth(3, 0.1));
  EXPECT_TRUE(On(Take(feed), kVehicles).empty());  // vehicle 2 still missing
  feed.Add(Truth(2, 0.1));
  const std::vector<Message> out = Take(feed);
  const std::vector<json> vehicles = On(out, kVehicles);
  ASSERT_EQ(vehicles.size(), 1u);
  const json& v = vehicles[0]["vehicles"];
  ASSERT_EQ(v.size(), 3u);
  EXPECT_EQ(v[1]["id"], 2);  // the scenario's order, not arrival order
  EXPECT_EQ(v[1]["leader"], 1);
  // The truth's own doubles, exactly: JSON keeps every digit.
  EXPECT_EQ(v[2]["x"].get<double>(), Truth(3, 0.1).eta(0));
  EXPECT_EQ(v[2]["y"].get<double>(), Truth(3, 0.1).eta(1));
  EXPECT_TRUE(v[0]["info_age_s"].is_null());
  for (const Message& m : out) {
    if (m.channel == kVehicles) {
      EXPECT_EQ(m.log_time_ns, 100000000u);
    }
  }
}

TEST(ViewFeed, PairErrorIsThatOfTheSameTick) {
  ViewFeed feed(Three());
  for (int id = 1; id <= 3; ++id) feed.Add(Truth(id, 2.0));
  const std::vector<json> pairs = On(Take(feed), kPairs);
  ASSERT_EQ(pairs.size(), 1u);
  ASSERT_EQ(pairs[0]["pairs"].size(), 2u);
  const json& p = pairs[0]["pairs"][1];
  EXPECT_EQ(p["leader"], 2);
  EXPECT_EQ(p["follower"], 3);
  const Vec3 e = Truth(3, 2.0).eta.head<3>() - Truth(2, 2.0).eta.head<3>() - Vec3(-8, 0, 0);
  EXPECT_DOUBLE_EQ(p["error_m"].get<double>(), e.norm());
  EXPECT_DOUBLE_EQ(p["ex"].get<double>(), e.x());
  EXPECT_DOUBLE_EQ(p["info_age_s"].get<double>(), 0.15);
}

TEST(ViewFeed, AMissingVehicleDelaysItsTickByTheGraceOnlyAndIsReportedSilent) {
  ViewFeed feed(Three());
  for (int k = 1; k <= 10; ++k) {
    for (int id = 1; id <= 3; ++id) feed.Add(Truth(id, 0.1 * k));
  }
  Take(feed);
  // Vehicle 3 stops at t = 1.0; the others go on to 5.5.
  std::vector<Message> out;
  for (int k = 11; k <= 55; ++k) {
    for (int id = 1; id <= 2; ++id) feed.Add(Truth(id, 0.1 * k));
    feed.Take(out);
  }
  const std::vector<json> vehicles = On(out, kVehicles);
  // Ticks 1.1 .. 4.5 are out (each waited for a sample 0.95 s newer), 4.6 .. 5.5 wait.
  ASSERT_EQ(vehicles.size(), 35u);
  EXPECT_EQ(vehicles[0]["vehicles"].size(), 2u);
  EXPECT_EQ(feed.counters().partial_ticks, 35u);
  const std::vector<json> events = On(out, kEvents);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0]["name"], "vehicle_silent");
  EXPECT_EQ(events[0]["level"], 3);
  EXPECT_NE(events[0]["message"].get<std::string>().find("vehicle 3"), std::string::npos);
  // The status lists it.
  const std::vector<json> status = On(out, kStatus);
  ASSERT_FALSE(status.empty());
  EXPECT_EQ(status.back()["silent"], json::array({3}));
  EXPECT_EQ(status.back()["reporting"], 2);
  // Back: resumed.
  for (int id = 1; id <= 3; ++id) feed.Add(Truth(id, 5.6));
  feed.Finish();
  const std::vector<json> later = On(Take(feed), kEvents);
  ASSERT_EQ(later.size(), 1u);
  EXPECT_EQ(later[0]["name"], "vehicle_resumed");
}

TEST(ViewFeed, TruthForATickAlreadyShownIsCountedNotShown) {
  ViewFeed feed(Three());
  for (int id = 1; id <= 3; ++id) feed.Add(Truth(id, 1.0));
  Take(feed);
  feed.Add(Truth(2, 0.9));
  EXPECT_TRUE(Take(feed).empty());
  EXPECT_EQ(feed.counters().late_truth, 1u);
}

TEST(ViewFeed, OnlyWantedChannelsAreMadeButEventsAndStatusAreKept) {
  ViewFeed feed(Three());
  feed.SetWanted(Bit(kPairs));
  feed.Add(RunEvent(0.5, "link_profile", "1-2: ideal -> harsh"));
  for (int id = 1; id <= 3; ++id) feed.Add(Truth(id, 1.0));
  const std::vector<Message> out = Take(feed);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].channel, kPairs);
  std::vector<Message> latched;
  feed.Latched(kEvents, latched);
  feed.Latched(kStatus, latched);
  ASSERT_EQ(latched.size(), 2u);
  EXPECT_EQ(json::parse(latched[0].payload)["message"], "1-2: ideal -> harsh");
  EXPECT_EQ(json::parse(latched[1].payload)["t"], 1.0);
}

TEST(ViewFeed, ANewSubscriberGetsEachEventOnce) {
  ViewFeed feed(Three());
  feed.Add(RunEvent(0.0, "monitor_start", "recording started"));
  Take(feed);
  feed.Add(RunEvent(1.0, "link_profile", "1-2: ideal -> harsh"));  // made, not yet taken
  std::vector<Message> latched;
  feed.Latched(kEvents, latched);
  ASSERT_EQ(latched.size(), 1u);  // the first; the second comes with the next Take
  EXPECT_EQ(json::parse(latched[0].payload)["name"], "monitor_start");
  EXPECT_EQ(On(Take(feed), kEvents).size(), 1u);
  latched.clear();
  feed.Latched(kEvents, latched);
  EXPECT_EQ(latched.size(), 2u);
}

TEST(ViewFeed, DeliveryRatioUsesReportsAtLeastOneSecondOld) {
  ViewFeed feed(Three());
  const auto report = [](double t, std::uint64_t sent, std::uint64_t delivered) {
    LinkStatsSample s;
    s.src = 1;
    s.dst = 2;
    s.t = t;
    s.sent = sent;
    s.delivered = delivered;
    s.dropped = sent - delivered;
    s.profile = "nominal";
    return s;
  };
  feed.Add(report(1.0, 100, 50));
  feed.Add(report(2.0, 200, 200));  // too new for the status at t = 2.5
  for (int id = 1; id <= 3; ++id) feed.Add(Truth(id, 2.5));
  const std::vector<json> status = On(Take(feed), kStatus);
  ASSERT_EQ(status.size(), 1u);
  EXPECT_DOUBLE_EQ(status[0]["delivery_ratio"].get<double>(), 0.5);
  std::vector<Message> latched;
  feed.Latched(kLinks, latched);
  ASSERT_EQ(latched.size(), 1u);  // the newest report per link
  EXPECT_EQ(json::parse(latched[0].payload)["sent"], 200);
}

TEST(ViewFeed, AFrameIsOneEmissionWithEveryReceiversOutcome) {
  ViewFeed feed(Three(/*medium=*/true));
  LinkEvent to3;
  to3.src = 1;
  to3.dst = 3;
  to3.seq = 7;
  to3.t_in = 4.25;
  to3.fate = LinkEvent::Fate::kDropped;
  to3.reason = "collision";
  feed.Add(to3);
  EXPECT_TRUE(Take(feed).empty());  // vehicle 2's outcome is missing
  LinkEvent to2 = to3;
  to2.dst = 2;
  to2.fate = LinkEvent::Fate::kDelivered;
  to2.reason.clear();
  to2.t_rx = 4.9;
  feed.Add(to2);
  feed.Add(to2);  // late duplicate of an emitted frame: ignored
  const std::vector<json> frames = On(Take(feed), kFrames);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0]["sender"], 1);
  EXPECT_EQ(frames[0]["seq"], 7);
  EXPECT_DOUBLE_EQ(frames[0]["t_start"].get<double>(), 4.25);
  EXPECT_DOUBLE_EQ(frames[0]["airtime_s"].get<double>(), 0.5);
  ASSERT_EQ(frames[0]["receivers"].size(), 2u);
  EXPECT_EQ(frames[0]["receivers"][0]["id"], 2);
  EXPECT_EQ(frames[0]["receivers"][0]["outcome"], "delivered");
  EXPECT_DOUBLE_EQ(frames[0]["receivers"][0]["t_rx"].get<double>(), 4.9);
  EXPECT_EQ(frames[0]["receivers"][1]["outcome"], "collision");
  EXPECT_TRUE(frames[0]["receivers"][1]["t_rx"].is_null());
}

TEST(ViewFeed, ArrivalOrderDoesNotChangeTheMessages) {
  // The same samples, once in time order (a replay) and once as a live run has them: each
  // vehicle's in its own order (DDS keeps a writer's order) but late by its own delay, and the
  // link reports 0.45 s late: the same messages.
  std::vector<VehicleTruth> samples;
  for (int k = 1; k <= 60; ++k) {
    for (int id = 1; id <= 3; ++id) samples.push_back(Truth(id, 0.1 * k));
  }
  std::vector<LinkStatsSample> reports;
  for (int s = 1; s <= 6; ++s) {
    LinkStatsSample r;
    r.src = 1;
    r.dst = 2;
    r.t = s;
    r.sent = 10u * static_cast<std::uint64_t>(s);
    r.delivered = 9u * static_cast<std::uint64_t>(s);
    reports.push_back(r);
  }
  const auto run = [&](std::vector<VehicleTruth> truth, bool reports_late) {
    ViewFeed feed(Three());
    std::size_t next_report = 0;
    std::vector<Message> out;
    for (const VehicleTruth& v : truth) {
      const double lag = reports_late ? 0.45 : 0.0;
      while (next_report < reports.size() && reports[next_report].t + lag <= v.t) {
        feed.Add(reports[next_report++]);
      }
      feed.Add(v);
    }
    feed.Finish();
    feed.Take(out);
    std::multimap<std::pair<std::uint32_t, std::uint64_t>, std::string> keyed;
    for (const Message& m : out) {
      if (m.channel != kLinks) keyed.emplace(std::make_pair(m.channel, m.log_time_ns), m.payload);
    }
    return keyed;
  };
  std::vector<VehicleTruth> arrival = samples;
  const auto arrives = [](const VehicleTruth& v) { return v.t + 0.22 * (v.id - 1); };
  std::stable_sort(arrival.begin(), arrival.end(),
                   [&](const auto& a, const auto& b) { return arrives(a) < arrives(b); });
  const auto in_order = run(samples, false);
  const auto live = run(arrival, true);
  EXPECT_GT(in_order.size(), 200u);
  ASSERT_EQ(in_order.size(), live.size());
  for (auto a = in_order.begin(), b = live.begin(); a != in_order.end(); ++a, ++b) {
    ASSERT_EQ(a->first, b->first);
    ASSERT_EQ(a->second, b->second) << "channel " << a->first.first << " at " << a->first.second;
  }
}

TEST(ViewFeed, ChannelsHaveFoxgloveNamesWhereOneFits) {
  std::map<std::string, std::string> names;
  for (const ChannelInfo& c : ViewChannels(true)) {
    names[c.topic] = c.schema_name;
    EXPECT_FALSE(json::parse(c.schema).is_discarded()) << c.topic;
  }
  EXPECT_EQ(names["/poses/true"], "foxglove.PosesInFrame");
  EXPECT_EQ(names["/scene"], "foxglove.SceneUpdate");
  EXPECT_EQ(names["/events"], "foxglove.Log");
  EXPECT_EQ(names["/tf"], "foxglove.FrameTransforms");
  EXPECT_EQ(names["/playback"], "auvsim.PlaybackState");
  EXPECT_EQ(ViewChannels(false).size() + 1, ViewChannels(true).size());
}

}  // namespace
}  // namespace auvsim::view
