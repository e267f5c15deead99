// The view's server (view/server.hpp) on a real socket, against a WebSocket client written here
// byte by byte (RFC 6455 frames), so that it can also send what no library would: garbage,
// a 100 MB frame header, a client that never reads. And a replay's own playback
// (view/replay.hpp ReplaySource): play, pause, seek, refusals.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <spdlog/logger.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "view/channels.hpp"
#include "view/replay.hpp"
#include "view/server.hpp"

namespace auvsim::view {
namespace {

using nlohmann::json;

/// A source that sends `payload_bytes` of JSON on channel 1 and a small message on channel 2 at
/// every poll.
class TestSource final : public Source {
 public:
  explicit TestSource(std::size_t payload_bytes) : bytes_(payload_bytes) {}
  void Poll(ChannelSet wanted, std::vector<Message>& out) override {
    ++polls_;
    if ((wanted & Bit(1)) != 0) {
      out.push_back(Message{1, polls_ * 1000u, "\"" + std::string(bytes_, 'a') + "\""});
    }
    if ((wanted & Bit(2)) != 0) out.push_back(Message{2, polls_ * 1000u, "{\"two\":true}"});
  }
  [[nodiscard]] std::uint64_t TimeNs() const override { return polls_ * 1000u; }

 private:
  std::size_t bytes_;
  std::uint64_t polls_ = 0;
};

/// A TCP client speaking WebSocket by hand.
class RawClient {
 public:
  explicit RawClient(int port, int rcvbuf = 0) {
    fd_ = socket(AF_INET, SOCK_STREAM, 0);
    if (rcvbuf > 0) setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    connected_ = connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  }
  ~RawClient() { close(fd_); }
  RawClient(const RawClient&) = delete;
  RawClient& operator=(const RawClient&) = delete;

  [[nodiscard]] bool connected() const { return connected_; }

  /// Sends the upgrade request; returns the response head.
  std::string Handshake(const std::string& protocol = "foxglove.websocket.v1",
                        const std::string& origin = "", const std::string& host = "127.0.0.1") {
    std::string req =
        "GET / HTTP/1.1\r\nHost: " + host +
        "\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
        "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n";
    if (!protocol.empty()) req += "Sec-WebSocket-Protocol: " + protocol + "\r\n";
    if (!origin.empty()) req += "Origin: " + origin + "\r\n";
    SendRaw(req + "\r\n");
    return ReadHead();
  }

  std::string Http(const std::string& method, const std::string& path) {
    SendRaw(method + " " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n");
    std::string all;
    char buf[4096];
    while (Wait(3.0)) {
      const ssize_t n = recv(fd_, buf, sizeof buf, 0);
      if (n <= 0) break;
      all.append(buf, static_cast<std::size_t>(n));
    }
    return all;
  }

  void SendRaw(const std::string& bytes) {
    std::size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n = send(fd_, bytes.data() + done, bytes.size() - done, MSG_NOSIGNAL);
      if (n <= 0) return;
      done += static_cast<std::size_t>(n);
    }
  }

  /// A masked frame header for `length` payload bytes (the payload follows, masked with 0s).
  static std::string Header(std::uint8_t opcode, std::uint64_t length) {
    std::string h(1, static_cast<char>(0x80 | opcode));
    if (length < 126) {
      h += static_cast<char>(0x80 | length);
    } else if (length < 65536) {
      h += static_cast<char>(0x80 | 126);
      h += static_cast<char>(length >> 8);
      h += static_cast<char>(length & 0xff);
    } else {
      h += static_cast<char>(0x80 | 127);
      for (int i = 7; i >= 0; --i) h += static_cast<char>((length >> (8 * i)) & 0xff);
    }
    return h + std::string(4, '\0');  // mask key 0: the payload goes as it is
  }
  void SendFrame(std::uint8_t opcode, const std::string& payload) {
    SendRaw(Header(opcode, payload.size()) + payload);
  }

  struct Frame {
    std::uint8_t opcode = 0;
    std::string payload;
  };
  /// The next frame, or nothing on timeout or end of stream.
  std::optional<Frame> Read(double timeout_s = 5.0) {
    std::string h;
    if (!ReadN(2, h, timeout_s)) return std::nullopt;
    Frame f;
    f.opcode = static_cast<std::uint8_t>(h[0]) & 0x0f;
    std::uint64_t len = static_cast<std::uint8_t>(h[1]) & 0x7f;
    std::string ext;
    if (len == 126 || len == 127) {
      const std::size_t n = len == 126 ? 2 : 8;
      if (!ReadN(n, ext, timeout_s)) return std::nullopt;
      len = 0;
      for (char c : ext) len = (len << 8) | static_cast<std::uint8_t>(c);
    }
    if (!ReadN(static_cast<std::size_t>(len), f.payload, timeout_s)) return std::nullopt;
    return f;
  }
  /// The next text frame parsed (skipping binary ones), or a discarded value.
  json ReadText(double timeout_s = 5.0) {
    for (auto f = Read(timeout_s); f; f = Read(timeout_s)) {
      if (f->opcode == 1) return json::parse(f->payload, nullptr, false);
    }
    return json(json::value_t::discarded);
  }
  /// True if the server closes the connection within `s` (reading and discarding meanwhile).
  bool ClosedWithin(double s) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(s);
    char buf[65536];
    while (std::chrono::steady_clock::now() < until) {
      if (!Wait(0.1)) continue;
      const ssize_t n = recv(fd_, buf, sizeof buf, 0);
      if (n <= 0) return true;
    }
    return false;
  }

 private:
  bool Wait(double s) {
    pollfd p{fd_, POLLIN, 0};
    return poll(&p, 1, static_cast<int>(s * 1000)) > 0;
  }
  bool ReadN(std::size_t n, std::string& out, double timeout_s) {
    out.clear();
    char buf[65536];
    while (out.size() < n) {
      if (!Wait(timeout_s)) return false;
      const ssize_t got = recv(fd_, buf, std::min(sizeof buf, n - out.size()), 0);
      if (got <= 0) return false;
      out.append(buf, static_cast<std::size_t>(got));
    }
    return true;
  }
  std::string ReadHead() {
    std::string head;
    char c = 0;
    while (head.find("\r\n\r\n") == std::string::npos && Wait(5.0) && recv(fd_, &c, 1, 0) == 1) {
      head += c;
    }
    return head;
  }

  int fd_ = -1;
  bool connected_ = false;
};

std::shared_ptr<spdlog::logger> Quiet() { return std::make_shared<spdlog::logger>("view_test"); }

ServerOptions Options(std::size_t payload_bytes = 16) {
  ServerOptions o;
  o.port = 0;
  o.channels = {ChannelInfo{1, "/one", "test.One", "{}"}, ChannelInfo{2, "/two", "test.Two", "{}"}};
  o.files["/"] = PageFile{"text/html", "<p>page</p>"};
  o.shared = std::make_shared<TestSource>(payload_bytes);
  o.poll_s = 0.01;
  return o;
}

/// Connects, upgrades and reads serverInfo and advertise.
std::unique_ptr<RawClient> Join(int port) {
  auto c = std::make_unique<RawClient>(port);
  const std::string head = c->Handshake();
  EXPECT_EQ(head.rfind("HTTP/1.1 101", 0), 0u) << head;
  EXPECT_EQ(c->ReadText()["op"], "serverInfo");
  EXPECT_EQ(c->ReadText()["op"], "advertise");
  return c;
}

void Subscribe(RawClient& c, std::uint32_t id, std::uint32_t channel) {
  c.SendFrame(
      1,
      json{{"op", "subscribe"}, {"subscriptions", {{{"id", id}, {"channelId", channel}}}}}.dump());
}

/// The next message data frame: (subscription id, payload).
std::optional<std::pair<std::uint32_t, std::string>> NextData(RawClient& c) {
  for (auto f = c.Read(); f; f = c.Read()) {
    if (f->opcode != 2 || f->payload.empty() || f->payload[0] != 1) continue;
    std::uint32_t sub = 0;
    for (std::size_t i = 4; i >= 1; --i)
      sub = (sub << 8) | static_cast<std::uint8_t>(f->payload[i]);
    return std::make_pair(sub, f->payload.substr(13));
  }
  return std::nullopt;
}

TEST(ViewServer, RefusesAWebSocketWithoutTheSubprotocol) {
  ViewServer server(Options(), Quiet());
  RawClient c(server.port());
  EXPECT_EQ(c.Handshake("").rfind("HTTP/1.1 400", 0), 0u);
  RawClient foreign_site(server.port());
  EXPECT_EQ(foreign_site.Handshake("foxglove.websocket.v1", "https://example.com")
                .rfind("HTTP/1.1 403", 0),
            0u);
  EXPECT_EQ(server.counters().clients_refused, 2u);
  // The view's own page served on another address: its origin is the host it asked.
  RawClient own_page(server.port());
  EXPECT_EQ(own_page.Handshake("foxglove.websocket.v1", "http://10.9.8.7:8765", "10.9.8.7:8765")
                .rfind("HTTP/1.1 101", 0),
            0u);
  RawClient foxglove(server.port());
  EXPECT_EQ(foxglove.Handshake("foxglove.websocket.v1", "https://app.foxglove.dev")
                .rfind("HTTP/1.1 101", 0),
            0u);
  RawClient lookalike(server.port());
  EXPECT_EQ(lookalike.Handshake("foxglove.websocket.v1", "https://evilfoxglove.dev")
                .rfind("HTTP/1.1 403", 0),
            0u);
}

TEST(ViewServer, GreetsAndSendsOnlyWhatWasSubscribed) {
  ViewServer server(Options(), Quiet());
  RawClient c(server.port());
  ASSERT_EQ(c.Handshake().rfind("HTTP/1.1 101", 0), 0u);
  const json info = c.ReadText();
  EXPECT_EQ(info["op"], "serverInfo");
  EXPECT_EQ(info["capabilities"], json::array({"time"}));
  const json advertise = c.ReadText();
  ASSERT_EQ(advertise["channels"].size(), 2u);
  EXPECT_EQ(advertise["channels"][0]["topic"], "/one");
  EXPECT_EQ(advertise["channels"][0]["encoding"], "json");
  EXPECT_EQ(advertise["channels"][0]["schemaEncoding"], "jsonschema");
  Subscribe(c, 7, 2);
  for (int i = 0; i < 5; ++i) {
    const auto data = NextData(c);
    ASSERT_TRUE(data);
    EXPECT_EQ(data->first, 7u);
    EXPECT_EQ(data->second, "{\"two\":true}");
  }
  c.SendFrame(1, R"({"op":"unsubscribe","subscriptionIds":[7]})");
  // What was in flight when the server read the unsubscribe may still come; then no data (the
  // time messages go on).
  const auto data_within = [&](std::chrono::milliseconds span) {
    int n = 0;
    const auto until = std::chrono::steady_clock::now() + span;
    while (std::chrono::steady_clock::now() < until) {
      const auto f = c.Read(0.05);
      if (f && f->opcode == 2 && !f->payload.empty() && f->payload[0] == 1) ++n;
    }
    return n;
  };
  data_within(std::chrono::milliseconds(300));
  EXPECT_EQ(data_within(std::chrono::milliseconds(300)), 0);
}

TEST(ViewServer, RefusesGarbageUnknownOpsAndPublishingAndStaysUp) {
  ViewServer server(Options(), Quiet());
  auto c = Join(server.port());
  const auto refused = [&](const std::string& text, std::uint8_t opcode = 1) {
    c->SendFrame(opcode, text);
    const json status = c->ReadText();
    EXPECT_EQ(status["op"], "status") << text;
    EXPECT_EQ(status["level"], 2) << text;
    return status["message"].get<std::string>();
  };
  EXPECT_NE(refused("not json at all").find("not a JSON object"), std::string::npos);
  EXPECT_NE(refused("[1,2,3]").find("not a JSON object"), std::string::npos);
  EXPECT_NE(refused(R"({"op":"nope"})").find("unknown op"), std::string::npos);
  EXPECT_NE(refused(R"({"op":"advertise","channels":[]})").find("read-only"), std::string::npos);
  EXPECT_NE(refused(R"({"op":"setParameters","parameters":[]})").find("read-only"),
            std::string::npos);
  EXPECT_NE(refused(std::string("\x01\x00\x00\x00\x00{}", 7), 2).find("binary"), std::string::npos);
  EXPECT_NE(
      refused(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":42}]})").find("no channel"),
      std::string::npos);
  EXPECT_NE(
      refused(R"({"op":"subscribe","subscriptions":[{"id":-1,"channelId":1}]})").find("unsigned"),
      std::string::npos);
  EXPECT_NE(refused(R"({"op":"auvsim.playback","action":"pause"})").find("read-only"),
            std::string::npos);
  EXPECT_EQ(server.counters().refused, 9u);
  Subscribe(*c, 1, 2);  // still served
  EXPECT_TRUE(NextData(*c).has_value());
}

TEST(ViewServer, ClosesAClientThatSendsAHundredMegabyteFrame) {
  ViewServer server(Options(), Quiet());
  auto c = Join(server.port());
  c->SendRaw(RawClient::Header(1, 100u << 20) + std::string(64 << 10, ' '));
  EXPECT_TRUE(c->ClosedWithin(5.0));
  auto next = Join(server.port());  // the server goes on
  Subscribe(*next, 1, 2);
  EXPECT_TRUE(NextData(*next).has_value());
}

TEST(ViewServer, ClosesAClientThatSendsNoWebSocketAtAll) {
  ViewServer server(Options(), Quiet());
  auto c = Join(server.port());
  c->SendRaw(std::string("\xff\xff\xff\xff garbage that is not a frame", 33));
  EXPECT_TRUE(c->ClosedWithin(5.0));
  RawClient http_garbage(server.port());
  http_garbage.SendRaw("\x16\x03\x01 not http\r\n\r\n");
  EXPECT_TRUE(http_garbage.ClosedWithin(6.0));
}

TEST(ViewServer, BoundsTheNumberOfClients) {
  ServerOptions o = Options();
  o.max_clients = 2;
  ViewServer server(std::move(o), Quiet());
  auto a = Join(server.port());
  auto b = Join(server.port());
  RawClient third(server.port());
  EXPECT_EQ(third.Handshake().rfind("HTTP/1.1 503", 0), 0u);
  a.reset();
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  auto again = Join(server.port());  // room again once one left
  EXPECT_EQ(server.counters().clients_accepted, 3u);
}

TEST(ViewServer, CutsOffAClientThatNeverReadsWhileOthersAreServed) {
  ServerOptions o = Options(/*payload_bytes=*/32 << 10);
  o.max_client_buffer = 256u << 10;
  o.stuck_cut_s = 0.5;
  ViewServer server(std::move(o), Quiet());
  RawClient stuck(server.port(), /*rcvbuf=*/4096);
  ASSERT_EQ(stuck.Handshake().rfind("HTTP/1.1 101", 0), 0u);
  Subscribe(stuck, 1, 1);  // 32 kB every 10 ms, never read
  auto reader = Join(server.port());
  Subscribe(*reader, 5, 2);
  std::atomic<int> received{0};
  std::atomic<bool> done{false};
  std::thread t([&] {
    while (!done.load()) {
      if (NextData(*reader)) ++received;
    }
  });
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (server.counters().clients_cut == 0 && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  const int at_cut = received.load();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  done = true;
  t.join();
  EXPECT_EQ(server.counters().clients_cut, 1u);
  EXPECT_GT(server.counters().messages_dropped, 0u);
  EXPECT_GT(at_cut, 10);
  EXPECT_GT(received.load(), at_cut);  // the other client was never held up
}

TEST(ViewServer, ServesThePageAndNothingElse) {
  ViewServer server(Options(), Quiet());
  {
    RawClient c(server.port());
    const std::string r = c.Http("GET", "/");
    EXPECT_EQ(r.rfind("HTTP/1.1 200", 0), 0u) << r;
    EXPECT_NE(r.find("<p>page</p>"), std::string::npos);
  }
  {
    RawClient c(server.port());
    EXPECT_EQ(c.Http("GET", "/../etc/passwd").rfind("HTTP/1.1 404", 0), 0u);
  }
  {
    RawClient c(server.port());
    EXPECT_EQ(c.Http("POST", "/").rfind("HTTP/1.1 405", 0), 0u);
  }
}

TEST(ViewServer, RefusesABadAddressOrAPortInUse) {
  ServerOptions bad = Options();
  bad.address = "not-an-address";
  EXPECT_THROW(ViewServer(std::move(bad), Quiet()), ViewError);
  ServerOptions out_of_range = Options();
  out_of_range.port = 70000;
  EXPECT_THROW(ViewServer(std::move(out_of_range), Quiet()), ViewError);
  ViewServer first(Options(), Quiet());
  ServerOptions same = Options();
  same.port = first.port();
  try {
    ViewServer second(std::move(same), Quiet());
    ADD_FAILURE() << "a second server on port " << first.port();
  } catch (const ViewError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot listen"), std::string::npos) << e.what();
  }
}

// --- a replay's playback ------------------------------------------------------------------------

std::shared_ptr<const ReplayData> TwoVehicles(int seconds) {
  auto d = std::make_shared<ReplayData>();
  d->config.scenario = "two";
  d->config.monitor_hz = 10.0;
  d->config.ids = {1, 2};
  d->config.leader = {{2, 1}};
  d->config.offset = {{2, Vec3(0.0, 5.0, 0.0)}};
  for (int k = 0; k <= seconds * 10; ++k) {
    for (int id = 1; id <= 2; ++id) {
      VehicleTruth v;
      v.id = id;
      v.t = 0.1 * k;
      v.eta(0) = v.t;
      d->truth.push_back(v);
      d->order.push_back(
          {v.t, ReplayData::kTruth, static_cast<std::uint32_t>(d->truth.size() - 1)});
    }
  }
  d->t_end = 0.1 * seconds * 10;
  return d;
}

std::vector<double> VehicleTimes(const std::vector<Message>& out) {
  std::vector<double> t;
  for (const Message& m : out) {
    if (m.channel == kVehicles) t.push_back(json::parse(m.payload)["t"].get<double>());
  }
  return t;
}

TEST(ReplaySource, PlaysPausesAndSeeksItsOwnPlayback) {
  ReplaySource r(TwoVehicles(100), /*speed=*/1000.0);
  std::vector<Message> out;
  r.Poll(Bit(kVehicles) | Bit(kPlayback), out);  // the first poll starts the clock
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  out.clear();
  r.Poll(Bit(kVehicles) | Bit(kPlayback), out);
  EXPECT_GT(VehicleTimes(out).size(), 10u);
  EXPECT_EQ(r.Playback({"pause", 0.0, -1.0}), "");
  out.clear();
  r.Poll(Bit(kVehicles), out);
  const std::uint64_t paused_at = r.TimeNs();
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  out.clear();
  r.Poll(Bit(kVehicles), out);
  EXPECT_EQ(r.TimeNs(), paused_at);
  EXPECT_TRUE(VehicleTimes(out).empty());
  EXPECT_EQ(r.Playback({"seek", 50.0, -1.0}), "");
  out.clear();
  r.Poll(Bit(kVehicles), out);
  EXPECT_EQ(r.TimeNs(), 50000000000u);
  EXPECT_EQ(r.Playback({"play", 0.0, 1.0}), "");
  EXPECT_NE(r.Playback({"rewind", 0.0, -1.0}).find("unknown action"), std::string::npos);
  EXPECT_NE(r.Playback({"seek", std::nan(""), -1.0}).find("finite"), std::string::npos);
}

TEST(ReplaySource, AtFullSpeedShowsEveryTickOnceAndEnds) {
  ReplaySource r(TwoVehicles(10), /*speed=*/1000.0);
  std::vector<Message> out;
  for (int i = 0; i < 200; ++i) {
    r.Poll(Bit(kVehicles) | Bit(kPlayback), out);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  const std::vector<double> t = VehicleTimes(out);
  ASSERT_EQ(t.size(), 101u);  // t = 0.0 .. 10.0
  EXPECT_TRUE(std::is_sorted(t.begin(), t.end()));
  bool ended = false;
  for (const Message& m : out) {
    if (m.channel == kPlayback) ended = ended || json::parse(m.payload)["ended"].get<bool>();
  }
  EXPECT_TRUE(ended);
}

}  // namespace
}  // namespace auvsim::view
