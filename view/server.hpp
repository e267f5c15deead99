// The view's server: one port, HTTP for the page and the Foxglove WebSocket protocol
// (subprotocol foxglove.websocket.v1: serverInfo, advertise, subscribe / unsubscribe, binary
// message data with the receive time, time) for the page and any Foxglove client. Read-only:
// no client publishing, parameters, services or assets; what a client sends besides
// subscribe / unsubscribe (and, on a replay, auvsim.playback for its own playback) is refused
// with a status message and logged. docs/view/README.md has the channels and the limits.
//
// Never in the way of the run: the server has a thread of its own; a client that reads too
// slowly is thinned (messages dropped while its send buffer is over max_client_buffer) and cut
// off when that lasts stuck_cut_s; clients, connections and the size of what a client may send
// are bounded. C++17 and standard-library types only (view/protocol.hpp).
#pragma once

#include <spdlog/logger.h>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "view/protocol.hpp"

namespace auvsim::view {

/// The server could not be set up (bad address, port in use, no page).
class ViewError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A file the server serves over HTTP.
struct PageFile {
  std::string content_type;
  std::string body;
};

struct ServerOptions {
  std::string address = "127.0.0.1";            // IPv4 or IPv6 literal; not a name
  int port = 8765;                              // 0: any free port (port() says which)
  std::string name = "auvsim";                  // serverInfo name
  std::map<std::string, std::string> metadata;  // serverInfo metadata ("mode": live | replay)
  std::vector<ChannelInfo> channels;
  std::map<std::string, PageFile> files;  // HTTP path ("/", "/view.js") -> file
  // Exactly one of: a source all clients share (a live run), or one source per client made at
  // connect (a replay: each client plays, pauses and seeks its own).
  std::shared_ptr<Source> shared;
  std::function<std::unique_ptr<Source>()> per_client;
  // Called on the server's thread when the number of WebSocket clients changes.
  std::function<void(std::size_t clients)> on_clients;
  std::size_t max_clients = 16;                // WebSocket clients at once; more get HTTP 503
  std::size_t max_connections = 64;            // TCP connections at once (HTTP, handshakes)
  std::size_t max_client_buffer = 8u << 20;    // bytes queued to one client before thinning
  double stuck_cut_s = 5.0;                    // thinned this long without relief: cut off
  std::size_t max_client_message = 64u << 10;  // largest message a client may send (bytes)
  std::size_t max_refusals = 100;              // refused messages before a client is closed
  double poll_s = 0.05;                        // how often sources are polled (wall s)
};

/// What the server did, for tests and the log.
struct ServerCounters {
  std::uint64_t clients_accepted = 0;
  std::uint64_t clients_refused = 0;      // over max_clients, bad subprotocol, bad origin
  std::uint64_t connections_refused = 0;  // over max_connections
  std::uint64_t messages_sent = 0;
  std::uint64_t messages_dropped = 0;  // thinned
  std::uint64_t clients_cut = 0;       // too slow for stuck_cut_s
  std::uint64_t refused = 0;           // garbage, unknown ops, unsupported ops, binary
  std::uint64_t too_big = 0;           // client messages over max_client_message
  std::uint64_t http_requests = 0;
};

class ViewServer {
 public:
  /// Listens on options.address:options.port and starts the server's thread. Throws
  /// ViewError (with the reason) when it cannot listen.
  ViewServer(ServerOptions options, std::shared_ptr<spdlog::logger> log);
  ~ViewServer();  // Stop()
  ViewServer(const ViewServer&) = delete;
  ViewServer& operator=(const ViewServer&) = delete;

  /// The port listened on (the one chosen, for port 0).
  [[nodiscard]] int port() const;
  /// Closes every connection and stops the thread; idempotent.
  void Stop();
  /// A snapshot (thread-safe).
  [[nodiscard]] ServerCounters counters() const;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace auvsim::view
