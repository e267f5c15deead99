// Topic names (docs/design.md "Topics"). Every process uses these constants, never literals.
#pragma once

namespace auvsim::dds {

enum class TopicKind {
  kPositionTx,
  kPositionRx,
  kTruth,
  kLinkCommand,
  kLinkStats,
  kRunControl,
  kLinkEvents
};

inline constexpr char kTopicPositionTx[] = "position_tx";
inline constexpr char kTopicPositionRx[] = "position_rx";
inline constexpr char kTopicTruth[] = "truth";
inline constexpr char kTopicLinkCommand[] = "link_command";
inline constexpr char kTopicLinkStats[] = "link_stats";
inline constexpr char kTopicRunControl[] = "run_control";
inline constexpr char kTopicLinkEvents[] = "link_events";

/// The expression of the ContentFilteredTopic a follower reads position_rx through.
inline constexpr char kPositionRxFilter[] = "dst = %0";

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
  }
  return "";
}

}  // namespace auvsim::dds
