// The Foxglove WebSocket protocol over websocketpp (Debian's libwebsocketpp-dev, standalone
// asio), on one thread that owns every connection: nothing here is called from the run's
// threads except the constructor, Stop() and counters().
#include "view/server.hpp"

#include <pthread.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstring>
#include <future>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>
#include <utility>
#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

namespace auvsim::view {
namespace {

constexpr const char* kSubprotocol = "foxglove.websocket.v1";
constexpr std::uint8_t kOpMessageData = 0x01;  // server -> client binary opcodes
constexpr std::uint8_t kOpTime = 0x02;
constexpr std::size_t kMaxChannels = 64;  // a ChannelSet has 64 bits

/// websocketpp's asio configuration with the view's limits: short handshakes, no library logs
/// (the server logs what matters itself), small HTTP bodies.
struct WsConfig : websocketpp::config::asio {
  using type = WsConfig;
  static const long timeout_open_handshake = 5000;  // ms: a connection that never upgrades
  static const long timeout_close_handshake = 1000;
  static const long timeout_pong = 5000;
  static const std::size_t max_http_body_size = 1024;
  static const websocketpp::log::level elog_level = websocketpp::log::elevel::none;
  static const websocketpp::log::level alog_level = websocketpp::log::alevel::none;
};

using WsServer = websocketpp::server<WsConfig>;
using Hdl = websocketpp::connection_hdl;

double SteadyNow() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void PutLe(std::string& buf, std::size_t at, std::uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) {
    buf[at + static_cast<std::size_t>(i)] = static_cast<char>((v >> (8 * i)) & 0xffu);
  }
}

/// Whether a browser page from `origin` may open the view: no Origin (a program, the Foxglove
/// desktop app), a file or opaque origin, the view's own page (the origin is the Host the
/// request was sent to), a page on this machine (a local Foxglove), or the Foxglove web app.
/// Any other web site the user visits may not read the run.
bool AllowedOrigin(const std::string& origin, const std::string& host_header) {
  if (origin.empty() || origin == "null" || origin.rfind("file://", 0) == 0) return true;
  const auto scheme_end = origin.find("://");
  if (scheme_end == std::string::npos) return false;
  const std::string scheme = origin.substr(0, scheme_end);
  if (!host_header.empty() && origin.substr(scheme_end + 3) == host_header) return true;
  std::string host = origin.substr(scheme_end + 3);
  if (host.rfind('[', 0) == 0) {
    host = host.substr(0, host.find(']') + 1);
  } else {
    host = host.substr(0, host.find(':'));
  }
  if (host == "localhost" || host == "127.0.0.1" || host == "[::1]") return true;
  const std::string fox = "foxglove.dev";
  const bool foxglove =
      host == fox || (host.size() > fox.size() &&
                      host.compare(host.size() - fox.size() - 1, fox.size() + 1, "." + fox) == 0);
  return scheme == "https" && foxglove;
}

}  // namespace

class ViewServer::Impl {
 public:
  Impl(ServerOptions options, std::shared_ptr<spdlog::logger> log)
      : o_(std::move(options)), log_(std::move(log)) {
    if ((o_.shared == nullptr) == (o_.per_client == nullptr)) {
      throw ViewError("view server: give a shared source or a per-client one");
    }
    if (o_.channels.size() > kMaxChannels) throw ViewError("view server: over 64 channels");
    BuildGreeting();
    websocketpp::lib::error_code ec;
    ws_.init_asio(ec);
    if (ec) throw ViewError("view server: " + ec.message());
    ws_.set_reuse_addr(true);
    ws_.clear_access_channels(websocketpp::log::alevel::all);
    ws_.clear_error_channels(websocketpp::log::elevel::all);
    ws_.set_max_message_size(o_.max_client_message);
    ws_.set_max_http_body_size(WsConfig::max_http_body_size);
    ws_.set_tcp_pre_init_handler([this](Hdl h) { OnTcp(h); });
    ws_.set_validate_handler([this](Hdl h) { return OnValidate(h); });
    ws_.set_open_handler([this](Hdl h) { OnOpen(h); });
    ws_.set_close_handler([this](Hdl h) { OnGone(h); });
    ws_.set_fail_handler([this](Hdl h) { OnGone(h); });
    ws_.set_message_handler([this](Hdl h, WsServer::message_ptr m) { OnMessage(h, m); });
    ws_.set_http_handler([this](Hdl h) { OnHttp(h); });
    const asio::ip::address address = asio::ip::make_address(o_.address, ec);
    if (ec) throw ViewError("view: '" + o_.address + "' is not an IP address");
    if (o_.port < 0 || o_.port > 65535) {
      throw ViewError("view: port " + std::to_string(o_.port) + " is not in 0..65535");
    }
    ws_.listen(asio::ip::tcp::endpoint(address, static_cast<unsigned short>(o_.port)), ec);
    if (ec) {
      throw ViewError("view: cannot listen on " + o_.address + " port " + std::to_string(o_.port) +
                      ": " + ec.message());
    }
    port_ = ws_.get_local_endpoint(ec).port();
    ws_.start_accept(ec);
    if (ec) throw ViewError("view: cannot accept connections: " + ec.message());
    thread_ = std::thread([this, done = std::move(done_promise_)]() mutable {
      pthread_setname_np(pthread_self(), "auvsim-view");  // its CPU apart in /proc (bench)
      try {
        ws_.run();
      } catch (const std::exception& e) {
        log_->error("view: server stopped: {}", e.what());
      }
      done.set_value();
    });
  }

  ~Impl() { Stop(); }

  int port() const { return port_; }

  void Stop() {
    if (stopped_.exchange(true)) return;
    asio::post(ws_.get_io_service(), [this] {
      websocketpp::lib::error_code ec;
      ws_.stop_listening(ec);
      if (timer_) timer_->cancel();
      for (auto& [hdl, c] : clients_)
        ws_.close(hdl, websocketpp::close::status::going_away, "", ec);
    });
    // The closes are sent at once; a client that does not answer is not waited for.
    if (done_.wait_for(std::chrono::seconds(1)) != std::future_status::ready) ws_.stop();
    if (thread_.joinable()) thread_.join();
  }

  ServerCounters counters() const {
    std::lock_guard lock(counters_mutex_);
    return counters_;
  }

 private:
  struct Client {
    std::uint64_t number = 0;
    std::string remote;
    std::map<std::uint32_t, std::uint32_t> subs;      // subscription id -> channel
    std::array<std::int64_t, kMaxChannels> sub_of{};  // channel -> subscription id, -1 none
    ChannelSet wanted = 0;
    std::unique_ptr<Source> own;  // per-client source (a replay)
    std::uint64_t sent = 0, dropped = 0, refused = 0;
    double thinning_since = -1.0;  // steady s; < 0: not thinning
    std::uint64_t last_time_ns = ~std::uint64_t{0};
  };
  using Clients = std::map<Hdl, Client, std::owner_less<Hdl>>;

  template <class F>
  void Count(F&& f) {
    std::lock_guard lock(counters_mutex_);
    f(counters_);
  }

  void BuildGreeting() {
    nlohmann::json caps = nlohmann::json::array({"time"});
    if (o_.per_client) caps.push_back("auvsim.playback");
    nlohmann::json info = {
        {"op", "serverInfo"},
        {"name", o_.name},
        {"capabilities", caps},
        {"supportedEncodings", nlohmann::json::array()},
        {"metadata", o_.metadata},
        {"sessionId", std::to_string(static_cast<long long>(SteadyNow() * 1e3))}};
    server_info_ = info.dump();
    nlohmann::json channels = nlohmann::json::array();
    for (const ChannelInfo& c : o_.channels) {
      if (c.id >= kMaxChannels) throw ViewError("view server: channel id over 63");
      channels.push_back({{"id", c.id},
                          {"topic", c.topic},
                          {"encoding", "json"},
                          {"schemaName", c.schema_name},
                          {"schema", c.schema},
                          {"schemaEncoding", "jsonschema"}});
      known_ |= Bit(c.id);
    }
    advertise_ = nlohmann::json{{"op", "advertise"}, {"channels", channels}}.dump();
  }

  // --- connections ------------------------------------------------------------------------

  void OnTcp(Hdl h) {
    connections_.erase(std::remove_if(connections_.begin(), connections_.end(),
                                      [](const std::weak_ptr<void>& w) { return w.expired(); }),
                       connections_.end());
    if (connections_.size() < o_.max_connections) {
      connections_.push_back(h);
      return;
    }
    websocketpp::lib::error_code ec;
    WsServer::connection_ptr con = ws_.get_con_from_hdl(h, ec);
    if (ec) return;
    con->get_raw_socket().close(ec);
    Count([](ServerCounters& c) { ++c.connections_refused; });
    if (++connections_refused_ % 100 == 1) {
      log_->warn("view: over {} connections at once: refused ({} so far)", o_.max_connections,
                 connections_refused_);
    }
  }

  bool OnValidate(Hdl h) {
    websocketpp::lib::error_code ec;
    WsServer::connection_ptr con = ws_.get_con_from_hdl(h, ec);
    if (ec) return false;
    const auto reject = [&](websocketpp::http::status_code::value status, const std::string& why) {
      con->set_status(status);
      con->set_body(why + "\n");
      Count([](ServerCounters& c) { ++c.clients_refused; });
      if (++clients_refused_ <= 3 || clients_refused_ % 100 == 0) {  // a flood logs a few lines
        log_->warn("view: WebSocket from {} refused ({} so far): {}", con->get_remote_endpoint(),
                   clients_refused_, why);
      }
      return false;
    };
    if (stopped_.load())
      return reject(websocketpp::http::status_code::service_unavailable, "stopping");
    // Handshakes accepted but not yet open count: 50 at once must not all get in.
    if (clients_.size() + opening_.size() >= o_.max_clients) {
      return reject(websocketpp::http::status_code::service_unavailable,
                    "too many clients (at most " + std::to_string(o_.max_clients) + ")");
    }
    if (!AllowedOrigin(con->get_request_header("Origin"), con->get_request_header("Host"))) {
      return reject(websocketpp::http::status_code::forbidden,
                    "origin '" + con->get_request_header("Origin") + "' may not read this run");
    }
    const std::vector<std::string>& wanted = con->get_requested_subprotocols();
    if (std::find(wanted.begin(), wanted.end(), kSubprotocol) == wanted.end()) {
      return reject(websocketpp::http::status_code::bad_request,
                    std::string("the view speaks only the WebSocket subprotocol ") + kSubprotocol);
    }
    con->select_subprotocol(kSubprotocol, ec);
    if (ec) return false;
    opening_.insert(h);
    return true;
  }

  void OnOpen(Hdl h) {
    opening_.erase(h);
    websocketpp::lib::error_code ec;
    WsServer::connection_ptr con = ws_.get_con_from_hdl(h, ec);
    if (ec) return;
    Client c;
    c.number = ++client_numbers_;
    c.remote = con->get_remote_endpoint();
    c.sub_of.fill(-1);
    if (o_.per_client) c.own = o_.per_client();
    Client& added = clients_.emplace(h, std::move(c)).first->second;
    Count([](ServerCounters& k) { ++k.clients_accepted; });
    log_->info("view: client #{} ({}) connected; {} client(s)", added.number, added.remote,
               clients_.size());
    ws_.send(h, server_info_, websocketpp::frame::opcode::text, ec);
    ws_.send(h, advertise_, websocketpp::frame::opcode::text, ec);
    if (o_.on_clients) o_.on_clients(clients_.size());
    if (!polling_ && !stopped_.load()) {
      polling_ = true;
      Arm();
    }
  }

  void OnGone(Hdl h) {
    opening_.erase(h);
    const auto it = clients_.find(h);
    if (it == clients_.end()) return;
    Forget(it, "disconnected");
  }

  void Forget(Clients::iterator it, const char* how) {
    const Client& c = it->second;
    log_->info("view: client #{} ({}) {}: {} message(s) sent, {} dropped, {} refused", c.number,
               c.remote, how, c.sent, c.dropped, c.refused);
    clients_.erase(it);
    if (o_.on_clients) o_.on_clients(clients_.size());
  }

  /// A client that stayed over its buffer for stuck_cut_s: its socket is closed at once (a
  /// close handshake would wait behind what it does not read).
  void Cut(Clients::iterator it) {
    websocketpp::lib::error_code ec;
    WsServer::connection_ptr con = ws_.get_con_from_hdl(it->first, ec);
    log_->warn("view: client #{} ({}) cut off: it read too slowly for {:.0f} s", it->second.number,
               it->second.remote, o_.stuck_cut_s);
    Count([](ServerCounters& k) { ++k.clients_cut; });
    Forget(it, "cut off");
    if (ec) return;
    asio::error_code aec;
    con->get_raw_socket().shutdown(asio::ip::tcp::socket::shutdown_both, aec);
    con->get_raw_socket().close(aec);
  }

  // --- what clients send ------------------------------------------------------------------

  void Refuse(Hdl h, Client& c, const std::string& why) {
    ++c.refused;
    Count([](ServerCounters& k) { ++k.refused; });
    if (c.refused <= 3 || c.refused % 100 == 0) {
      log_->warn("view: client #{} ({}): refused ({} so far): {}", c.number, c.remote, c.refused,
                 why);
    }
    const std::string status =
        nlohmann::json{{"op", "status"}, {"level", 2}, {"message", why}}.dump();
    websocketpp::lib::error_code ec;
    ws_.send(h, status, websocketpp::frame::opcode::text, ec);
    if (c.refused > o_.max_refusals) {
      log_->warn("view: client #{} closed: over {} refused messages", c.number, o_.max_refusals);
      ws_.close(h, websocketpp::close::status::policy_violation, "too many refused messages", ec);
    }
  }

  void OnMessage(Hdl h, const WsServer::message_ptr& m) {
    const auto it = clients_.find(h);
    if (it == clients_.end()) return;
    Client& c = it->second;
    if (m->get_opcode() != websocketpp::frame::opcode::text) {
      Refuse(h, c, "binary messages refused: the view is read-only (no client publishing)");
      return;
    }
    const nlohmann::json j = nlohmann::json::parse(m->get_payload(), nullptr, false);
    if (j.is_discarded() || !j.is_object() || !j.contains("op") || !j["op"].is_string()) {
      Refuse(h, c, "not a JSON object with an 'op' string: refused");
      return;
    }
    const std::string op = j["op"].get<std::string>();
    if (op == "subscribe") {
      Subscribe(h, c, j);
    } else if (op == "unsubscribe") {
      Unsubscribe(h, c, j);
    } else if (op == "auvsim.playback" && c.own) {
      Playback(h, c, j);
    } else if (op == "advertise" || op == "unadvertise" || op == "getParameters" ||
               op == "setParameters" || op == "subscribeParameterUpdates" ||
               op == "unsubscribeParameterUpdates" || op == "subscribeConnectionGraph" ||
               op == "unsubscribeConnectionGraph" || op == "fetchAsset" ||
               op == "auvsim.playback") {
      Refuse(h, c,
             "op '" + op + "' refused: the view is read-only (capabilities: time" +
                 (o_.per_client ? ", auvsim.playback)" : ")"));
    } else {
      Refuse(h, c, "unknown op '" + op.substr(0, 64) + "' refused");
    }
  }

  static bool IsId(const nlohmann::json& v) {
    return v.is_number_unsigned() && v.get<std::uint64_t>() <= 0xffffffffu;
  }

  void Subscribe(Hdl h, Client& c, const nlohmann::json& j) {
    if (!j.contains("subscriptions") || !j["subscriptions"].is_array()) {
      Refuse(h, c, "subscribe: 'subscriptions' must be an array");
      return;
    }
    for (const auto& s : j["subscriptions"]) {
      if (!s.is_object() || !s.contains("id") || !s.contains("channelId") || !IsId(s["id"]) ||
          !IsId(s["channelId"])) {
        Refuse(h, c, "subscribe: each subscription needs unsigned 32-bit 'id' and 'channelId'");
        continue;
      }
      const auto id = s["id"].get<std::uint32_t>();
      const auto channel = s["channelId"].get<std::uint32_t>();
      if (channel >= kMaxChannels || (known_ & Bit(channel)) == 0) {
        Refuse(h, c, "subscribe: no channel " + std::to_string(channel));
      } else if (c.subs.count(id) > 0) {
        Refuse(h, c, "subscribe: subscription id " + std::to_string(id) + " is in use");
      } else if (c.sub_of[channel] >= 0) {
        Refuse(h, c, "subscribe: channel " + std::to_string(channel) + " is already subscribed");
      } else {
        c.subs[id] = channel;
        c.sub_of[channel] = id;
        c.wanted |= Bit(channel);
        std::vector<Message> latched;
        SourceOf(c).Latched(channel, latched);
        for (const Message& msg : latched) Send(h, c, id, msg);
      }
    }
  }

  void Unsubscribe(Hdl h, Client& c, const nlohmann::json& j) {
    if (!j.contains("subscriptionIds") || !j["subscriptionIds"].is_array()) {
      Refuse(h, c, "unsubscribe: 'subscriptionIds' must be an array");
      return;
    }
    for (const auto& v : j["subscriptionIds"]) {
      const auto found = IsId(v) ? c.subs.find(v.get<std::uint32_t>()) : c.subs.end();
      if (found == c.subs.end()) {
        Refuse(h, c, "unsubscribe: no such subscription " + v.dump().substr(0, 32));
        continue;
      }
      c.sub_of[found->second] = -1;
      c.wanted &= ~Bit(found->second);
      c.subs.erase(found);
    }
  }

  void Playback(Hdl h, Client& c, const nlohmann::json& j) {
    PlaybackRequest r;
    if (j.contains("action") && j["action"].is_string()) r.action = j["action"].get<std::string>();
    if (j.contains("t") && j["t"].is_number()) r.t = j["t"].get<double>();
    if (j.contains("speed") && j["speed"].is_number()) r.speed = j["speed"].get<double>();
    if (const std::string why = c.own->Playback(r); !why.empty()) Refuse(h, c, "playback: " + why);
  }

  // --- what the server sends --------------------------------------------------------------

  Source& SourceOf(Client& c) { return c.own ? *c.own : *o_.shared; }

  void Arm() {
    timer_ = ws_.set_timer(static_cast<long>(o_.poll_s * 1e3),
                           [this](const websocketpp::lib::error_code& ec) {
                             if (!ec) Tick();
                           });
  }

  void Tick() {
    if (stopped_.load()) return;
    if (o_.shared) {
      ChannelSet wanted = 0;
      for (const auto& [h, c] : clients_) wanted |= c.wanted;
      batch_.clear();
      o_.shared->Poll(wanted, batch_);
      for (auto& [h, c] : clients_) SendAll(h, c, *o_.shared);
    } else {
      for (auto& [h, c] : clients_) {
        // A replay waits for a client that reads slowly: its playback does not move on (and
        // a client that never reads is cut off as any other).
        if (!Room(h, c)) continue;
        batch_.clear();
        c.own->Poll(c.wanted, batch_);
        SendAll(h, c, *c.own);
      }
    }
    const double now = SteadyNow();
    for (auto it = clients_.begin(); it != clients_.end();) {
      const auto next = std::next(it);
      if (it->second.thinning_since >= 0.0 && now - it->second.thinning_since > o_.stuck_cut_s) {
        Cut(it);
      }
      it = next;
    }
    if (clients_.empty()) {
      polling_ = false;
      return;
    }
    Arm();
  }

  void SendAll(Hdl h, Client& c, const Source& source) {
    for (const Message& m : batch_) {
      if (m.channel < kMaxChannels && c.sub_of[m.channel] >= 0) {
        Send(h, c, static_cast<std::uint32_t>(c.sub_of[m.channel]), m);
      }
    }
    const std::uint64_t t = source.TimeNs();
    if (t != c.last_time_ns && Room(h, c)) {
      c.last_time_ns = t;
      std::string buf(9, '\0');
      buf[0] = static_cast<char>(kOpTime);
      PutLe(buf, 1, t, 8);
      websocketpp::lib::error_code ec;
      ws_.send(h, buf.data(), buf.size(), websocketpp::frame::opcode::binary, ec);
    }
  }

  /// Whether `c` has room for another message; thinning starts (and ends) here.
  bool Room(Hdl h, Client& c) {
    websocketpp::lib::error_code ec;
    WsServer::connection_ptr con = ws_.get_con_from_hdl(h, ec);
    if (ec) return false;
    const std::size_t queued = con->get_buffered_amount();
    if (queued > o_.max_client_buffer) {
      if (c.thinning_since < 0.0) {
        c.thinning_since = SteadyNow();
        log_->warn("view: client #{} ({}) reads too slowly ({} bytes queued): thinning", c.number,
                   c.remote, queued);
      }
      return false;
    }
    if (c.thinning_since >= 0.0 && queued < o_.max_client_buffer / 2) {
      c.thinning_since = -1.0;
      log_->info("view: client #{} caught up ({} message(s) dropped so far)", c.number, c.dropped);
    }
    return true;
  }

  void Send(Hdl h, Client& c, std::uint32_t sub, const Message& m) {
    if (!Room(h, c)) {
      ++c.dropped;
      Count([](ServerCounters& k) { ++k.messages_dropped; });
      return;
    }
    frame_.resize(13 + m.payload.size());
    frame_[0] = static_cast<char>(kOpMessageData);
    PutLe(frame_, 1, sub, 4);
    PutLe(frame_, 5, m.log_time_ns, 8);
    std::memcpy(frame_.data() + 13, m.payload.data(), m.payload.size());
    websocketpp::lib::error_code ec;
    ws_.send(h, frame_.data(), frame_.size(), websocketpp::frame::opcode::binary, ec);
    if (ec) return;
    ++c.sent;
    Count([](ServerCounters& k) { ++k.messages_sent; });
  }

  void OnHttp(Hdl h) {
    websocketpp::lib::error_code ec;
    WsServer::connection_ptr con = ws_.get_con_from_hdl(h, ec);
    if (ec) return;
    Count([](ServerCounters& k) { ++k.http_requests; });
    const std::string method = con->get_request().get_method();
    std::string path = con->get_resource();
    path = path.substr(0, path.find('?'));
    con->append_header("Cache-Control", "no-store");
    con->append_header("X-Content-Type-Options", "nosniff");
    if (method != "GET" && method != "HEAD") {
      con->set_status(websocketpp::http::status_code::method_not_allowed);
      con->set_body("the view is read-only: GET only\n");
      return;
    }
    const auto file = o_.files.find(path);
    if (file == o_.files.end()) {
      con->set_status(websocketpp::http::status_code::not_found);
      con->set_body("not found\n");
      return;
    }
    con->set_status(websocketpp::http::status_code::ok);
    con->append_header("Content-Type", file->second.content_type);
    con->set_body(file->second.body);
  }

  ServerOptions o_;
  std::shared_ptr<spdlog::logger> log_;
  WsServer ws_;
  int port_ = 0;
  std::promise<void> done_promise_;
  std::future<void> done_ = done_promise_.get_future();
  std::thread thread_;
  std::atomic<bool> stopped_{false};
  std::string server_info_, advertise_;
  ChannelSet known_ = 0;
  Clients clients_;
  std::set<Hdl, std::owner_less<Hdl>> opening_;  // validated, not yet open
  std::vector<std::weak_ptr<void>> connections_;
  std::uint64_t connections_refused_ = 0;
  std::uint64_t clients_refused_ = 0;
  std::uint64_t client_numbers_ = 0;
  WsServer::timer_ptr timer_;
  bool polling_ = false;
  std::vector<Message> batch_;
  std::string frame_;
  mutable std::mutex counters_mutex_;
  ServerCounters counters_;
};

ViewServer::ViewServer(ServerOptions options, std::shared_ptr<spdlog::logger> log)
    : impl_(std::make_unique<Impl>(std::move(options), std::move(log))) {}
ViewServer::~ViewServer() = default;
int ViewServer::port() const { return impl_->port(); }
void ViewServer::Stop() { impl_->Stop(); }
ServerCounters ViewServer::counters() const { return impl_->counters(); }

}  // namespace auvsim::view
