// A DomainParticipant with the project's transports, lease and topics, owning every entity
// it creates and deleting them in one place (its destructor).
#pragma once

#include <atomic>
#include <cstdint>
#include <fastdds/dds/core/status/StatusMask.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <map>
#include <mutex>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "idl/bridge/qos.hpp"
#include "idl/bridge/topics.hpp"
#include "runtime/process_cli.hpp"

namespace auvsim::dds {

/// Thrown when a DDS entity cannot be created (processes exit with status 3).
class MiddlewareError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Which transports the participant uses.
enum class Transport {
  kProfile,       // as the XML profile (FASTRTPS_DEFAULT_PROFILES_FILE) or Fast DDS says
  kSharedMemory,  // shared memory only: one host, nothing on the network (tests)
  kLoopback,      // UDPv4 on 127.0.0.1 only, unicast discovery to the local well-known ports
  kUdp,           // UDPv4 on all interfaces with multicast discovery (several hosts)
};

/// "profile" | "shm" | "loopback" | "udp"; throws std::invalid_argument otherwise.
Transport ParseTransport(std::string_view text);
const char* TransportName(Transport t);

/// Shared-memory sizes of a hub participant (ParticipantOptions::hub).
inline constexpr std::uint32_t kHubShmPortQueue = 4096;
inline constexpr std::uint32_t kHubShmSegmentBytes = 4U << 20U;

struct ParticipantOptions {
  int domain = 0;               // 0..232; every run uses its own
  std::string name = "auvsim";  // participant name (seen in discovery tools)
  Transport transport = Transport::kProfile;
  std::string profile;   // XML participant profile name; empty: the default one
  double lease_s = 3.0;  // liveliness lease (announce every lease/3); <= 0: keep
                         // the profile's (Fast DDS: 20 s)
  // The RTPS participant id, which fixes the participant's ports (7400 + 250 domain + 10 +
  // 2 id and the next one). -1: Fast DDS picks a free one, which races when many processes of
  // one host start at once (docs/design.md "Discovery"); the launcher gives each its own.
  int participant_id = -1;
  // "IPv4:port" of a Fast DDS discovery server (server id 0, the fast-discovery-server tool):
  // the participant discovers through it as a client instead of announcing itself to every
  // participant (simple discovery). Empty: simple discovery.
  std::string discovery_server;
  // UDP only: the IPv4 addresses of the hosts of the run (--peers, runtime/process_cli.hpp);
  // discovery then goes to their unicast ports only, no multicast. Empty: multicast discovery.
  std::vector<std::string> peers;
  // Secure shared memory (unicast discovery): the participant ids whose discovery ports this
  // participant announces itself to. Simple discovery then pairs it only with them and with
  // whoever announces itself to it: a run's agent announces itself to the link emulator and
  // the monitor only, so it never discovers (and authenticates) another agent, and a run of N
  // agents makes about 2 N handshakes instead of N^2 / 2. Empty: every id 0..
  // kShmSecureMaxParticipants-1 (a tool joining a run, an observer).
  std::vector<int> announce_ids;
  // A hub (the link emulator, the monitor) receives from every agent of the run. Over shared
  // memory it gets a port queue of kHubShmPortQueue messages and a segment of kHubShmSegmentBytes
  // instead of Fast DDS's 512 and 512 KiB: at 48 agents x 100 Hz, 512 messages are a 0.1 s
  // stall of the emulator, the overflow is repaired by the reliable writers, and the repair
  // traffic kept a loaded emulator behind for the rest of the run (docs/design.md "DDS-Security").
  bool hub = false;
  // DDS-Security (runtime/security.hpp): the run's security directory and the identity
  // whose certificate and permissions this participant uses; empty dir: no security.
  std::string security_dir;
  std::string security_identity;
  // Told of discovered participants (and, with security, of their authentication); must
  // outlive the Participant. Its status mask is none: writers and readers keep their own.
  eprosima::fastdds::dds::DomainParticipantListener* listener = nullptr;
};

/// Counts the other participants a participant discovered: with DDS-Security, each one it
/// authenticates with (a handshake). A run process's statistics; pass it as the listener.
/// With DDS-Security it also logs (spdlog, warning) each participant whose authentication
/// failed, by GUID: Fast DDS then never retries that participant.
class DiscoveryCounter : public eprosima::fastdds::dds::DomainParticipantListener {
 public:
  void on_participant_discovery(eprosima::fastdds::dds::DomainParticipant* participant,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override;
  void onParticipantAuthentication(
      eprosima::fastdds::dds::DomainParticipant* participant,
      eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) override;
  /// Participants discovered so far (a participant that left and came back counts twice).
  [[nodiscard]] int discovered() const { return discovered_.load(); }

 private:
  std::atomic<int> discovered_{0};
};

/// "IPv4:port" -> (address, port); throws std::invalid_argument naming the text.
std::pair<std::string, int> ParseDiscoveryServer(std::string_view text);

/// Loads the XML profiles (once per process; FASTRTPS_DEFAULT_PROFILES_FILE or
/// ./DEFAULT_FASTRTPS_PROFILES.xml). Called by the Participant constructor.
void LoadProfilesOnce();

/// Owns a DomainParticipant, one Publisher, one Subscriber, the topics and every writer and
/// reader made through it. Listeners passed in must outlive the Participant (declare them
/// before it in the owning class). Create/Take/Write may be called from any thread.
class Participant {
 public:
  explicit Participant(const ParticipantOptions& options);  // throws MiddlewareError
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  [[nodiscard]] eprosima::fastdds::dds::DomainParticipant* get() const { return participant_; }
  [[nodiscard]] int domain() const { return domain_; }

  /// The topic of `kind`, created with its type on first use. Throws MiddlewareError.
  eprosima::fastdds::dds::Topic* GetTopic(TopicKind kind);

  eprosima::fastdds::dds::DataWriter* CreateWriter(
      TopicKind kind, eprosima::fastdds::dds::DataWriterListener* listener = nullptr);
  eprosima::fastdds::dds::DataWriter* CreateWriter(
      TopicKind kind, const eprosima::fastdds::dds::DataWriterQos& qos,
      eprosima::fastdds::dds::DataWriterListener* listener = nullptr);

  eprosima::fastdds::dds::DataReader* CreateReader(
      TopicKind kind, eprosima::fastdds::dds::DataReaderListener* listener = nullptr);
  eprosima::fastdds::dds::DataReader* CreateReader(
      TopicKind kind, const eprosima::fastdds::dds::DataReaderQos& qos,
      eprosima::fastdds::dds::DataReaderListener* listener = nullptr);

  /// A position_rx reader that receives only deliveries to `dst`: its subscriber is in the
  /// partition PositionRxPartition(dst) (topics.hpp), so nothing else reaches it.
  eprosima::fastdds::dds::DataReader* CreatePositionRxReader(
      int dst, eprosima::fastdds::dds::DataReaderListener* listener = nullptr);
  /// A position_rx writer whose samples reach only the readers of `dst` (same partition).
  eprosima::fastdds::dds::DataWriter* CreatePositionRxWriter(int dst);

  /// Deletes a writer or reader made here before the Participant goes (optional).
  void Delete(eprosima::fastdds::dds::DataWriter* writer);
  void Delete(eprosima::fastdds::dds::DataReader* reader);

 private:
  /// " (...)" after a writer or reader that could not be made: what may have refused it.
  [[nodiscard]] std::string RefusedBy() const;

  std::mutex mutex_;
  int domain_ = 0;
  std::string identity_;  // the security identity; empty: no security
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  /// The publisher / subscriber in `partition` ("" the default one), created on first use.
  eprosima::fastdds::dds::Publisher* PublisherIn(const std::string& partition);
  eprosima::fastdds::dds::Subscriber* SubscriberIn(const std::string& partition);
  /// Where a writer / reader of `kind` made without a destination goes.
  static std::string DefaultPartition(TopicKind kind);

  std::map<TopicKind, eprosima::fastdds::dds::Topic*> topics_;
  std::map<std::string, eprosima::fastdds::dds::Publisher*> partition_publishers_;
  std::map<std::string, eprosima::fastdds::dds::Subscriber*> partition_subscribers_;
};

/// Takes the next valid sample of type Msg (the generated type). False if none is left.
/// `info`, if given, receives the sample's SampleInfo (its writer: publication_handle).
template <class Msg>
bool TakeNext(eprosima::fastdds::dds::DataReader* reader, Msg& msg,
              eprosima::fastdds::dds::SampleInfo* info = nullptr) {
  eprosima::fastdds::dds::SampleInfo local;
  eprosima::fastdds::dds::SampleInfo& i = info != nullptr ? *info : local;
  while (reader->take_next_sample(&msg, &i) == ReturnCode_t::RETCODE_OK) {
    if (i.valid_data) return true;
  }
  return false;
}

}  // namespace auvsim::dds

namespace auvsim {

/// The participant of a run process called `name` whose security identity is `identity`,
/// from the options every run process takes.
inline dds::ParticipantOptions ParticipantFromCli(const ProcessCli& o, const std::string& name,
                                                  const std::string& identity) {
  dds::ParticipantOptions p;
  p.domain = o.domain;
  p.name = name;
  p.transport = dds::ParseTransport(o.transport);
  p.profile = o.participant_profile;
  p.discovery_server = o.discovery_server;
  p.security_dir = o.security_dir;
  p.security_identity = identity;
  p.peers = o.peers;
  p.lease_s = o.lease_s;
  p.participant_id = o.participant_id;
  p.announce_ids = o.announce_ids;
  return p;
}

}  // namespace auvsim
