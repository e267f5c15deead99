// The live view of a distributed run, inside the formation monitor (`auvsim run --view`): the
// monitor's thread hands over what it records (Offer*), the view's server thread turns it into
// messages (view/feed.hpp) and sends them. The monitor's side only copies under a mutex held
// for the copy: it never waits for a client. While no client is connected, truth and link
// events are not even copied (one atomic load per drain); link reports, medium reports and
// events are kept (a few a second) so that a client connecting later sees them.
#pragma once

#include <spdlog/logger.h>

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "common/base/messages.hpp"
#include "common/model/scenario.hpp"
#include "view/server.hpp"

namespace auvsim::view {

struct LiveOptions {
  std::string address = "127.0.0.1";
  int port = 8765;       // 0: any free port
  std::string page_dir;  // the page's files (FindPageDir())
};

/// The page's files next to the running executable (<exe dir>/../share/auvsim/view), or empty.
std::string FindPageDir();

/// The page's files (index.html, view.js, view.css) as the server serves them. Throws
/// ViewError naming what is missing.
std::map<std::string, PageFile> LoadPage(const std::string& dir);

class LiveView {
 public:
  /// Starts the server. Throws ViewError (bad address, port in use, no page).
  LiveView(const Scenario& scenario, const LiveOptions& options,
           std::shared_ptr<spdlog::logger> log);
  ~LiveView();
  LiveView(const LiveView&) = delete;
  LiveView& operator=(const LiveView&) = delete;

  [[nodiscard]] int port() const { return server_->port(); }
  /// http://ADDRESS:PORT/ (brackets around an IPv6 address).
  [[nodiscard]] std::string url() const;

  /// What the monitor drained, as it records it. Never blocks on a client.
  void Offer(const std::vector<VehicleTruth>& truth, const std::vector<LinkStatsSample>& links,
             const std::vector<LinkEvent>& link_events);
  void Offer(const RunEvent& event);
  void Offer(const MediumStatsSample& medium);
  /// Closes every client and stops the server.
  void Stop();
  [[nodiscard]] ServerCounters counters() const { return server_->counters(); }

 private:
  class Source;
  std::string address_;
  std::shared_ptr<Source> source_;
  std::unique_ptr<ViewServer> server_;
};

}  // namespace auvsim::view
