// What crosses between agents in a live distributed run: the DDS readers every agent has
// (discovered from outside, as any participant on the domain sees them), and what an agent
// does with hostile position samples injected straight onto position_rx. The run is --insecure
// so that a participant without the run's certificates can watch and inject.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "auvsim_msgs.h"
#include "common/base/messages.hpp"
#include "idl/bridge/convert.hpp"
#include "idl/bridge/participant.hpp"
#include "recording/recording.hpp"
#include "runtime/sim_clock.hpp"
#include "tests/integration/run_test_support.hpp"

namespace fs = std::filesystem;
namespace fdds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;

namespace {

struct DiscoveredReader {
  std::string participant;
  std::string topic;
  std::string filter;
  std::vector<std::string> partitions;
};

// Records every participant's name and every reader's topic, content filter and partitions.
class Discovery : public fdds::DomainParticipantListener {
 public:
  void on_participant_discovery(fdds::DomainParticipant* /*p*/,
                                rtps::ParticipantDiscoveryInfo&& info) override {
    std::lock_guard<std::mutex> lock(m_);
    std::ostringstream key;
    key << info.info.m_guid.guidPrefix;
    names_[key.str()] = info.info.m_participantName.to_string();
  }
  void on_subscriber_discovery(fdds::DomainParticipant* /*p*/,
                               rtps::ReaderDiscoveryInfo&& info) override {
    if (info.status != rtps::ReaderDiscoveryInfo::DISCOVERED_READER) return;
    std::lock_guard<std::mutex> lock(m_);
    std::ostringstream key;
    key << info.info.guid().guidPrefix;
    DiscoveredReader r;
    r.participant = key.str();
    r.topic = info.info.topicName().to_string();
    r.filter = info.info.content_filter().filter_expression;
    r.partitions = info.info.m_qos.m_partition.names();
    readers_.push_back(r);
  }
  std::map<std::string, std::vector<DiscoveredReader>> ReadersByName() {
    std::lock_guard<std::mutex> lock(m_);
    std::map<std::string, std::vector<DiscoveredReader>> out;
    for (const auto& r : readers_)
      out[names_.count(r.participant) ? names_[r.participant] : "?"].push_back(r);
    for (const auto& [prefix, name] : names_) out[name];  // participants without readers
    return out;
  }

 private:
  std::mutex m_;
  std::map<std::string, std::string> names_;
  std::vector<DiscoveredReader> readers_;
};

using auvsim::test::Slurp;

/// A hostile publisher writing straight onto position_rx for follower 2 (its leader is 1),
/// in 2's partition (the hostile test writes through the wildcard one): five rounds of six
/// bad samples.
void SendHostileDeliveries(int domain, const auvsim::SimClock& clock) {
  auvsim::dds::ParticipantOptions po;
  po.domain = domain;
  po.name = "hostile";
  po.transport = auvsim::dds::Transport::kSharedMemory;
  auvsim::dds::Participant hostile(po);
  fdds::DataWriter* w = hostile.CreatePositionRxWriter(2);  // into 2's partition
  std::this_thread::sleep_for(std::chrono::seconds(2));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  constexpr int kRounds = 5;
  for (int k = 0; k < kRounds; ++k) {
    const double now = clock.Now();
    const std::vector<auvsim::PositionSample> bad = {
        {1, 1000000u + static_cast<std::uint32_t>(k), now, auvsim::Vec3(nan, 0, 5)},  // NaN
        {1, 1000100u + static_cast<std::uint32_t>(k), now, auvsim::Vec3(0, inf, 5)},  // Inf
        {99, 1u, now, auvsim::Vec3(1, 1, 5)},             // an unknown source
        {3, 1u, now, auvsim::Vec3(1, 1, 5)},              // a vehicle that is not 2's leader
        {1, 2000000u, now - 0.5, auvsim::Vec3(0, 0, 5)},  // an old time stamp
        {1, 1u, now + 0.001, auvsim::Vec3(0, 0, 5)},      // a replayed sequence number
    };
    for (const auvsim::PositionSample& s : bad) {
      auvsim::msgs::PositionDelivery m = auvsim::dds::ToMsg(auvsim::PositionDelivery{2, s, now});
      w->write(&m);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
  }
}

/// Every agent's readers: a follower reads position_rx in its own partition only (no content
/// filter); the global leader reads nothing; no agent reads truth.
void ExpectAgentReaders(const std::map<std::string, std::vector<DiscoveredReader>>& readers) {
  int agents = 0;
  for (const auto& [name, rs] : readers) {
    if (name.rfind("auv_agent[", 0) != 0) continue;
    ++agents;
    const std::string id = name.substr(10, name.size() - 11);
    for (const DiscoveredReader& r : rs) {
      EXPECT_EQ(r.topic, "position_rx") << name << " reads " << r.topic;
      EXPECT_NE(r.topic, "truth") << name;
      EXPECT_EQ(r.filter, "") << name;
      ASSERT_EQ(r.partitions.size(), 1u) << name;
      EXPECT_EQ(r.partitions[0], "dst_" + id) << name;
    }
    EXPECT_EQ(rs.size(), id == "1" ? 0u : 1u) << name;
  }
  EXPECT_EQ(agents, 6);
}

/// The agent rejected and counted every hostile sample and kept flying (the run in `dir`).
void ExpectHostileSamplesRejected(const std::string& dir) {
  const auvsim::Recording rec = auvsim::ReadRecording(dir + "/recording.sqlite");
  const auvsim::VehicleTruth* last = nullptr;
  for (const auvsim::VehicleTruth& v : rec.truth) {
    if (v.id == 2) last = &v;
  }
  ASSERT_NE(last, nullptr);
  // NaN, Inf, unknown and non-leader sources are rejected; an old stamp or a replayed sequence
  // number is stale, or rejected as unreachable when the leader is more than 10 m/s x the
  // time difference away from the forged position by then.
  EXPECT_GE(last->rejected, 4u * 5u) << "NaN, Inf, unknown and non-leader sources";
  EXPECT_GE(last->rejected + last->stale, 6u * 5u) << "and old stamps, replayed sequences";
  EXPECT_TRUE(std::isfinite(last->eta(0)));
  const auto summary = nlohmann::json::parse(Slurp(dir + "/summary.json"));
  const double rms2 = summary["vehicles"][1]["pair_error"]["rms_m"].get<double>();
  const double rms3 = summary["vehicles"][2]["pair_error"]["rms_m"].get<double>();
  // after the transient (t >= 30 s), follower 2 flew like its peers
  EXPECT_NEAR(rms2, rms3, 0.05);
}

TEST(RunAgentsTest, OnlyPositionsReachAgentsAndHostileSamplesAreRejected) {
  const std::string dir =
      (fs::temp_directory_path() / ("auvsim_agents_test_" + std::to_string(getpid()))).string();
  fs::remove_all(dir);
  const pid_t run =
      auvsim::test::StartAuvsim({"run", AUVSIM_SOURCE_DIR "/tests/data/prism_forward_20hz.yaml",
                                 "--duration", "45", "--out", dir, "-q", "--insecure"},
                                dir + ".out");
  for (int i = 0; i < 600 && !fs::exists(dir + "/epoch"); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_TRUE(fs::exists(dir + "/epoch")) << Slurp(dir + ".out");
  const auto info = nlohmann::json::parse(Slurp(dir + "/run.json"));
  const int domain = info["domain"].get<int>();
  const auvsim::SimClock clock(std::stod(Slurp(dir + "/epoch")), 1.0);

  // A participant of our own on the run's domain, shared memory only, that watches discovery.
  setenv("FASTRTPS_DEFAULT_PROFILES_FILE", AUVSIM_SOURCE_DIR "/deploy/fastdds/shm_only.xml", 1);
  auvsim::dds::LoadProfilesOnce();
  Discovery discovery;
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos qos = factory->get_default_participant_qos();
  qos.name("run_agents_test");
  fdds::DomainParticipant* watcher = factory->create_participant(
      static_cast<fdds::DomainId_t>(domain), qos, &discovery, fdds::StatusMask::none());
  ASSERT_NE(watcher, nullptr);

  SendHostileDeliveries(domain, clock);
  const int exit_code = auvsim::test::WaitExit(run);
  const auto readers = discovery.ReadersByName();
  factory->delete_participant(watcher);
  EXPECT_EQ(exit_code, 0) << Slurp(dir + ".out");

  ASSERT_NO_FATAL_FAILURE(ExpectAgentReaders(readers));
  ASSERT_NO_FATAL_FAILURE(ExpectHostileSamplesRejected(dir));
  if (!HasFailure()) fs::remove_all(dir);  // kept for a look when the test fails
}

}  // namespace
