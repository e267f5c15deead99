// The DDS bridge: conversions, QoS per topic, XML profile, and a real publisher/subscriber
// pair of position_rx through the content filter dst = %0.
#include <gtest/gtest.h>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <map>
#include <string>
#include <vector>

#include "auvsim_msgs.h"
#include "dds_test_support.hpp"
#include "idl/bridge/convert.hpp"
#include "idl/bridge/participant.hpp"
#include "idl/bridge/qos.hpp"
#include "idl/bridge/topics.hpp"
#include "runtime/sim_clock.hpp"

namespace auvsim {
namespace {

namespace fdds = eprosima::fastdds::dds;
using std::chrono::duration;

class DdsBridge : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { test::UseShmOnlyProfile(); }
};

TEST_F(DdsBridge, PositionSampleRoundTrips) {
  PositionSample s{3, 42, 12.5, Vec3(1.0, -2.0, 3.5)};
  const PositionSample r = dds::FromMsg(dds::ToMsg(s));
  EXPECT_EQ(r.src, 3);
  EXPECT_EQ(r.seq, 42u);
  EXPECT_EQ(r.t_tx, 12.5);
  EXPECT_EQ(r.p_N, s.p_N);
}

TEST_F(DdsBridge, PositionDeliveryRoundTrips) {
  PositionDelivery d{4, PositionSample{3, 7, 1.25, Vec3(4, 5, 6)}, 1.75};
  const PositionDelivery r = dds::FromMsg(dds::ToMsg(d));
  EXPECT_EQ(r.dst, 4);
  EXPECT_EQ(r.sample.src, 3);
  EXPECT_EQ(r.sample.seq, 7u);
  EXPECT_EQ(r.sample.t_tx, 1.25);
  EXPECT_EQ(r.sample.p_N, d.sample.p_N);
  EXPECT_EQ(r.t_rx, 1.75);
}

TEST_F(DdsBridge, VehicleTruthRoundTrips) {
  VehicleTruth v;
  v.id = 5;
  v.t = 3.3;
  v.eta << 1, 2, 3, 0.1, 0.2, 0.3;
  v.nu << 4, 5, 6, 0.4, 0.5, 0.6;
  v.tau << 7, 8, 9;
  v.p_desired << 10, 11, 12;
  v.p_estimate << 10.5, 11.5, 12.5;
  v.tau_delivered << 6.5, 7.5, 8.5;
  v.ticks = 1000;
  v.overruns = 2;
  v.worst_tick_s = 0.004;
  v.accepted = 90;
  v.stale = 3;
  v.rejected = 1;
  v.info_age_s = 0.25;
  v.leader_id = 4;
  const VehicleTruth r = dds::FromMsg(dds::ToMsg(v));
  EXPECT_EQ(r.id, 5);
  EXPECT_EQ(r.t, 3.3);
  EXPECT_EQ(r.eta, v.eta);
  EXPECT_EQ(r.nu, v.nu);
  EXPECT_EQ(r.tau, v.tau);
  EXPECT_EQ(r.p_desired, v.p_desired);
  EXPECT_EQ(r.p_estimate, v.p_estimate);
  EXPECT_EQ(r.tau_delivered, v.tau_delivered);
  EXPECT_EQ(r.ticks, 1000u);
  EXPECT_EQ(r.overruns, 2u);
  EXPECT_EQ(r.worst_tick_s, 0.004);
  EXPECT_EQ(r.accepted, 90u);
  EXPECT_EQ(r.stale, 3u);
  EXPECT_EQ(r.rejected, 1u);
  EXPECT_EQ(r.info_age_s, 0.25);
  EXPECT_EQ(r.leader_id, 4);
}

TEST_F(DdsBridge, LinkStatsCommandAndControlRoundTrip) {
  LinkStatsSample s;
  s.src = 1;
  s.dst = 2;
  s.sent = 100;
  s.delivered = 80;
  s.dropped = 15;
  s.in_flight = 5;
  s.unintended_gaps = 1;
  s.dropped_by_reason = {{"loss", 10}, {"capacity", 5}};
  s.delay_mean = 0.5;
  s.delay_p50 = 0.4;
  s.delay_p99 = 1.5;
  s.delay_max = 2.0;
  s.t = 9.0;
  const LinkStatsSample r = dds::FromMsg(dds::ToMsg(s));
  EXPECT_EQ(r.src, 1);
  EXPECT_EQ(r.dst, 2);
  EXPECT_EQ(r.sent, 100u);
  EXPECT_EQ(r.delivered, 80u);
  EXPECT_EQ(r.dropped, 15u);
  EXPECT_EQ(r.in_flight, 5u);
  EXPECT_EQ(r.unintended_gaps, 1u);
  EXPECT_EQ(r.dropped_by_reason, s.dropped_by_reason);
  EXPECT_EQ(r.delay_mean, 0.5);
  EXPECT_EQ(r.delay_p50, 0.4);
  EXPECT_EQ(r.delay_p99, 1.5);
  EXPECT_EQ(r.delay_max, 2.0);
  EXPECT_EQ(r.t, 9.0);

  LinkCommand c{17, "1-2", "loss: 0.3\n", 10.0, 5.0, "test"};
  const LinkCommand rc = dds::FromMsg(dds::ToMsg(c));
  EXPECT_EQ(rc.cmd_seq, 17u);
  EXPECT_EQ(rc.selector, "1-2");
  EXPECT_EQ(rc.profile_yaml, "loss: 0.3\n");
  EXPECT_EQ(rc.start_t, 10.0);
  EXPECT_EQ(rc.duration_s, 5.0);
  EXPECT_EQ(rc.issuer, "test");

  RunControl k{3, true, "done"};
  const RunControl rk = dds::FromMsg(dds::ToMsg(k));
  EXPECT_EQ(rk.cmd_seq, 3u);
  EXPECT_TRUE(rk.stop);
  EXPECT_EQ(rk.reason, "done");
}

// medium_stats: the outcomes travel as arrays in the order of outcome_names and come back by
// name; a name this build does not know is kept, not dropped.
TEST_F(DdsBridge, MediumStatsRoundTrip) {
  MediumStatsSample s;
  s.t = 42.5;
  MediumRecord& m = s.medium;
  m.present = true;
  m.profile = "medium_tdma_psk";
  m.mac = "tdma";
  m.mode = "physics";
  m.airtime_s = 0.35;
  m.cycle_s = 4.08;
  m.nodes.push_back(MediumNodeRecord{2,
                                     {{"offered", 9},
                                      {"replaced", 8},
                                      {"mac_busy", 7},
                                      {"no_fit", 6},
                                      {"deferred", 5},
                                      {"waited", 4},
                                      {"emissions", 3},
                                      {"aborted_receptions", 2}},
                                     1.05,
                                     {{"delivered", 11},
                                      {"noise", 1},
                                      {"collision", 2},
                                      {"half_duplex", 3},
                                      {"out_of_range", 4},
                                      {"not_detected", 5},
                                      {"link_loss", 6}},
                                     7});
  m.pairs.push_back(MediumPairRecord{1, 2, true, {{"delivered", 4}, {"collision", 1}}});
  m.pairs.push_back(MediumPairRecord{3, 2, false, {{"delivered", 7}}});
  const MediumStatsSample r = dds::FromMsg(dds::ToMsg(s));
  EXPECT_EQ(r.t, 42.5);
  EXPECT_TRUE(r.medium.present);
  EXPECT_EQ(r.medium.profile, m.profile);
  EXPECT_EQ(r.medium.mac, m.mac);
  EXPECT_EQ(r.medium.mode, m.mode);
  EXPECT_EQ(r.medium.airtime_s, m.airtime_s);
  EXPECT_EQ(r.medium.cycle_s, m.cycle_s);
  ASSERT_EQ(r.medium.nodes.size(), 1U);
  EXPECT_EQ(r.medium.nodes[0].id, 2);
  EXPECT_EQ(r.medium.nodes[0].sender, m.nodes[0].sender);
  EXPECT_EQ(r.medium.nodes[0].airtime_s, 1.05);
  EXPECT_EQ(r.medium.nodes[0].received, m.nodes[0].received);
  EXPECT_EQ(r.medium.nodes[0].overheard, 7U);
  ASSERT_EQ(r.medium.pairs.size(), 2U);
  EXPECT_EQ(r.medium.pairs[0].outcomes.at("delivered"), 4U);
  EXPECT_EQ(r.medium.pairs[0].outcomes.at("collision"), 1U);
  EXPECT_EQ(r.medium.pairs[0].outcomes.at("noise"), 0U);  // every outcome travels
  EXPECT_TRUE(r.medium.pairs[0].listened);
  EXPECT_FALSE(r.medium.pairs[1].listened);
  EXPECT_EQ(r.medium.pairs[1].src, 3);
  msgs::MediumStats future = dds::ToMsg(s);
  std::vector<std::string> names = future.outcome_names();
  names[1] = "jammed";  // a newer emulator's outcome
  future.outcome_names(names);
  EXPECT_EQ(dds::FromMsg(future).medium.pairs[0].outcomes.count("jammed"), 1U);
}

TEST_F(DdsBridge, QosOfEveryTopicIsAsSpecified) {
  using dds::TopicKind;
  // Position topics: reliable, keep-last >= 16, volatile.
  for (TopicKind k : {TopicKind::kPositionTx, TopicKind::kPositionRx}) {
    const auto w = dds::WriterQos(k);
    const auto r = dds::ReaderQos(k);
    EXPECT_EQ(w.reliability().kind, fdds::RELIABLE_RELIABILITY_QOS) << dds::TopicName(k);
    EXPECT_EQ(r.reliability().kind, fdds::RELIABLE_RELIABILITY_QOS) << dds::TopicName(k);
    EXPECT_EQ(w.history().kind, fdds::KEEP_LAST_HISTORY_QOS);
    EXPECT_GE(w.history().depth, 16);
    EXPECT_GE(r.history().depth, 16);
    EXPECT_EQ(w.durability().kind, fdds::VOLATILE_DURABILITY_QOS);
  }
  // truth: reliable, keep-last kTruthDepth per key (never blocks, bounded); the recorder reads
  // it reliably, the default reader (the emulator's) best effort, keep-last 1.
  EXPECT_EQ(dds::WriterQos(TopicKind::kTruth).reliability().kind, fdds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(dds::WriterQos(TopicKind::kTruth).history().kind, fdds::KEEP_LAST_HISTORY_QOS);
  EXPECT_EQ(dds::WriterQos(TopicKind::kTruth).history().depth, dds::kTruthDepth);
  EXPECT_EQ(dds::ReaderQos(TopicKind::kTruth).reliability().kind,
            fdds::BEST_EFFORT_RELIABILITY_QOS);
  EXPECT_EQ(dds::ReaderQos(TopicKind::kTruth).history().depth, 1);
  EXPECT_EQ(dds::TruthRecorderReaderQos().reliability().kind, fdds::RELIABLE_RELIABILITY_QOS);
  EXPECT_GE(dds::TruthRecorderReaderQos().history().depth, dds::kTruthDepth);
  // link_command: reliable, transient local (late joiners get the commands in force).
  EXPECT_EQ(dds::WriterQos(TopicKind::kLinkCommand).reliability().kind,
            fdds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(dds::WriterQos(TopicKind::kLinkCommand).durability().kind,
            fdds::TRANSIENT_LOCAL_DURABILITY_QOS);
  EXPECT_EQ(dds::ReaderQos(TopicKind::kLinkCommand).durability().kind,
            fdds::TRANSIENT_LOCAL_DURABILITY_QOS);
  // link_stats: reliable, keep-last per key.
  EXPECT_EQ(dds::WriterQos(TopicKind::kLinkStats).reliability().kind,
            fdds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(dds::WriterQos(TopicKind::kLinkStats).history().kind, fdds::KEEP_LAST_HISTORY_QOS);
  EXPECT_EQ(dds::ReaderQos(TopicKind::kLinkStats).reliability().kind,
            fdds::RELIABLE_RELIABILITY_QOS);
  // medium_stats: reliable, one instance, keep-last (a report supersedes the previous).
  EXPECT_EQ(dds::WriterQos(TopicKind::kMediumStats).reliability().kind,
            fdds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(dds::WriterQos(TopicKind::kMediumStats).history().depth, 1);
  EXPECT_EQ(dds::WriterQos(TopicKind::kMediumStats).resource_limits().max_instances, 1);
  // run_control: reliable, transient local.
  EXPECT_EQ(dds::WriterQos(TopicKind::kRunControl).durability().kind,
            fdds::TRANSIENT_LOCAL_DURABILITY_QOS);
}

TEST_F(DdsBridge, TopicNamesAreTheDesignOnes) {
  EXPECT_STREQ(dds::TopicName(dds::TopicKind::kPositionTx), "position_tx");
  EXPECT_STREQ(dds::TopicName(dds::TopicKind::kPositionRx), "position_rx");
  EXPECT_STREQ(dds::TopicName(dds::TopicKind::kTruth), "truth");
  EXPECT_STREQ(dds::TopicName(dds::TopicKind::kLinkCommand), "link_command");
  EXPECT_STREQ(dds::TopicName(dds::TopicKind::kLinkStats), "link_stats");
  EXPECT_STREQ(dds::TopicName(dds::TopicKind::kRunControl), "run_control");
  EXPECT_STREQ(dds::TopicName(dds::TopicKind::kMediumStats), "medium_stats");
}

TEST_F(DdsBridge, ShmOnlyProfileHasShortLeaseAndNoBuiltinTransports) {
  dds::LoadProfilesOnce();
  fdds::DomainParticipantQos qos;
  ASSERT_EQ(fdds::DomainParticipantFactory::get_instance()->get_participant_qos_from_profile(
                "auvsim_shm", qos),
            ReturnCode_t::RETCODE_OK);
  EXPECT_FALSE(qos.transport().use_builtin_transports);
  EXPECT_EQ(qos.transport().user_transports.size(), 1u);
  EXPECT_EQ(qos.wire_protocol().builtin.discovery_config.leaseDuration.seconds, 3);
  EXPECT_EQ(qos.wire_protocol().builtin.discovery_config.leaseDuration_announcementperiod.seconds,
            1);
}

TEST_F(DdsBridge, DefaultProfileHasShortLease) {
  dds::LoadProfilesOnce();
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  ASSERT_EQ(factory->load_XML_profiles_file(std::string(AUVSIM_SOURCE_DIR) +
                                            "/deploy/fastdds/default.xml"),
            ReturnCode_t::RETCODE_OK);
  fdds::DomainParticipantQos qos;
  ASSERT_EQ(factory->get_participant_qos_from_profile("auvsim_default", qos),
            ReturnCode_t::RETCODE_OK);
  EXPECT_TRUE(qos.transport().use_builtin_transports);
  EXPECT_EQ(qos.wire_protocol().builtin.discovery_config.leaseDuration.seconds, 3);
}

TEST_F(DdsBridge, LoopbackTransportDiscoversAndDelivers) {
  auto options = test::TestParticipant("bridge_test_loopback");
  options.transport = dds::Transport::kLoopback;
  dds::Participant pub(options);
  dds::Participant sub(options);
  fdds::DataWriter* writer = pub.CreateWriter(dds::TopicKind::kPositionTx);
  fdds::DataReader* reader = sub.CreateReader(dds::TopicKind::kPositionTx);
  ASSERT_TRUE(test::WaitFor(
      [&] {
        fdds::PublicationMatchedStatus st;
        writer->get_publication_matched_status(st);
        return st.current_count >= 1;
      },
      duration<double>(15.0)));
  msgs::PositionSample m = dds::ToMsg(PositionSample{1, 1, 0.5, Vec3(1, 2, 3)});
  ASSERT_TRUE(writer->write(&m));
  msgs::PositionSample got;
  EXPECT_TRUE(test::WaitFor([&] { return dds::TakeNext(reader, got); }, duration<double>(5.0)));
  EXPECT_EQ(got.seq(), 1u);
}

TEST_F(DdsBridge, PartitionDeliversOnlyItsDestination) {
  dds::Participant pub(test::TestParticipant("bridge_test_pub"));
  dds::Participant sub(test::TestParticipant("bridge_test_sub"));
  // One writer per destination, as the emulator has; the reader of 3 and a wildcard reader
  // (a tool reading every delivery).
  std::map<int, fdds::DataWriter*> writers;
  for (int dst = 1; dst <= 5; ++dst) writers[dst] = pub.CreatePositionRxWriter(dst);
  fdds::DataReader* reader = sub.CreatePositionRxReader(3);
  fdds::DataReader* all = sub.CreateReader(dds::TopicKind::kPositionRx);
  ASSERT_TRUE(test::WaitFor(
      [&] {
        fdds::SubscriptionMatchedStatus st, st_all;
        reader->get_subscription_matched_status(st);
        all->get_subscription_matched_status(st_all);
        // Both sides: a reader that has matched a writer may not yet be known to that writer,
        // and a volatile sample written in between never reaches it.
        for (const auto& [dst, w] : writers) {
          fdds::PublicationMatchedStatus pub_st;
          w->get_publication_matched_status(pub_st);
          if (pub_st.current_count < (dst == 3 ? 2 : 1)) return false;
        }
        return st.current_count >= 1 && st_all.current_count >= 5;
      },
      duration<double>(15.0)))
      << "the readers never matched the partitioned writers";
  fdds::SubscriptionMatchedStatus st;
  reader->get_subscription_matched_status(st);
  EXPECT_EQ(st.current_count, 1) << "the reader of 3 matched another destination's writer";

  constexpr int kPerDst = 10;
  for (std::uint32_t seq = 1; seq <= kPerDst; ++seq) {
    for (int dst = 1; dst <= 5; ++dst) {
      PositionDelivery d{dst, PositionSample{dst == 1 ? 0 : dst - 1, seq, 0.1 * seq, Vec3(1, 2, 3)},
                         0.1 * seq + 0.01};
      msgs::PositionDelivery m = dds::ToMsg(d);
      ASSERT_TRUE(writers[dst]->write(&m));
    }
  }

  std::vector<PositionDelivery> got;
  const auto drain = [&] {
    msgs::PositionDelivery m;
    while (dds::TakeNext(reader, m)) got.push_back(dds::FromMsg(m));
  };
  EXPECT_TRUE(test::WaitFor(
      [&] {
        drain();
        return got.size() >= static_cast<std::size_t>(kPerDst);
      },
      duration<double>(10.0)));
  // Anything else that was going to arrive has by now (reliable, local shared memory).
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  drain();
  ASSERT_EQ(got.size(), static_cast<std::size_t>(kPerDst));
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].dst, 3);
    EXPECT_EQ(got[i].sample.src, 2);
    EXPECT_EQ(got[i].sample.seq, i + 1) << "in order";
  }
  // The wildcard reader sees every destination's deliveries.
  std::size_t seen = 0;
  EXPECT_TRUE(test::WaitFor(
      [&] {
        msgs::PositionDelivery m;
        while (dds::TakeNext(all, m)) ++seen;
        return seen >= static_cast<std::size_t>(5 * kPerDst);
      },
      duration<double>(10.0)));
  EXPECT_EQ(seen, static_cast<std::size_t>(5 * kPerDst));
}

TEST_F(DdsBridge, DiscoveryServerAddressIsCheckedWhereItIsParsed) {
  EXPECT_EQ(dds::ParseDiscoveryServer("127.0.0.1:11811"),
            std::make_pair(std::string("127.0.0.1"), 11811));
  for (const char* bad : {"", "127.0.0.1", ":11811", "127.0.0.1:", "127.0.0.1:0", "127.0.0.1:70000",
                          "127.0.0.1:80x", "localhost:11811"}) {
    EXPECT_THROW(dds::ParseDiscoveryServer(bad), std::invalid_argument) << bad;
  }
  dds::ParticipantOptions o = test::TestParticipant("bridge_test_bad_server");
  o.discovery_server = "127.0.0.1:port";
  EXPECT_THROW(dds::Participant p(o), dds::MiddlewareError);
}

TEST_F(DdsBridge, SimClockRunsAtItsScaleFromTheEpoch) {
  const double unix_now = SimClock(0.0, 1.0).Now();
  const SimClock clock(unix_now - 10.0, 4.0);  // 10 real s ago at 4x: t ~ 40 s
  EXPECT_NEAR(clock.Now(), 40.0, 0.1);         // 0.1 s: generous for a loaded machine
  const double t0 = clock.Now();
  clock.SleepUntil(t0 + 0.2);  // 0.05 real s
  EXPECT_GE(clock.Now(), t0 + 0.2);
  std::atomic<bool> stop{true};
  EXPECT_FALSE(clock.SleepUntil(clock.Now() + 100.0, stop));  // returns at once when stopped
}

}  // namespace
}  // namespace auvsim
