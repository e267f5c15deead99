#include "idl/bridge/qos.hpp"

#include <cstdint>

namespace auvsim::dds {
namespace {

namespace fdds = eprosima::fastdds::dds;

struct Spec {
  fdds::ReliabilityQosPolicyKind reliability;
  fdds::DurabilityQosPolicyKind durability;
  int depth;
  int max_instances;
};

Spec SpecOf(TopicKind kind) {
  switch (kind) {
    case TopicKind::kPositionTx:
    case TopicKind::kPositionRx:
      return {fdds::RELIABLE_RELIABILITY_QOS, fdds::VOLATILE_DURABILITY_QOS, kPositionDepth,
              kMaxInstances};
    case TopicKind::kTruth:
      // The writers' QoS; the default reader (the link emulator: geometry only, the newest
      // sample) is best effort, keep-last 1 (ReaderQos).
      return {fdds::RELIABLE_RELIABILITY_QOS, fdds::VOLATILE_DURABILITY_QOS, kTruthDepth,
              kMaxInstances};
    case TopicKind::kLinkCommand:
      return {fdds::RELIABLE_RELIABILITY_QOS, fdds::TRANSIENT_LOCAL_DURABILITY_QOS,
              kLinkCommandDepth, 1};
    case TopicKind::kLinkStats:
      return {fdds::RELIABLE_RELIABILITY_QOS, fdds::VOLATILE_DURABILITY_QOS, 1, kMaxLinkInstances};
    case TopicKind::kMediumStats:
      return {fdds::RELIABLE_RELIABILITY_QOS, fdds::VOLATILE_DURABILITY_QOS, 1, 1};
    case TopicKind::kRunControl:
      return {fdds::RELIABLE_RELIABILITY_QOS, fdds::TRANSIENT_LOCAL_DURABILITY_QOS, 1, 1};
    case TopicKind::kLinkEvents:
      return {fdds::RELIABLE_RELIABILITY_QOS, fdds::VOLATILE_DURABILITY_QOS, kLinkEventsDepth, 1};
  }
  return {fdds::RELIABLE_RELIABILITY_QOS, fdds::VOLATILE_DURABILITY_QOS, 1, 1};
}

template <class Qos>
void Apply(const Spec& s, int depth, Qos& q) {
  q.reliability().kind = s.reliability;
  q.durability().kind = s.durability;
  // Keep-last, never keep-all: a keep-all reliable writer would block an agent's tick when a
  // peer falls behind (and Debian's Fast DDS 2.9.1 was seen spinning in its gap builder with
  // keep-all position writers under overload). The depth is deep enough that a sample is only
  // overwritten unacknowledged when a peer is kPositionDepth samples behind; the emulator
  // counts that as an unintended gap, so it can never pass unseen.
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = depth;
  q.resource_limits().max_instances = s.max_instances;
  q.resource_limits().max_samples_per_instance = depth;
  q.resource_limits().max_samples = s.max_instances * depth;
  q.resource_limits().allocated_samples = depth < 100 ? depth : 100;
  q.data_sharing().off();
}

}  // namespace

fdds::DataWriterQos WriterQos(TopicKind kind) {
  fdds::DataWriterQos q = fdds::DATAWRITER_QOS_DEFAULT;
  const Spec s = SpecOf(kind);
  Apply(s, s.depth, q);
  if (kind == TopicKind::kPositionRx) {
    // No writer-side content filtering: readers filter dst = %0 themselves. Debian's Fast DDS
    // 2.9.1 crashed here (SIGSEGV in DDSFilterExpression::evaluate from DataWriter::write) when
    // a filtered reader went away while the emulator was writing; a maximum of 0 reader
    // filters on the writer turns that path off.
    q.writer_resource_limits().reader_filters_allocation =
        eprosima::fastrtps::ResourceLimitedContainerConfig(0u, 0u, 0u);
  }
  if (kind == TopicKind::kTruth) {
    // A lost truth sample is repaired when the monitor answers a heartbeat: one every
    // kTruthHeartbeatMs while a sample is unacknowledged (none once all are acknowledged), so
    // kTruthDepth samples per vehicle must outlast it (qos.hpp).
    q.reliable_writer_qos().times.heartbeatPeriod =
        eprosima::fastrtps::Duration_t(0, static_cast<std::uint32_t>(kTruthHeartbeatMs) * 1000000u);
  }
  return q;
}

fdds::DataReaderQos ReaderQos(TopicKind kind) {
  fdds::DataReaderQos q = fdds::DATAREADER_QOS_DEFAULT;
  const Spec s = SpecOf(kind);
  // Readers of the keep-last-1 topics keep a few more, so a burst between two takes is kept.
  const int depth =
      s.depth == 1 && (kind == TopicKind::kLinkStats || kind == TopicKind::kMediumStats) ? 8
                                                                                         : s.depth;
  if (kind == TopicKind::kTruth) {
    // Best effort, keep-last 1: a reader that wants only the newest truth (the link emulator)
    // never asks for a repair, and a best-effort reader matches the reliable writers.
    Apply({fdds::BEST_EFFORT_RELIABILITY_QOS, s.durability, 1, s.max_instances}, 1, q);
    return q;
  }
  Apply(s, depth, q);
  return q;
}

fdds::DataReaderQos TruthRecorderReaderQos() {
  fdds::DataReaderQos q = fdds::DATAREADER_QOS_DEFAULT;
  Apply(SpecOf(TopicKind::kTruth), kTruthRecorderDepth, q);
  return q;
}

}  // namespace auvsim::dds
