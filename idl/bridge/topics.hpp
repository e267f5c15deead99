// Topic names (docs/design.md "Topics"). Every process uses these constants, never literals.
#pragma once

#include <string>

namespace auvsim::dds {

enum class TopicKind {
  kPositionTx,
  kPositionRx,
  kTruth,
  kLinkCommand,
  kLinkStats,
  kRunControl,
  kLinkEvents,
  kMediumStats
};

inline constexpr char kTopicPositionTx[] = "position_tx";
inline constexpr char kTopicPositionRx[] = "position_rx";
inline constexpr char kTopicTruth[] = "truth";
inline constexpr char kTopicLinkCommand[] = "link_command";
inline constexpr char kTopicLinkStats[] = "link_stats";
inline constexpr char kTopicRunControl[] = "run_control";
inline constexpr char kTopicLinkEvents[] = "link_events";
inline constexpr char kTopicMediumStats[] = "medium_stats";

/// position_rx is routed by DDS partitions, one per destination: the emulator writes the
/// deliveries to vehicle N through a publisher in partition "dst_N", and vehicle N reads
/// position_rx through a subscriber in that partition only, so no process receives (or
/// filters) deliveries addressed to another. Partition matching happens once, at discovery;
/// nothing is evaluated per sample. A reader or writer of position_rx made without a
/// destination is in kPositionRxAnyPartition (a wildcard): it matches every destination.
inline constexpr char kPositionRxAnyPartition[] = "dst_*";
inline std::string PositionRxPartition(int dst) { return "dst_" + std::to_string(dst); }

constexpr const char* TopicName(TopicKind kind) {
  switch (kind) {
    case TopicKind::kPositionTx:
      return kTopicPositionTx;
    case TopicKind::kPositionRx:
      return kTopicPositionRx;
    case TopicKind::kTruth:
      return kTopicTruth;
    case TopicKind::kLinkCommand:
      return kTopicLinkCommand;
    case TopicKind::kLinkStats:
      return kTopicLinkStats;
    case TopicKind::kRunControl:
      return kTopicRunControl;
    case TopicKind::kLinkEvents:
      return kTopicLinkEvents;
    case TopicKind::kMediumStats:
      return kTopicMediumStats;
  }
  return "";
}

}  // namespace auvsim::dds
