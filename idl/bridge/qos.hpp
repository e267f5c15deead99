// QoS of every topic (docs/design.md "Topics"), in one place so writers and readers match.
#pragma once

#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "idl/bridge/topics.hpp"

namespace auvsim::dds {

/// History depth per key of the reliable position topics. Keep-last (not keep-all) so that a
/// writer never blocks an agent's tick; 256 samples are 2.56 s at 100 Hz (0.26 s of real time
/// at time scale 10), far more than a local acknowledgement takes, so no local sample is
/// overwritten before it is acknowledged (and if one ever were, the emulator counts it as an
/// unintended gap).
inline constexpr int kPositionDepth = 256;
/// Upper bound of keyed instances (vehicles, or directed links for link_stats).
inline constexpr int kMaxInstances = 256;
inline constexpr int kMaxLinkInstances = 1024;
/// History depth per key (per vehicle) of the reliable truth writers. Keep-last: a writer
/// never blocks the agent's tick (Fast DDS's keep-last writer history drops its oldest sample,
/// acknowledged or not, when the instance is full); 256 samples are 2.56 s of wall time at
/// 100 truth samples per second (monitor_hz 10 at time scale 10), many heartbeat periods.
inline constexpr int kTruthDepth = 256;
/// Heartbeat period of the truth writers: how soon a lost sample is asked for again.
inline constexpr int kTruthHeartbeatMs = 200;
/// Depth per key of the monitor's truth reader (see TruthRecorderReaderQos).
inline constexpr int kTruthRecorderDepth = 256;
/// Depth of link_command kept for late-joining readers (transient local).
inline constexpr int kLinkCommandDepth = 64;
/// Batches of the per-sample event log kept unacknowledged: the emulator publishes one batch
/// every 50 ms of wall time, so 256 are ~13 s of a stalled monitor (a lost batch is counted).
inline constexpr int kLinkEventsDepth = 256;

/// The writer QoS of a topic:
///  position_tx, position_rx: reliable, volatile, keep-last kPositionDepth per key;
///  truth:        reliable, volatile, keep-last kTruthDepth per key (the default reader, the
///                link emulator's: best effort, keep-last 1);
///  link_command: reliable, transient local, keep-last kLinkCommandDepth;
///  link_stats:   reliable, volatile, keep-last 1 per key (a report supersedes the previous);
///  run_control:  reliable, transient local, keep-last 1;
///  link_events:  reliable, volatile, keep-last kLinkEventsDepth batches;
///  medium_stats: reliable, volatile, keep-last 1 (one instance; a report supersedes the last).
/// Data sharing is off everywhere: transport (shared memory or UDP) only, so that the
/// history semantics above are the only ones in play and nothing else is left in /dev/shm.
eprosima::fastdds::dds::DataWriterQos WriterQos(TopicKind kind);

/// The matching default reader QoS of a topic (same reliability and durability, at least
/// the writer's depth).
eprosima::fastdds::dds::DataReaderQos ReaderQos(TopicKind kind);

/// The formation monitor's truth reader: reliable, so that a sample the transport drops (a
/// full shared-memory port of a busy monitor) is sent again, and keep-last
/// kTruthRecorderDepth per key so that no sample that arrives is overwritten before the
/// monitor takes it. The path is bounded: a writer keeps kTruthDepth samples per vehicle and
/// never blocks, so a monitor that falls further behind loses samples; the monitor counts
/// them (truth gaps per vehicle) and the launcher compares what it recorded with what the
/// agents published (summary.json `truth`).
eprosima::fastdds::dds::DataReaderQos TruthRecorderReaderQos();

}  // namespace auvsim::dds
