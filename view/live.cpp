#include "view/live.hpp"

#include <filesystem>
#include <fstream>
#include <iterator>
#include <mutex>
#include <optional>
#include <sstream>
#include <utility>

#include "view/channels.hpp"
#include "view/feed.hpp"

namespace auvsim::view {
namespace {

namespace fs = std::filesystem;

// What waits for the server's thread, bounded: the thread drains it every poll (50 ms), so only
// a stalled server comes near these; then the oldest go.
constexpr std::size_t kMaxTruth = 100000;
constexpr std::size_t kMaxLinks = 20000;
constexpr std::size_t kMaxLinkEvents = 200000;
constexpr std::size_t kMaxEvents = 1000;

template <class T>
void Bound(std::vector<T>& v, std::size_t max) {
  if (v.size() > max) v.erase(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() - max));
}

std::string Slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  if (!f) throw ViewError("view: cannot read the page file " + p.string());
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

}  // namespace

std::string FindPageDir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return {};
  const fs::path dir = exe.parent_path() / ".." / "share" / "auvsim" / "view";
  if (!fs::exists(dir / "index.html", ec)) return {};
  return fs::weakly_canonical(dir, ec).string();
}

std::map<std::string, PageFile> LoadPage(const std::string& dir) {
  if (dir.empty()) {
    throw ViewError(
        "view: the page (share/auvsim/view/index.html) is not next to the executable: "
        "build the target auvsim_share");
  }
  std::map<std::string, PageFile> files;
  const std::string html = Slurp(fs::path(dir) / "index.html");
  files["/"] = PageFile{"text/html; charset=utf-8", html};
  files["/index.html"] = files["/"];
  files["/view.js"] = PageFile{"text/javascript; charset=utf-8", Slurp(fs::path(dir) / "view.js")};
  files["/view.css"] = PageFile{"text/css; charset=utf-8", Slurp(fs::path(dir) / "view.css")};
  return files;
}

/// The source all clients of a live run share: an inbox the monitor fills, a feed the server's
/// thread runs.
class LiveView::Source final : public view::Source {
 public:
  explicit Source(FeedConfig config) : feed_(std::move(config)) {}

  std::atomic<bool> active{false};  // some client is connected

  void Offer(const std::vector<VehicleTruth>& truth, const std::vector<LinkStatsSample>& links,
             const std::vector<LinkEvent>& link_events) {
    const bool on = active.load(std::memory_order_relaxed);
    if (!on && links.empty()) return;
    std::lock_guard lock(mutex_);
    in_.links.insert(in_.links.end(), links.begin(), links.end());
    Bound(in_.links, kMaxLinks);
    if (!on) return;
    in_.truth.insert(in_.truth.end(), truth.begin(), truth.end());
    Bound(in_.truth, kMaxTruth);
    in_.link_events.insert(in_.link_events.end(), link_events.begin(), link_events.end());
    Bound(in_.link_events, kMaxLinkEvents);
  }
  void Offer(const RunEvent& e) {
    std::lock_guard lock(mutex_);
    in_.events.push_back(e);
    Bound(in_.events, kMaxEvents);
  }
  void Offer(const MediumStatsSample& m) {
    std::lock_guard lock(mutex_);
    in_.medium = m;
  }

  void Poll(ChannelSet wanted, std::vector<Message>& out) override {
    feed_.SetWanted(wanted);
    Ingest();
    feed_.Take(out);
  }
  [[nodiscard]] std::uint64_t TimeNs() const override { return LogTimeNs(feed_.newest_t()); }
  /// What arrived so far first: a client connecting sees the events before it connected.
  void Latched(std::uint32_t channel, std::vector<Message>& out) override {
    Ingest();
    feed_.Latched(channel, out);
  }

 private:
  /// Feeds what the monitor handed over; the messages wait in the feed for the next Poll.
  void Ingest() {
    {
      std::lock_guard lock(mutex_);
      std::swap(in_, work_);
    }
    for (const RunEvent& e : work_.events) feed_.Add(e);
    for (const LinkStatsSample& l : work_.links) feed_.Add(l);
    if (work_.medium) feed_.Add(*work_.medium);
    for (const LinkEvent& e : work_.link_events) feed_.Add(e);
    for (const VehicleTruth& v : work_.truth) feed_.Add(v);
    work_.clear();
  }

  struct Inbox {
    std::vector<VehicleTruth> truth;
    std::vector<LinkStatsSample> links;
    std::vector<LinkEvent> link_events;
    std::vector<RunEvent> events;
    std::optional<MediumStatsSample> medium;
    void clear() {
      truth.clear();
      links.clear();
      link_events.clear();
      events.clear();
      medium.reset();
    }
  };
  std::mutex mutex_;
  Inbox in_;    // filled by the monitor's thread, under mutex_
  Inbox work_;  // the server thread's
  ViewFeed feed_;
};

LiveView::LiveView(const Scenario& scenario, const LiveOptions& options,
                   std::shared_ptr<spdlog::logger> log)
    : address_(options.address), source_(std::make_shared<Source>(FeedConfigFor(scenario))) {
  ServerOptions so;
  so.address = options.address;
  so.port = options.port;
  so.name = "auvsim live view: " + scenario.name;
  so.metadata = {{"mode", "live"},
                 {"scenario", scenario.name},
                 {"duration_s", std::to_string(scenario.duration_s)},
                 {"vehicles", std::to_string(scenario.vehicles.size())}};
  so.channels = ViewChannels(false);
  so.files = LoadPage(options.page_dir);
  so.shared = source_;
  std::weak_ptr<Source> weak = source_;
  so.on_clients = [weak](std::size_t clients) {
    if (const auto s = weak.lock()) s->active.store(clients > 0);
  };
  server_ = std::make_unique<ViewServer>(std::move(so), std::move(log));
}

LiveView::~LiveView() { Stop(); }

std::string LiveView::url() const {
  const bool v6 = address_.find(':') != std::string::npos;
  return "http://" + (v6 ? "[" + address_ + "]" : address_) + ":" + std::to_string(port()) + "/";
}

void LiveView::Offer(const std::vector<VehicleTruth>& truth,
                     const std::vector<LinkStatsSample>& links,
                     const std::vector<LinkEvent>& link_events) {
  source_->Offer(truth, links, link_events);
}
void LiveView::Offer(const RunEvent& event) { source_->Offer(event); }
void LiveView::Offer(const MediumStatsSample& medium) { source_->Offer(medium); }
void LiveView::Stop() { server_->Stop(); }

}  // namespace auvsim::view
