#include "idl/bridge/participant.hpp"

#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/transport/TransportInterface.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <spdlog/spdlog.h>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <memory>
#include <sstream>

#include "auvsim_msgsPubSubTypes.h"
#include "runtime/security.hpp"

namespace auvsim::dds {
namespace {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::Duration_t;

// Participants per domain reached by loopback unicast discovery (participant ids 0..N-1).
constexpr int kLoopbackMaxParticipants = 32;
// ... and per host by UDP discovery to the given peers.
constexpr int kUdpPeerParticipants = 32;

fdds::TypeSupport MakeType(TopicKind kind) {
  switch (kind) {
    case TopicKind::kPositionTx:
      return fdds::TypeSupport(new msgs::PositionSamplePubSubType());
    case TopicKind::kPositionRx:
      return fdds::TypeSupport(new msgs::PositionDeliveryPubSubType());
    case TopicKind::kTruth:
      return fdds::TypeSupport(new msgs::VehicleTruthPubSubType());
    case TopicKind::kLinkCommand:
      return fdds::TypeSupport(new msgs::LinkCommandPubSubType());
    case TopicKind::kLinkStats:
      return fdds::TypeSupport(new msgs::LinkStatsPubSubType());
    case TopicKind::kRunControl:
      return fdds::TypeSupport(new msgs::RunControlPubSubType());
    case TopicKind::kLinkEvents:
      return fdds::TypeSupport(new msgs::LinkEventBatchPubSubType());
    case TopicKind::kMediumStats:
      return fdds::TypeSupport(new msgs::MediumStatsPubSubType());
  }
  throw MiddlewareError("unknown topic kind");
}

/// Shared memory without the multicast discovery port: every discovery and handshake message
/// of the participant then arrives on one port, its metatraffic unicast port, and so on one
/// receive thread. With DDS-Security, Fast DDS 2.9.1 must not discover two participants at once
/// on two threads: SecurityManager::match_builtin_endpoints fills one shared temporary proxy per
/// participant, and two concurrent discoveries can match a peer's authentication reader with the
/// other's locators, so that handshake never completes (fixed upstream in 2.9.2, "Replaced
/// SecurityManager temporary ProxyDatas with ProxyPools"; docs/design.md "DDS-Security"). The
/// participant announces itself to the metatraffic unicast ports of the participant ids
/// `announce` (ParticipantOptions::announce_ids), or of ids 0..kShmSecureMaxParticipants-1 (the
/// ports Fast DDS hands out in turn on one host) where it names none.
void UnicastOnlyDiscovery(int domain, const std::vector<int>& announce,
                          fdds::DomainParticipantQos& qos) {
  using eprosima::fastdds::rtps::SharedMemTransportDescriptor;
  // The transport only makes the locators here (this host's shared-memory address); it is
  // never initialised, opens nothing.
  const std::unique_ptr<eprosima::fastdds::rtps::TransportInterface> shm(
      SharedMemTransportDescriptor().create_transport());
  eprosima::fastdds::rtps::LocatorList unicast;
  shm->getDefaultMetatrafficUnicastLocators(unicast, 0);  // port 0: given at creation
  std::vector<int> ids = announce;
  if (ids.empty()) {
    for (int id = 0; id < kShmSecureMaxParticipants; ++id) ids.push_back(id);
  }
  auto& builtin = qos.wire_protocol().builtin;
  builtin.metatrafficMulticastLocatorList.clear();
  builtin.metatrafficUnicastLocatorList.clear();
  builtin.initialPeersList.clear();
  for (const auto& loc : unicast) {
    builtin.metatrafficUnicastLocatorList.push_back(loc);
    for (const int id : ids) {
      auto peer = loc;
      peer.port = static_cast<std::uint32_t>(7400 + 250 * domain + 10 + 2 * id);
      builtin.initialPeersList.push_back(peer);
    }
  }
}

/// UDP to the hosts of `peers` (IPv4 addresses): discovery over the participant's unicast port
/// only, announced to the metatraffic unicast ports of participant ids
/// 0..kUdpPeerParticipants-1 on each host, no multicast. One discovery port, for the reason of
/// UnicastOnlyDiscovery when DDS-Security is on; and no multicast needed between the hosts.
void PeersOnlyDiscovery(int domain, const std::vector<std::string>& peers,
                        fdds::DomainParticipantQos& qos) {
  using eprosima::fastdds::rtps::UDPv4TransportDescriptor;
  const std::unique_ptr<eprosima::fastdds::rtps::TransportInterface> udp(
      UDPv4TransportDescriptor().create_transport());
  auto& builtin = qos.wire_protocol().builtin;
  builtin.metatrafficMulticastLocatorList.clear();
  builtin.metatrafficUnicastLocatorList.clear();
  builtin.initialPeersList.clear();
  udp->getDefaultMetatrafficUnicastLocators(builtin.metatrafficUnicastLocatorList, 0);
  for (const std::string& address : peers) {
    for (int id = 0; id < kUdpPeerParticipants; ++id) {
      eprosima::fastrtps::rtps::Locator_t loc;
      loc.kind = LOCATOR_KIND_UDPv4;
      eprosima::fastrtps::rtps::IPLocator::setIPv4(loc, address);
      loc.port = static_cast<std::uint32_t>(7400 + 250 * domain + 10 + 2 * id);
      builtin.initialPeersList.push_back(loc);
    }
  }
}

void ApplyTransport(Transport transport, int domain, bool secure, bool hub,
                    const std::vector<int>& announce, fdds::DomainParticipantQos& qos) {
  using eprosima::fastdds::rtps::SharedMemTransportDescriptor;
  using eprosima::fastdds::rtps::UDPv4TransportDescriptor;
  switch (transport) {
    case Transport::kProfile:
      return;
    case Transport::kSharedMemory:
      qos.transport().use_builtin_transports = false;
      qos.transport().user_transports.clear();
      {
        auto shm = std::make_shared<SharedMemTransportDescriptor>();
        if (hub) {
          shm->port_queue_capacity(kHubShmPortQueue);
          shm->segment_size(kHubShmSegmentBytes);
        }
        qos.transport().user_transports.push_back(std::move(shm));
      }
      if (secure) UnicastOnlyDiscovery(domain, announce, qos);
      return;
    case Transport::kLoopback: {
      qos.transport().use_builtin_transports = false;
      qos.transport().user_transports.clear();
      auto udp = std::make_shared<UDPv4TransportDescriptor>();
      udp->interfaceWhiteList.emplace_back("127.0.0.1");
      qos.transport().user_transports.push_back(udp);
      // No multicast on lo: announce to the metatraffic unicast ports of the first
      // participant ids (RTPS well-known ports: PB 7400, DG 250, PG 2, d1 10).
      auto& peers = qos.wire_protocol().builtin.initialPeersList;
      peers.clear();
      for (int id = 0; id < kLoopbackMaxParticipants; ++id) {
        eprosima::fastrtps::rtps::Locator_t loc;
        loc.kind = LOCATOR_KIND_UDPv4;
        eprosima::fastrtps::rtps::IPLocator::setIPv4(loc, 127, 0, 0, 1);
        loc.port = static_cast<std::uint32_t>(7400 + 250 * domain + 10 + 2 * id);
        peers.push_back(loc);
      }
      return;
    }
    case Transport::kUdp:
      qos.transport().use_builtin_transports = false;
      qos.transport().user_transports.clear();
      qos.transport().user_transports.push_back(std::make_shared<UDPv4TransportDescriptor>());
      return;
  }
}

/// The entity of `cache` for `partition`, made by `make` on first use.
template <class Entity, class Make>
Entity* InPartition(std::map<std::string, Entity*>& cache, const std::string& partition,
                    const char* what, Make make) {
  if (auto it = cache.find(partition); it != cache.end()) return it->second;
  Entity* e = make();
  if (e == nullptr) {
    throw MiddlewareError(std::string("cannot create a ") + what + " in partition " + partition);
  }
  cache.emplace(partition, e);
  return e;
}

/// Discovery through a server: this participant becomes a client of server id 0 at `address`.
/// The server speaks UDP, so a shared-memory-only participant also gets UDPv4 on 127.0.0.1
/// (user data between processes of one host still goes over shared memory).
void ApplyDiscoveryServer(const ParticipantOptions& options, fdds::DomainParticipantQos& qos) {
  if (options.discovery_server.empty()) return;
  const auto [address, port] = ParseDiscoveryServer(options.discovery_server);
  using eprosima::fastdds::rtps::UDPv4TransportDescriptor;
  if (options.transport == Transport::kSharedMemory) {
    auto udp = std::make_shared<UDPv4TransportDescriptor>();
    udp->interfaceWhiteList.emplace_back("127.0.0.1");
    qos.transport().user_transports.push_back(udp);
  }
  eprosima::fastdds::rtps::RemoteServerAttributes server;
  eprosima::fastrtps::rtps::Locator_t loc;
  loc.kind = LOCATOR_KIND_UDPv4;
  eprosima::fastrtps::rtps::IPLocator::setIPv4(loc, address);
  loc.port = static_cast<std::uint32_t>(port);
  server.metatrafficUnicastLocatorList.push_back(loc);
  eprosima::fastdds::rtps::get_server_client_default_guidPrefix(0, server.guidPrefix);
  auto& disc = qos.wire_protocol().builtin.discovery_config;
  disc.discoveryProtocol = eprosima::fastrtps::rtps::DiscoveryProtocol_t::CLIENT;
  disc.m_DiscoveryServers.clear();
  disc.m_DiscoveryServers.push_back(server);
  qos.wire_protocol().builtin.initialPeersList.clear();
}

/// Turns DDS-Security on with `identity`'s files in `dir` (runtime/security.hpp).
void ApplySecurity(const std::string& dir, const std::string& identity,
                   fdds::DomainParticipantQos& qos) {
  try {
    for (const auto& [key, value] : SecurityProperties(dir, identity)) {
      qos.properties().properties().emplace_back(key, value);
    }
  } catch (const std::runtime_error& e) {
    throw MiddlewareError(e.what());
  }
}

}  // namespace

std::pair<std::string, int> ParseDiscoveryServer(std::string_view text) {
  const std::string t(text);
  const auto colon = t.rfind(':');
  const auto bad = [&] {
    return std::invalid_argument("discovery server '" + t + "': expected IPv4:port (1..65535)");
  };
  if (colon == std::string::npos || colon == 0) throw bad();
  const std::string address = t.substr(0, colon);
  if (!eprosima::fastrtps::rtps::IPLocator::isIPv4(address)) throw bad();
  int port = 0;
  try {
    std::size_t used = 0;
    port = std::stoi(t.substr(colon + 1), &used);
    if (used != t.size() - colon - 1) throw bad();
  } catch (const std::logic_error&) {
    throw bad();
  }
  if (port < 1 || port > 65535) throw bad();
  return {address, port};
}

Transport ParseTransport(std::string_view text) {
  if (text == "profile") return Transport::kProfile;
  if (text == "shm") return Transport::kSharedMemory;
  if (text == "loopback") return Transport::kLoopback;
  if (text == "udp") return Transport::kUdp;
  throw std::invalid_argument("unknown transport '" + std::string(text) +
                              "' (expected profile, shm, loopback or udp)");
}

const char* TransportName(Transport t) {
  switch (t) {
    case Transport::kProfile:
      return "profile";
    case Transport::kSharedMemory:
      return "shm";
    case Transport::kLoopback:
      return "loopback";
    case Transport::kUdp:
      return "udp";
  }
  return "?";
}

void DiscoveryCounter::on_participant_discovery(
    fdds::DomainParticipant* /*participant*/,
    eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) {
  if (info.status == eprosima::fastrtps::rtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT) {
    discovered_.fetch_add(1);
  }
}

void DiscoveryCounter::onParticipantAuthentication(
    fdds::DomainParticipant* participant,
    eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) {
  if (info.status !=
      eprosima::fastrtps::rtps::ParticipantAuthenticationInfo::UNAUTHORIZED_PARTICIPANT) {
    return;
  }
  std::ostringstream guid;
  guid << info.guid;
  spdlog::warn("{}: the authentication of participant {} failed (Fast DDS does not retry it)",
               participant != nullptr ? participant->get_qos().name().to_string() : "participant",
               guid.str());
}

void LoadProfilesOnce() {
  static std::once_flag once;
  std::call_once(once, [] {
    // Reads FASTRTPS_DEFAULT_PROFILES_FILE (or ./DEFAULT_FASTRTPS_PROFILES.xml). A missing
    // file is not an error; a malformed one is reported by Fast DDS and then ignored.
    fdds::DomainParticipantFactory::get_instance()->load_profiles();
  });
}

Participant::Participant(const ParticipantOptions& options)
    : domain_(options.domain),
      identity_(options.security_dir.empty() ? std::string() : options.security_identity) {
  if (options.domain < 0 || options.domain > 232) {
    throw MiddlewareError("DDS domain id " + std::to_string(options.domain) +
                          " out of range 0..232");
  }
  LoadProfilesOnce();
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos qos = factory->get_default_participant_qos();
  if (!options.profile.empty() &&
      factory->get_participant_qos_from_profile(options.profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw MiddlewareError("no participant profile '" + options.profile +
                          "' in the loaded XML profiles");
  }
  qos.name(options.name);
  if (options.participant_id >= 0) qos.wire_protocol().participant_id = options.participant_id;
  for (const int id : options.announce_ids) {
    if (id < 0 || id > 1000) {
      throw MiddlewareError("participant id " + std::to_string(id) +
                            " to announce to out of range 0..1000");
    }
  }
  ApplyTransport(options.transport, options.domain, !options.security_dir.empty(), options.hub,
                 options.announce_ids, qos);
  if (options.transport == Transport::kUdp && !options.peers.empty()) {
    for (const std::string& a : options.peers) {
      if (!eprosima::fastrtps::rtps::IPLocator::isIPv4(a)) {
        throw MiddlewareError("peer '" + a + "' is not an IPv4 address");
      }
    }
    PeersOnlyDiscovery(options.domain, options.peers, qos);
  }
  try {
    ApplyDiscoveryServer(options, qos);
  } catch (const std::invalid_argument& e) {
    throw MiddlewareError(e.what());
  }
  if (options.lease_s > 0.0) {
    auto& disc = qos.wire_protocol().builtin.discovery_config;
    disc.leaseDuration = Duration_t(options.lease_s);
    disc.leaseDuration_announcementperiod = Duration_t(options.lease_s / 3.0);
  }
  if (!options.security_dir.empty()) {
    ApplySecurity(options.security_dir, options.security_identity, qos);
  }
  participant_ = factory->create_participant(static_cast<fdds::DomainId_t>(options.domain), qos,
                                             options.listener, fdds::StatusMask::none());
  if (participant_ == nullptr) {
    throw MiddlewareError(
        "cannot create a DDS participant on domain " + std::to_string(options.domain) +
        " (transport " + TransportName(options.transport) +
        (options.security_dir.empty() ? std::string(")")
                                      : ", security identity '" + options.security_identity +
                                            "' in " + options.security_dir + ")"));
  }
  publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (publisher_ == nullptr || subscriber_ == nullptr) {
    participant_->delete_contained_entities();
    factory->delete_participant(participant_);
    throw MiddlewareError("cannot create the DDS publisher/subscriber");
  }
}

Participant::~Participant() {
  if (participant_ == nullptr) return;
  participant_->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

fdds::Topic* Participant::GetTopic(TopicKind kind) {
  std::lock_guard lock(mutex_);
  if (auto it = topics_.find(kind); it != topics_.end()) return it->second;
  fdds::TypeSupport type = MakeType(kind);
  // Keep the XTypes type information and type object out of discovery: other vendors (Cyclone
  // DDS 0.10) cannot parse what Fast DDS 2.9.1 sends and then drop the whole endpoint
  // announcement. Endpoints match on topic and type name, as DDS without XTypes does.
  type->auto_fill_type_information(false);
  type->auto_fill_type_object(false);
  if (type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
    throw MiddlewareError(std::string("cannot register the type of topic ") + TopicName(kind));
  }
  fdds::Topic* topic =
      participant_->create_topic(TopicName(kind), type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  if (topic == nullptr) {
    throw MiddlewareError(std::string("cannot create topic ") + TopicName(kind));
  }
  topics_.emplace(kind, topic);
  return topic;
}

fdds::DataWriter* Participant::CreateWriter(TopicKind kind, fdds::DataWriterListener* listener) {
  return CreateWriter(kind, WriterQos(kind), listener);
}

fdds::DataWriter* Participant::CreateWriter(TopicKind kind, const fdds::DataWriterQos& qos,
                                            fdds::DataWriterListener* listener) {
  fdds::Topic* topic = GetTopic(kind);
  fdds::DataWriter* writer =
      PublisherIn(DefaultPartition(kind))->create_datawriter(topic, qos, listener);
  if (writer == nullptr) {
    throw MiddlewareError(std::string("cannot create a writer of ") + TopicName(kind) +
                          RefusedBy());
  }
  return writer;
}

fdds::DataReader* Participant::CreateReader(TopicKind kind, fdds::DataReaderListener* listener) {
  return CreateReader(kind, ReaderQos(kind), listener);
}

fdds::DataReader* Participant::CreateReader(TopicKind kind, const fdds::DataReaderQos& qos,
                                            fdds::DataReaderListener* listener) {
  fdds::Topic* topic = GetTopic(kind);
  fdds::DataReader* reader =
      SubscriberIn(DefaultPartition(kind))->create_datareader(topic, qos, listener);
  if (reader == nullptr) {
    throw MiddlewareError(std::string("cannot create a reader of ") + TopicName(kind) +
                          RefusedBy());
  }
  return reader;
}

fdds::DataReader* Participant::CreatePositionRxReader(int dst, fdds::DataReaderListener* listener) {
  fdds::Topic* topic = GetTopic(TopicKind::kPositionRx);
  fdds::DataReader* reader =
      SubscriberIn(PositionRxPartition(dst))
          ->create_datareader(topic, ReaderQos(TopicKind::kPositionRx), listener);
  if (reader == nullptr) {
    throw MiddlewareError("cannot create a reader of position_rx for " + std::to_string(dst) +
                          RefusedBy());
  }
  return reader;
}

fdds::DataWriter* Participant::CreatePositionRxWriter(int dst) {
  fdds::Topic* topic = GetTopic(TopicKind::kPositionRx);
  fdds::DataWriter* writer = PublisherIn(PositionRxPartition(dst))
                                 ->create_datawriter(topic, WriterQos(TopicKind::kPositionRx));
  if (writer == nullptr) {
    throw MiddlewareError("cannot create a writer of position_rx for " + std::to_string(dst) +
                          RefusedBy());
  }
  return writer;
}

std::string Participant::DefaultPartition(TopicKind kind) {
  return kind == TopicKind::kPositionRx ? kPositionRxAnyPartition : "";
}

fdds::Publisher* Participant::PublisherIn(const std::string& partition) {
  if (partition.empty()) return publisher_;
  std::lock_guard lock(mutex_);
  return InPartition(partition_publishers_, partition, "publisher", [&] {
    fdds::PublisherQos qos = fdds::PUBLISHER_QOS_DEFAULT;
    qos.partition().push_back(partition.c_str());
    return participant_->create_publisher(qos);
  });
}

fdds::Subscriber* Participant::SubscriberIn(const std::string& partition) {
  if (partition.empty()) return subscriber_;
  std::lock_guard lock(mutex_);
  return InPartition(partition_subscribers_, partition, "subscriber", [&] {
    fdds::SubscriberQos qos = fdds::SUBSCRIBER_QOS_DEFAULT;
    qos.partition().push_back(partition.c_str());
    return participant_->create_subscriber(qos);
  });
}

std::string Participant::RefusedBy() const {
  return identity_.empty() ? std::string()
                           : " (DDS-Security: not in the permissions of '" + identity_ + "'?)";
}

void Participant::Delete(fdds::DataWriter* writer) {
  if (writer != nullptr) {
    const_cast<fdds::Publisher*>(writer->get_publisher())->delete_datawriter(writer);
  }
}

void Participant::Delete(fdds::DataReader* reader) {
  if (reader != nullptr) {
    const_cast<fdds::Subscriber*>(reader->get_subscriber())->delete_datareader(reader);
  }
}

}  // namespace auvsim::dds
