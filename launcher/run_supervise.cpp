// `auvsim run`, part 3: supervising the running processes (progress, resources, deaths), the
// orderly stop and the record of how every process ended (summary.json).
#include <fmt/format.h>

#include <algorithm>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "launcher/programs.hpp"
#include "launcher/run_launcher.hpp"
#include "launcher/run_launcher_detail.hpp"
#include "launcher/run_summary.hpp"
#include "launcher/run_truth.hpp"

namespace auvsim::cli {

namespace fs = std::filesystem;
using namespace launcher_detail;  // NOLINT(google-build-using-namespace): the launcher's own

// ---------------------------------------------------------------------------------------------
// 4. Supervise until the agents finish (duration) or a stop is requested.

void RunLauncher::Supervise(double epoch) {
  double next_sample = MonotonicNow();
  double next_progress = MonotonicNow();
  for (;;) {
    if (o_.on_progress && MonotonicNow() >= next_progress) {
      next_progress += 1.0;
      o_.on_progress((UnixNow() - epoch) * o_.time_scale, duration_);
    }
    // Resource use of every process, every 2 s: memory growth and CPU per process.
    if (MonotonicNow() >= next_sample) {
      next_sample += 2.0;
      SampleResources(epoch);
    }
    if (StopSignal().load() != 0) {
      reasons_.push_back(std::string("stopped by ") + strsignal(StopSignal().load()));
      return;
    }
    if (HandleExits(epoch)) return;
    bool agents_running = false;
    for (const Child& c : group_.children())
      agents_running = agents_running || (c.running && IsAgent(c));
    if (!agents_running) return;
    SleepSeconds(0.05);
  }
}

void RunLauncher::SampleResources(double epoch) {
  group_.NoteShmSegments();
  const double t_sim = (UnixNow() - epoch) * o_.time_scale;
  for (Child& c : group_.children()) {
    if (!c.running) continue;
    if (c.spec.program_arg > 0) {
      // Through a host's command: /proc describes the program only if that command exec'd it
      // (`ip netns exec` does; `ssh` runs it elsewhere and stays the pid).
      const fs::path path = c.spec.argv[c.spec.program_arg];
      std::error_code ec;
      const fs::path real = fs::canonical(path, ec);  // a symlink's target is what runs
      const std::string program = (ec ? path : real).filename().string();
      const std::string exe = ProcExeName(c.pid);
      if (exe != program) {
        c.resources_unavailable = "pid " + std::to_string(c.pid) + " runs '" + exe +
                                  "' (the host's command), not " + program;
        continue;
      }
    }
    const ProcStats st = ReadProcStats(c.pid);
    if (!st.ok) continue;
    if (c.rss_first_kb == 0 && t_sim >= 0.0) {
      c.rss_first_kb = st.rss_kb;
      c.rss_first_t = t_sim;
    }
    c.rss_last_kb = st.rss_kb;
    c.rss_last_t = t_sim;
    if (t_sim >= 0.0) c.rss_samples.emplace_back(t_sim, st.rss_kb);
    c.rss_max_kb = std::max(c.rss_max_kb, st.rss_kb);
    c.cpu_s = st.cpu_s;
  }
}

bool RunLauncher::HandleExits(double epoch) {
  bool stop_run = false;
  for (std::size_t i : group_.Poll()) {
    Child& c = group_.children()[i];
    if (!c.Failed()) continue;
    const double t_sim = (UnixNow() - epoch) * o_.time_scale;
    const std::string what =
        fmt::format("{} (pid {}{}) {} at t = {:.1f} s", c.spec.name, c.pid,
                    c.spec.host.empty() ? "" : ", host " + c.spec.host, c.Describe(), t_sim);
    std::fprintf(stderr, "\nauvsim run: %s\n", what.c_str());
    reasons_.push_back(what);
    if (o_.on_death == "stop") {
      stop_run = true;
    } else if (o_.on_death == "restart" && IsAgent(c)) {
      std::fprintf(stderr, "auvsim run: restarting %s\n", c.spec.name.c_str());
      group_.Respawn(i);
    }
  }
  return stop_run;
}

// ---------------------------------------------------------------------------------------------
// 5. Orderly stop: agents, then the emulator (it publishes its final counters and event log and
// waits until the monitor has them), then the monitor, which after its duration keeps
// recording until told (--linger) and then writes the run directory.

void RunLauncher::OrderlyStop() {
  const auto is_monitor = [](const Child& c) { return c.spec.name == "formation_monitor"; };
  const auto is_emulator = [](const Child& c) { return c.spec.name == "link_emulator"; };
  group_.SignalIf(SIGTERM, IsAgent);
  group_.WaitFor(IsAgent, 5.0);
  group_.SignalIf(SIGTERM, is_emulator);
  group_.WaitFor(is_emulator, 5.0);
  group_.SignalIf(SIGTERM, is_monitor);
  group_.WaitFor(is_monitor, 15.0);
}

void RunLauncher::StopEverything() {
  // The discovery server last; SIGINT is its orderly stop (it removes its shared memory).
  const auto is_server = [](const Child& c) { return c.spec.name == "discovery_server"; };
  group_.SignalIf(SIGINT, is_server);
  group_.WaitFor(is_server, 5.0);
  group_.SignalIf(SIGTERM, Any);
  if (!group_.WaitFor(Any, 10.0)) {
    group_.SignalIf(SIGKILL, Any);
    group_.WaitFor(Any, 5.0);
  }
  for (const Child& c : group_.children()) {
    if (c.Failed() && rc_ == kExitOk) rc_ = kExitRunFailed;
  }
  // What killed children left in /dev/shm (a clean exit leaves nothing).
  if (const std::size_t n = group_.CleanShm(domain_, span_, launch_unix_); n > 0) {
    std::printf("removed %zu shared-memory file(s) left by killed processes\n", n);
  }
  if (!reasons_.empty() && rc_ == kExitOk) rc_ = kExitRunFailed;
}

// ---------------------------------------------------------------------------------------------
// 6. Record how every process ended, in summary.json (written by the monitor).

void RunLauncher::WriteSummary() {
  const std::string summary_path = dir_ + "/summary.json";
  nlohmann::json summary = nlohmann::json::object();
  if (std::ifstream f(summary_path); f) {
    try {
      f >> summary;
    } catch (const std::exception&) {
      summary = nlohmann::json::object();
    }
  }
  summary["processes"] = ProcessesJson(group_.children());
  AddRejections(dir_, group_.children(), summary);
  if (!reasons_.empty()) summary["complete"] = false;  // a saturated run is complete, but failed
  miss_rate_ = AddSaturation(dir_, group_.children(), o_.max_miss_rate, summary);
  summary["truth"] = TruthAccounting(CountTruth(dir_, VehicleIds(sc_)));
  if (o_.max_miss_rate >= 0.0 && miss_rate_ > o_.max_miss_rate) {
    reasons_.push_back(
        fmt::format("deadline-miss rate {:.3f} % above the limit {:.3f} % "
                    "(--max-miss-rate)",
                    miss_rate_ * 100.0, o_.max_miss_rate * 100.0));
    if (rc_ == kExitOk) rc_ = kExitRunFailed;
  }
  summary["launcher"] = {{"domain", domain_},
                         {"time_scale", o_.time_scale},
                         {"startup_s", t_ready_},
                         {"on_death", o_.on_death},
                         {"secure", !security_dir_.empty()},
                         {"problems", reasons_},
                         {"startup_restarts", startup_restarts_},
                         {"startup_rejoins", startup_rejoins_},
                         {"startup_crash_restarts", crash_restarts_}};
  if (!hosts_.empty()) summary["launcher"]["hosts"] = fs::absolute(o_.hosts_file).string();
  WriteAtomically(summary_path, summary.dump(2) + "\n");
  std::error_code ec;
  fs::remove_all(ready_dir_, ec);
  ReleaseDomain(lock_fd_);
  lock_fd_ = -1;
}

void RunLauncher::PrintOutcome() {
  std::printf("\nrun directory: %s\n", dir_.c_str());
  for (const Child& c : group_.children()) {
    if (c.Failed()) std::printf("  %s: %s\n", c.spec.name.c_str(), c.Describe().c_str());
  }
  std::printf("deadline misses: %.3f %% over all agents\n", miss_rate_ * 100.0);
  for (const std::string& r : reasons_) std::printf("problem: %s\n", r.c_str());
  std::printf("%s\n", rc_ == kExitOk ? "run completed" : "run FAILED");
}

}  // namespace auvsim::cli
