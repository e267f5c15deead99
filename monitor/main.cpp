// formation_monitor: records the run durably and shows the formation error live.
//   formation_monitor --domain N --scenario FILE [--epoch UNIX_S] [--time-scale X]
//                     [--out DIR] [--duration S] [--transport profile|shm|loopback|udp]
//                     [--participant-profile NAME] [--linger S] [--view PORT [--view-address A]]
// Writes DIR/recording.sqlite while running (WAL, committed at least every second), then the
// run directory (trajectory.csv, summary.json, scenario.yaml) through WriteRunDirectory.
// Prints once per second: t=…s leader_err=…m worst_pair=…m (id) delivery=…% overruns=…
// misses=…% (slowest id: …%), the deadline-miss rate over all agents and the worst agent's.
// Events recorded (common/run_record.hpp RunEvent): every link_command seen (kind
// link_command: selector, profile, start, end, issuer; link_command_refused when it cannot
// apply: bad selector or profile, the emulator refuses it too) and every change of a link's
// reported profile (kind link_profile: link, from, to, at the report's time).
// With --view, serves the live view (view/live.hpp: the page and the Foxglove WebSocket protocol)
// on ADDRESS:PORT and writes its address to DIR/view.json; the view only reads what is recorded.
// Exit status: 0 ok, 1 run directory not written, 2 configuration error (also: the view cannot
// listen), 3 middleware error.
#include <fmt/format.h>
#include <spdlog/cfg/env.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "common/config.hpp"
#include "common/leader_input.hpp"
#include "common/link_schedule.hpp"
#include "common/run_output.hpp"
#include "idl/bridge/participant.hpp"
#include "monitor/monitor_node.hpp"
#include "recording/formation_status.hpp"
#include "recording/recording.hpp"
#include "runtime/exit_status.hpp"
#include "runtime/process_cli.hpp"
#include "runtime/signals.hpp"
#include "runtime/sim_clock.hpp"
#include "runtime/startup.hpp"
#include "view/live.hpp"

namespace {

constexpr int kExitOutput = auvsim::kExitRunFailed;  // the run directory was not written
constexpr int kExitConfig = auvsim::kExitBadInput;
using auvsim::kExitMiddleware;
constexpr auto kPoll = std::chrono::milliseconds(50);          // drain / stop check period
constexpr auto kCommitEvery = std::chrono::milliseconds(500);  // < 1 s: SIGKILL loses < 1 s
constexpr auto kStatusEvery = std::chrono::seconds(1);

std::atomic<bool>& g_stop = auvsim::StopFlag();

void PrintStatus(const auvsim::FormationStatus& st, double t_now) {
  const auto metres = [](const std::optional<double>& v) {
    return v ? fmt::format("{:.3f}", *v) : std::string("-");
  };
  std::string line =
      fmt::format("t={:.1f}s leader_err={}m worst_pair={}m ({})", t_now, metres(st.leader_err),
                  metres(st.worst_pair), st.worst_pair ? std::to_string(st.worst_pair_id) : "-");
  line += " delivery=" + (st.delivery ? fmt::format("{:.1f}", *st.delivery * 100.0) : "-") + "%";
  line += fmt::format(" overruns={}", st.overruns);
  if (st.miss_rate) line += fmt::format(" misses={:.2f}%", *st.miss_rate * 100.0);
  if (st.slowest_id != 0) {
    line += fmt::format(" (slowest {}: {:.2f}%)", st.slowest_id, st.slowest_miss_rate * 100.0);
  }
  if (st.unintended_gaps > 0) line += fmt::format(" unintended_gaps={}", st.unintended_gaps);
  fmt::print("{}\n", line);
  std::fflush(stdout);
}

/// One line for the events table: "#seq from 'issuer': links SEL, profile P, start T, duration D".
/// The profile a command asks for: its name, "inline" for an inline profile without a name,
/// empty for a clear.
std::string CommandProfile(const auvsim::LinkCommand& c) {
  if (c.profile_yaml.empty()) return "";
  if (c.profile_yaml.find('\n') == std::string::npos &&
      c.profile_yaml.find(": ") == std::string::npos) {
    return c.profile_yaml;
  }
  const auto at = c.profile_yaml.find("name:");
  if (at == std::string::npos) return "inline";
  std::string name = c.profile_yaml.substr(at + 5, c.profile_yaml.find('\n', at) - at - 5);
  name.erase(0, name.find_first_not_of(" '\""));
  name.erase(name.find_last_not_of(" '\"") + 1);
  return name;
}

/// The link_command event: from its start (now, if it is in the past) for its duration.
auvsim::RunEvent CommandEvent(const auvsim::LinkCommand& c, double t_now) {
  auvsim::RunEvent e;
  e.t = c.start_t < t_now ? t_now : c.start_t;
  e.kind = "link_command";
  e.link = c.selector;
  e.to = CommandProfile(c);
  if (c.duration_s > 0.0) e.t_end = e.t + c.duration_s;
  e.issuer = "link_command #" + std::to_string(c.cmd_seq) + " from '" + c.issuer + "'";
  e.text =
      e.issuer + ": links " + c.selector + ", profile " + (e.to.empty() ? "clear" : e.to) +
      ", start " + (c.start_t < 0.0 ? std::string("now") : fmt::format("{:.3f}", c.start_t)) +
      ", duration " +
      (c.duration_s > 0.0 ? fmt::format("{:.3f}", c.duration_s) : std::string("until cleared"));
  return e;
}

/// Why the emulator will refuse `c` (the same checks, common/link_schedule.hpp), or empty.
std::string RefusalOf(const auvsim::LinkCommand& c, const std::vector<auvsim::LinkKey>& links,
                      const std::vector<std::filesystem::path>& dirs) {
  const auvsim::LinkSelection sel = auvsim::SelectLinks(c.selector, links);
  if (!sel.ok()) return sel.error;
  if (c.profile_yaml.empty()) return {};
  try {
    auvsim::ParseProfileArgument(c.profile_yaml, dirs, "link_command");
  } catch (const std::exception& e) {
    std::string why = e.what();
    for (char& ch : why) {
      if (ch == '\n') ch = ';';
    }
    return "bad profile: " + why;
  }
  return {};
}

/// One recording session of a live run: drains the monitor node into the recording, tracks
/// the formation for the status line, and records what happened as events.
class Session {
 public:
  Session(const auvsim::Scenario& scenario, const std::string& scenario_path,
          auvsim::RecordingWriter& rec, auvsim::MonitorNode& node, const auvsim::SimClock& clock,
          std::shared_ptr<spdlog::logger> log, auvsim::view::LiveView* view)
      : rec_(rec),
        node_(node),
        view_(view),
        clock_(clock),
        log_(std::move(log)),
        tracker_(scenario, scenario.monitor_hz),
        scenario_links_(auvsim::ScenarioLinks(scenario)),
        profile_dirs_(auvsim::ProfileSearchDirs(scenario_path)) {}

  /// Records until the duration (0: never), a stop request or a signal; returns why it ended
  /// ("duration", "run_control", "signal"). After the duration it lingers (at most linger_s
  /// wall seconds) so the emulator's final counters still arrive.
  std::string Run(double duration, double linger_s) {
    Event({clock_.Now(), "monitor_start", "recording started"});
    std::string end_reason = "signal";
    std::optional<std::chrono::steady_clock::time_point> linger_until;
    auto last_commit = std::chrono::steady_clock::now();
    auto next_status = last_commit + kStatusEvery;
    while (!g_stop.load()) {
      if (node_.stop_requested()) return Ended("run_control");
      if (duration > 0.0 && clock_.Now() >= duration) {
        end_reason = "duration";
        const auto now = std::chrono::steady_clock::now();
        if (linger_s <= 0.0) break;
        if (!linger_until) {
          linger_until = now + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                   std::chrono::duration<double>(linger_s));
        } else if (now >= *linger_until) {
          log_->warn("no stop {} s after the duration; stopping", linger_s);
          break;
        }
      }
      std::this_thread::sleep_for(kPoll);
      Drain();
      const auto now = std::chrono::steady_clock::now();
      if (now - last_commit >= kCommitEvery) {
        rec_.Commit();
        last_commit = now;
      }
      if (now >= next_status) {
        PrintStatus(tracker_.Status(), clock_.Now());
        next_status += kStatusEvery;
        if (next_status < now) next_status = now + kStatusEvery;
      }
    }
    return Ended(end_reason);
  }

 private:
  /// Records an event (and shows it in the view).
  void Event(const auvsim::RunEvent& e) {
    rec_.Event(e);
    if (view_ != nullptr) view_->Offer(e);
  }

  /// The last drain (what is still in the readers' queues) and the session's counters.
  std::string Ended(const std::string& end_reason) {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    Drain();
    const auto st = tracker_.Status();
    PrintStatus(st, clock_.Now());
    Event({clock_.Now(), "monitor_stop", end_reason});
    rec_.SetMeta("truth_gaps", std::to_string(st.truth_gaps));
    RecordTruthGaps();
    rec_.SetMeta("link_events", std::to_string(events_recorded_));
    rec_.SetMeta("link_event_batches_lost", std::to_string(lost_event_batches_));
    return end_reason;
  }

  void Drain() {
    truth_.clear();
    links_.clear();
    commands_.clear();
    node_.Drain(truth_, links_, commands_);
    RecordEventLog();
    for (const auto& c : commands_) RecordCommand(c);
    for (const auto& v : truth_) {
      rec_.Insert(v);
      tracker_.Add(v);
    }
    for (const auto& l : links_) RecordLinkStats(l);
    const auto medium = node_.TakeMedium();
    if (medium) rec_.SetMedium(*medium);
    if (view_ != nullptr) {  // what was recorded, after it was
      view_->Offer(truth_, links_, link_events_);
      if (medium) view_->Offer(*medium);
    }
  }

  /// One truth_gap event per vehicle whose recording misses samples, at its first gap.
  void RecordTruthGaps() {
    for (const auto& [id, g] : tracker_.truth_gaps()) {
      Event({g.first_t, "truth_gap",
             "vehicle " + std::to_string(id) + ": " + std::to_string(g.missing) +
                 " truth sample(s) missing in " + std::to_string(g.gaps) + " gap(s), the longest " +
                 fmt::format("{:.3f}", g.longest_s) + " s between samples"});
    }
  }

  void RecordEventLog() {
    link_events_.clear();
    node_.DrainEvents(link_events_, lost_event_batches_);
    for (const auto& e : link_events_) rec_.Insert(e);
    events_recorded_ += link_events_.size();
    if (lost_event_batches_ > lost_reported_) {
      Event({clock_.Now(), "link_events_lost",
             std::to_string(lost_event_batches_ - lost_reported_) +
                 " batch(es) of the per-sample event log lost"});
      log_->warn("event log: {} batch(es) lost", lost_event_batches_ - lost_reported_);
      lost_reported_ = lost_event_batches_;
    }
  }

  void RecordCommand(const auvsim::LinkCommand& c) {
    const double t = clock_.Now();
    const auvsim::RunEvent e = CommandEvent(c, t);
    Event(e);
    log_->info("{}", e.text);
    if (const std::string why = RefusalOf(c, scenario_links_, profile_dirs_); !why.empty()) {
      Event({t, "link_command_refused", "#" + std::to_string(c.cmd_seq) + ": " + why});
      log_->warn("link_command #{} will be refused: {}", c.cmd_seq, why);
    }
  }

  /// Records the report; a change of the link's reported profile is a link_profile event.
  void RecordLinkStats(const auvsim::LinkStatsSample& l) {
    rec_.Insert(l);
    tracker_.Add(l);
    auto [it, first] = link_profile_.try_emplace({l.src, l.dst}, l.profile);
    if (first || it->second == l.profile) return;
    auvsim::RunEvent e;
    e.t = l.t;
    e.kind = "link_profile";
    e.link = auvsim::LinkName({l.src, l.dst});
    e.from = it->second;
    e.to = l.profile;
    e.issuer = "link_stats";
    e.text = e.link + ": " + e.from + " -> " + e.to;
    Event(e);
    log_->info("t={:.3f} s: link {}", l.t, e.text);
    it->second = l.profile;
  }

  auvsim::RecordingWriter& rec_;
  auvsim::MonitorNode& node_;
  auvsim::view::LiveView* view_;  // nullptr: no --view
  const auvsim::SimClock& clock_;
  std::shared_ptr<spdlog::logger> log_;
  auvsim::FormationTracker tracker_;
  const std::vector<auvsim::LinkKey> scenario_links_;
  const std::vector<std::filesystem::path> profile_dirs_;
  std::vector<auvsim::VehicleTruth> truth_;
  std::vector<auvsim::LinkStatsSample> links_;
  std::vector<auvsim::LinkCommand> commands_;
  std::vector<auvsim::LinkEvent> link_events_;
  std::uint64_t lost_event_batches_ = 0, lost_reported_ = 0, events_recorded_ = 0;
  std::map<std::pair<int, int>, std::string> link_profile_;  // last reported, per link
};

struct MonitorOptions {
  auvsim::ProcessCli cli;
  double duration = -1.0;
  double linger_s = 0.0;
  std::string out_dir;
  int view_port = -1;  // < 0: no live view
  std::string view_address = "127.0.0.1";
};

/// Creates the recording and writes the run's meta data. Throws on failure.
std::unique_ptr<auvsim::RecordingWriter> OpenRecording(const MonitorOptions& o,
                                                       const auvsim::Scenario& scenario) {
  std::filesystem::create_directories(o.out_dir);
  auto rec = std::make_unique<auvsim::RecordingWriter>(
      (std::filesystem::path(o.out_dir) / "recording.sqlite").string());
  rec->SetMeta("scenario", scenario.name);
  rec->SetMeta("scenario_file", scenario.source_file);
  rec->SetMeta("epoch", fmt::format("{:.6f}", o.cli.epoch));
  rec->SetMeta("time_scale", fmt::format("{:.6f}", o.cli.time_scale));
  rec->SetMeta("domain", std::to_string(o.cli.domain));
  rec->SetMeta("duration_s", fmt::format("{:.3f}", o.duration));
  rec->SetMeta("monitor_hz", fmt::format("{:.3f}", scenario.monitor_hz));
  rec->SetMeta("record_hz", fmt::format("{:.3f}", scenario.record_hz));
  rec->SetMeta("complete", "0");
  rec->Commit();
  return rec;
}

/// Records the live run; returns the exit status (0, or kExitMiddleware), `end_reason` why
/// the recording ended.
int Record(MonitorOptions& o, const auvsim::Scenario& scenario, auvsim::RecordingWriter& rec,
           const std::shared_ptr<spdlog::logger>& log, auvsim::view::LiveView* view,
           std::string& end_reason) {
  auvsim::SimClock clock(o.cli.epoch, o.cli.time_scale);  // re-epoched under the launcher
  try {
    const auvsim::dds::ParticipantOptions options =
        auvsim::ParticipantFromCli(o.cli, "formation_monitor", "formation_monitor");
    auvsim::MonitorChecks checks;  // what is accepted from the wire
    for (const auto& v : scenario.vehicles) checks.ids.insert(v.id);
    for (const auto& l : auvsim::ScenarioLinks(scenario)) checks.links.insert({l.src, l.dst});
    checks.clock = &clock;
    checks.max_future_s = auvsim::ClockToleranceS(scenario.step_s, o.cli.time_scale);
    checks.truth_period_s = 1.0 / scenario.monitor_hz;
    auvsim::MonitorNode node(options, log, checks);
    auvsim::TouchReadyFile(o.cli.ready_file);
    if (!o.cli.epoch_file.empty()) {
      if (!auvsim::WaitForEpochFile(o.cli.epoch_file, g_stop, o.cli.epoch_timeout_s, o.cli.epoch)) {
        log->error("no epoch in {}", o.cli.epoch_file);
        end_reason.clear();  // nothing was recorded: no run directory
        return g_stop.load() ? 0 : kExitMiddleware;
      }
      clock.Reset(o.cli.epoch, o.cli.time_scale);
      rec.SetMeta("epoch", fmt::format("{:.6f}", o.cli.epoch));
      rec.Commit();
    }
    log->info("scenario '{}', domain {}, epoch {:.3f}, time scale {}, recording {}", scenario.name,
              o.cli.domain, o.cli.epoch, o.cli.time_scale, rec.path());
    Session session(scenario, o.cli.scenario_path, rec, node, clock, log, view);
    end_reason = session.Run(o.duration, o.linger_s);
    node.rejections().WriteJson(o.cli.stats_out);
  } catch (const auvsim::dds::MiddlewareError& e) {
    log->error("middleware: {}", e.what());
    rec.Event(clock.Now(), "monitor_error", e.what());
    rec.Close();
    return kExitMiddleware;
  }
  rec.SetMeta("end_reason", end_reason);
  rec.SetMeta("t_end", fmt::format("{:.6f}", clock.Now()));
  rec.SetMeta("write_failures", std::to_string(rec.failures()));
  rec.SetMeta("complete", "1");
  rec.Close();
  log->info("recording closed ({}), end: {}", rec.path(), end_reason);
  return 0;
}

/// Starts the live view and writes where it listens to DIR/view.json. Throws on failure.
std::unique_ptr<auvsim::view::LiveView> StartView(const MonitorOptions& o,
                                                  const auvsim::Scenario& scenario,
                                                  const std::shared_ptr<spdlog::logger>& log) {
  auto view = std::make_unique<auvsim::view::LiveView>(
      scenario, auvsim::view::LiveOptions{o.view_address, o.view_port, auvsim::view::FindPageDir()},
      log);
  const std::string url = view->url();
  std::filesystem::create_directories(o.out_dir);
  const std::string info = fmt::format(
      "{{\n  \"url\": \"{}\",\n  \"websocket\": \"ws{}\",\n  \"address\": \"{}\",\n"
      "  \"port\": {}\n}}\n",
      url, url.substr(4), o.view_address, view->port());
  std::FILE* f = std::fopen((std::filesystem::path(o.out_dir) / "view.json").c_str(), "w");
  if (f != nullptr) {
    std::fputs(info.c_str(), f);
    std::fclose(f);
  }
  log->info("live view at {} (Foxglove WebSocket ws{}, subprotocol foxglove.websocket.v1)", url,
            url.substr(4));
  return view;
}

}  // namespace

int main(int argc, char** argv) {
  auto log = spdlog::stderr_color_mt("formation_monitor");
  spdlog::set_default_logger(log);
  spdlog::cfg::load_env_levels();

  CLI::App app{"formation_monitor: records the run and shows the formation error"};
  MonitorOptions o;
  auvsim::AddProcessOptions(app, o.cli);
  app.add_option("--out", o.out_dir, "run directory (default runs/<timestamp>-<scenario>)");
  app.add_option("--duration", o.duration,
                 "stop at this sim time (s); default the scenario's duration, 0 = never");
  app.add_option("--linger", o.linger_s,
                 "after the duration, keep recording until SIGTERM for at most this many wall "
                 "seconds (the launcher stops the emulator first, so its final counters and "
                 "event log are recorded)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--view", o.view_port,
                 "serve the live view (page and Foxglove WebSocket) on this TCP port (0: any "
                 "free port; the one taken is in DIR/view.json)")
      ->check(CLI::Range(0, 65535));
  app.add_option("--view-address", o.view_address,
                 "address the live view listens on (default 127.0.0.1: this machine only)");
  if (const auto rc = auvsim::ParseProcessArgs(app, argc, argv, kExitConfig)) return *rc;

  auvsim::Scenario scenario;
  std::unique_ptr<auvsim::RecordingWriter> rec;
  try {
    scenario = auvsim::LoadScenario(o.cli.scenario_path);
  } catch (const std::exception& e) {
    log->error("{}", e.what());
    return kExitConfig;
  }
  if (o.cli.epoch < 0.0) o.cli.epoch = auvsim::SimClock(0.0, 1.0).Now();
  if (o.duration < 0.0) o.duration = scenario.duration_s;
  if (o.out_dir.empty()) o.out_dir = auvsim::DefaultRunDirectory(scenario);
  std::unique_ptr<auvsim::view::LiveView> view;
  if (o.view_port >= 0) {
    try {
      view = StartView(o, scenario, log);
    } catch (const std::exception& e) {
      log->error("{}", e.what());
      fmt::print("formation_monitor: {}\n", e.what());
      return kExitConfig;
    }
  }
  try {
    rec = OpenRecording(o, scenario);
  } catch (const std::exception& e) {
    log->error("cannot create the recording: {}", e.what());
    return kExitConfig;
  }
  auvsim::InstallStopSignals();
  std::string end_reason = "signal";
  const int rc = Record(o, scenario, *rec, log, view.get(), end_reason);
  if (view) view->Stop();  // its clients are told the run ended
  if (rc != 0) return rc;
  if (end_reason.empty()) return 0;  // stopped before the epoch
  try {
    const auvsim::Recording recording = auvsim::ReadRecording(rec->path());
    const auvsim::RunRecord run = auvsim::ToRunRecord(recording, scenario, scenario.record_hz);
    auvsim::WriteRunDirectory(o.out_dir, scenario, run);
    log->info("run directory written: {}", o.out_dir);
  } catch (const std::exception& e) {
    log->error("cannot write the run directory {}: {}", o.out_dir, e.what());
    return kExitOutput;
  }
  return 0;
}
