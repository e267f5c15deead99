// What the view's WebSocket server (view/server.hpp) serves, in plain types: the channels it
// advertises, the messages on them and the source that produces those messages. The server
// speaks the Foxglove WebSocket protocol (subprotocol foxglove.websocket.v1) and knows nothing of
// the simulator; a source (view/live.hpp for a run, view/replay.hpp for a recording) knows
// nothing of WebSockets. This header is C++17 and standard-library only: the server is compiled
// as C++17 (websocketpp 0.8.2 does not compile as C++20).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace auvsim::view {

/// One channel as advertised: messages are JSON, described by a JSON Schema.
struct ChannelInfo {
  std::uint32_t id = 0;     // 0..63 (a bit of ChannelSet)
  std::string topic;        // "/vehicles"
  std::string schema_name;  // "foxglove.PosesInFrame", "auvsim.VehicleStates"
  std::string schema;       // JSON Schema (text)
};

/// A set of channel ids, one bit each.
using ChannelSet = std::uint64_t;
inline constexpr ChannelSet Bit(std::uint32_t channel) { return ChannelSet{1} << channel; }

/// One message: its channel, its time (sim time in ns: the Foxglove "receive timestamp" and the
/// server's time) and its JSON payload.
struct Message {
  std::uint32_t channel = 0;
  std::uint64_t log_time_ns = 0;
  std::string payload;
};

/// A client's request to its own replay (never to the run: a live source refuses it).
struct PlaybackRequest {
  std::string action;   // "play", "pause", "seek"
  double t = 0.0;       // seek: sim time (s)
  double speed = -1.0;  // play: speed (sim s per wall s); <= 0: unchanged
};

/// Produces what clients see. All calls come from the server's thread.
class Source {
 public:
  virtual ~Source() = default;
  /// Appends the messages due now on the channels of `wanted` (the channels some client of
  /// this source subscribes to).
  virtual void Poll(ChannelSet wanted, std::vector<Message>& out) = 0;
  /// The source's current time (sim ns), sent as the protocol's Time message.
  [[nodiscard]] virtual std::uint64_t TimeNs() const = 0;
  /// Messages a client gets when it subscribes to `channel`, before any other: the event
  /// history, the latest status.
  virtual void Latched(std::uint32_t channel, std::vector<Message>& out) {
    (void)channel;
    (void)out;
  }
  /// A playback request of the client that owns this source; returns why it was refused, or
  /// empty when done.
  virtual std::string Playback(const PlaybackRequest& request) {
    (void)request;
    return "playback control is only for a replay (auvsim view)";
  }
};

}  // namespace auvsim::view
