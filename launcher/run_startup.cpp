// `auvsim run`, part 2: waiting for the processes to start. A large run starts its agents in
// waves; a secure start restarts the few that stall in the handshake and retries a start that
// crashed (Fast DDS 2.9.1's handshake race); a start that fails says which processes and why.
#include <fmt/format.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "launcher/programs.hpp"
#include "launcher/run_launcher.hpp"
#include "launcher/run_launcher_detail.hpp"
#include "runtime/startup.hpp"

namespace auvsim::cli {

namespace fs = std::filesystem;
using namespace launcher_detail;  // NOLINT(google-build-using-namespace): the launcher's own

namespace {

/// The last line of `path` that says why a process ended: Fast DDS's assertion or an error
/// line if there is one, else the last non-empty line ("" when there is none).
std::string WhyInLog(const std::string& path) {
  std::ifstream f(path);
  std::string line, last, why;
  while (std::getline(f, line)) {
    if (line.empty()) continue;
    last = line;
    if (line.find("Assertion") != std::string::npos || line.find("error") != std::string::npos ||
        line.find("terminate") != std::string::npos) {
      why = line;
    }
  }
  const std::string& out = why.empty() ? last : why;
  return out.size() > 300 ? out.substr(0, 300) + "..." : out;
}

}  // namespace

/// Waits until all but a few of the processes started so far are ready (or kWaveS passed): a
/// large run starts its agents in waves (docs/design.md "Discovery"). In a secure start, when
/// the last few made no progress for kStuckS while the rest got ready, it restarts them
/// (RestartStuck: each at most kMaxStartRestarts times).
bool RunLauncher::AwaitWave() {
  constexpr double kWaveS = 30.0;
  constexpr double kStuckS = 5.0;
  const bool secure = !security_dir_.empty();
  constexpr std::size_t slack = 2;  // the next wave need not wait for a slow last one
  const double until = std::min(MonotonicNow() + kWaveS, t_launch_ + startup_timeout_s_);
  std::size_t ready_before = 0;
  double last_progress = MonotonicNow();
  while (MonotonicNow() < until && StopSignal().load() == 0) {
    const std::vector<const ReadyFile*> not_ready = NotReadyFiles();
    const std::size_t ready = ready_.size() - not_ready.size();
    if (ready + slack >= ready_.size()) return true;
    if (ready > ready_before) {
      ready_before = ready;
      last_progress = MonotonicNow();
    }
    const std::size_t few = std::max<std::size_t>(2, kSecureWave / 4);
    if (secure && !LargeSecureStart() && not_ready.size() <= few &&
        MonotonicNow() - last_progress > kStuckS) {
      UnstickStuck(not_ready);
      last_progress = MonotonicNow();
    }
    group_.Poll();
    if (!RetryEveryCrashedStart()) return false;
    SleepSeconds(0.1);
  }
  return StopSignal().load() == 0 && MonotonicNow() - t_launch_ < startup_timeout_s_;
}

// ---------------------------------------------------------------------------------------------
// 3. Wait for discovery: every process reports ready once its DDS entities exist and (agents)
// its writers and readers have matched their peers.

bool RunLauncher::WaitReady() {
  // When the last few processes are still not ready this long after the others' last
  // progress (through the server, which progresses in steps, 20 s; in a large secure start
  // only the last StuckFew, after kLargeStuckS), they are stuck (two start-up races of
  // Fast DDS 2.9.1, docs/design.md "Discovery"): unstuck (UnstickStuck: an agent of a secure
  // one-host run joins again, any other process is restarted), each at most kMaxStartRestarts
  // times.
  const bool large = LargeSecureStart();
  const double stuck_s = large ? kLargeStuckS : (server_args_.empty() ? 5.0 : 20.0);
  const bool race_prone = !security_dir_.empty() || !server_args_.empty();
  bool all_ready = false;
  std::size_t ready_before = 0;
  double last_progress = MonotonicNow();
  while (MonotonicNow() - t_launch_ < startup_timeout_s_ && StopSignal().load() == 0) {
    const std::vector<const ReadyFile*> not_ready = NotReadyFiles();
    all_ready = not_ready.empty();
    if (all_ready) break;
    if (ready_.size() - not_ready.size() > ready_before) {
      ready_before = ready_.size() - not_ready.size();
      last_progress = MonotonicNow();
    }
    if (race_prone && not_ready.size() <= StuckFew() && MonotonicNow() - last_progress > stuck_s) {
      UnstickStuck(not_ready);
      last_progress = MonotonicNow();
    }
    group_.Poll();
    if (!RetryEveryCrashedStart()) break;
    SleepSeconds(0.05);
  }
  t_ready_ = MonotonicNow() - t_launch_;
  return all_ready;
}

bool RunLauncher::LargeSecureStart() const {
  return !security_dir_.empty() && sc_.vehicles.size() > kLargeSecureStartVehicles;
}

bool RunLauncher::RetryEveryCrashedStart() {
  bool all = true;
  for (std::size_t i = 0; i < group_.children().size(); ++i) {
    if (!group_.children()[i].running && !RetryCrashedStart(i)) all = false;
  }
  return all;
}

std::vector<const RunLauncher::ReadyFile*> RunLauncher::NotReadyFiles() const {
  std::vector<const ReadyFile*> not_ready;
  for (const ReadyFile& r : ready_) {
    if (!IsReady(r)) not_ready.push_back(&r);
  }
  return not_ready;
}

bool RunLauncher::RetryCrashedStart(std::size_t i) {
  const Child& c = group_.children()[i];
  // A bad scenario or argument fails the same way again; a stop was asked for; an agent
  // that crashed once already, or more than a few of the run's, point at more than a race.
  const bool crashed = c.signal.has_value() ||
                       (c.exit_code && *c.exit_code != kExitOk && *c.exit_code != kExitBadInput);
  const std::size_t most = std::max<std::size_t>(3, ready_.size() / 20);
  const std::string why = WhyInLog(c.spec.log_path);
  if (!crashed || c.restarts > 0 || StopSignal().load() != 0 || crash_restarts_.size() >= most) {
    const std::string reason = c.spec.name + ": " + why;
    if (!why.empty() && std::find(reasons_.begin(), reasons_.end(), reason) == reasons_.end()) {
      reasons_.push_back(reason);
    }
    return false;
  }
  std::fprintf(stderr, "auvsim run: %s %s during start-up (%s): restarting it\n",
               c.spec.name.c_str(), c.Describe().c_str(),
               why.empty() ? "nothing in its log" : why.c_str());
  for (const ReadyFile& r : ready_) {  // what it said before it crashed does not count
    std::error_code ec;
    if (r.child == i) fs::remove(ready_dir_ + "/" + r.name, ec);
  }
  crash_restarts_.push_back(c.spec.name);
  group_.Respawn(i);
  return true;
}

void RunLauncher::RestartStuck(const std::vector<const ReadyFile*>& not_ready) {
  for (const ReadyFile* r : not_ready) {
    const std::size_t i = r->child;
    if (group_.children()[i].restarts >= kMaxStartRestarts || !group_.children()[i].running) {
      continue;
    }
    std::fprintf(stderr,
                 "auvsim run: %s not ready %.0f s after launch, the others ready: restarting "
                 "it (a %s start-up race of Fast DDS 2.9.1, docs/design.md \"Discovery\")\n",
                 group_.children()[i].spec.name.c_str(), MonotonicNow() - t_launch_,
                 server_args_.empty() ? "secure" : "discovery server");
    group_.Signal(i, SIGTERM);
    if (!group_.WaitFor([&](const Child& c) { return &c == &group_.children()[i]; }, 3.0)) {
      group_.Signal(i, SIGKILL);
      group_.WaitFor([&](const Child& c) { return &c == &group_.children()[i]; }, 2.0);
    }
    group_.Respawn(i);
    startup_restarts_.push_back(r->name);
  }
}

std::size_t RunLauncher::StuckFew() const {
  // A large start restarts few (a killed agent can block a hub); joining again kills nothing,
  // but a pause of 30 s is normal late in a large start, and its whole last waves joining
  // again at once doubled the hubs' handshakes (48 of a 250-agent start).
  if (LargeSecureStart()) {
    return RejoinsInPlace() ? kLargeStuckRejoins : kLargeStuckFew;
  }
  return std::max<std::size_t>(2, ready_.size() / 10);
}

void RunLauncher::UnstickStuck(const std::vector<const ReadyFile*>& not_ready) {
  if (RejoinsInPlace()) {
    RejoinStuck(not_ready);
  } else {
    RestartStuck(not_ready);
  }
}

void RunLauncher::RejoinStuck(const std::vector<const ReadyFile*>& not_ready) {
  // The ids after the run's processes' (FirstRejoinId).
  const int last_id = FirstRejoinId() + RejoinIds() - 1;
  std::vector<const ReadyFile*> restart;
  for (const ReadyFile* r : not_ready) {
    const std::size_t i = r->child;
    const Child& c = group_.children()[i];
    if (r->name.rfind("agent_", 0) != 0) {
      restart.push_back(r);
      continue;
    }
    int& id = participant_ids_[""];
    // Not again before a new participant has had as long as the first (kLargeStuckS).
    if (!c.running || r->rejoins >= kMaxStartRestarts || id > last_id ||
        (r->rejoins > 0 && MonotonicNow() - r->rejoined_at < kLargeStuckS)) {
      continue;
    }
    // Written whole, then renamed: the agent never reads half an id.
    const std::string path = RejoinRequestPath(ready_dir_ + "/" + r->name);
    {
      std::ofstream f(path + ".tmp");
      f << id << '\n';
    }
    std::error_code ec;
    fs::rename(path + ".tmp", path, ec);
    if (ec) continue;
    std::fprintf(stderr,
                 "auvsim run: %s not ready %.0f s after launch, the others ready: it joins "
                 "again as participant id %d, keeping its first participant (a secure start-up "
                 "race of Fast DDS 2.9.1, docs/design.md \"DDS-Security\")\n",
                 c.spec.name.c_str(), MonotonicNow() - t_launch_, id);
    ++id;
    startup_rejoins_.push_back(r->name);
    ReadyFile& m = ready_[static_cast<std::size_t>(r - ready_.data())];
    ++m.rejoins;
    m.rejoined_at = MonotonicNow();
  }
  if (!restart.empty()) RestartStuck(restart);
}

bool RunLauncher::IsReady(const ReadyFile& r) const {
  std::error_code ec;
  return fs::exists(ready_dir_ + "/" + r.name, ec);
}

/// The processes without a ready file: the first few by name (with their hosts) and how many
/// in all ("agent_7, agent_9 (2 of 63)", "agent_5 on h3 (1 of 8)").
std::string RunLauncher::NotReady() const {
  constexpr std::size_t kNamed = 8;
  std::string out;
  std::size_t missing = 0;
  for (const ReadyFile& r : ready_) {
    if (IsReady(r)) continue;
    if (++missing > kNamed) continue;
    out += (out.empty() ? "" : ", ") + r.name;
    if (!r.host.empty()) out += " on " + r.host;
  }
  if (missing > kNamed) out += ", ...";
  return out + " (" + std::to_string(missing) + " of " + std::to_string(ready_.size()) + ")";
}

void RunLauncher::StartupFailed() {
  for (const Child& c : group_.children()) {
    if (!c.running) reasons_.push_back(c.spec.name + " " + c.Describe() + " during start-up");
  }
  if (reasons_.empty() && StopSignal().load() == 0) {
    reasons_.push_back(fmt::format("discovery did not complete within {:.0f} s; not ready: {}",
                                   startup_timeout_s_, NotReady()));
  }
  if (StopSignal().load() != 0) reasons_.push_back("interrupted during start-up");
  rc_ = kExitMiddleware;
  for (const Child& c : group_.children()) {
    if (c.exit_code == kExitBadInput) rc_ = kExitBadInput;
  }
}

}  // namespace auvsim::cli
