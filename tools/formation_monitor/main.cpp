// formation_monitor: records the run durably and shows the formation error live.
//   formation_monitor --domain N --scenario FILE [--epoch UNIX_S] [--time-scale X]
//                     [--out DIR] [--duration S] [--transport profile|shm|loopback|udp]
//                     [--participant-profile NAME] [--linger S]
// Writes DIR/recording.sqlite while running (WAL, committed at least every second), then the
// run directory (trajectory.csv, summary.json, scenario.yaml) through WriteRunDirectory.
// Prints once per second: t=…s leader_err=…m worst_pair=…m (id) delivery=…% overruns=…
// Events recorded: every link_command seen (kind link_command; link_command_refused when it
// cannot apply: bad selector or profile, the emulator refuses it too) and every change of a
// link's reported profile (kind link_profile, "src-dst: old -> new", at the report's time).
// Exit status: 0 ok, 1 run directory not written, 2 configuration error, 3 middleware error.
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
#include "common/link_schedule.hpp"
#include "common/run_output.hpp"
#include "idl/bridge/participant.hpp"
#include "idl/bridge/process_cli.hpp"
#include "idl/bridge/sim_clock.hpp"
#include "idl/bridge/startup.hpp"
#include "tools/formation_monitor/formation_status.hpp"
#include "tools/formation_monitor/monitor_node.hpp"
#include "tools/formation_monitor/recording.hpp"

namespace {

constexpr int kExitOutput = 1;
constexpr int kExitConfig = 2;
constexpr int kExitMiddleware = 3;
constexpr auto kPoll = std::chrono::milliseconds(50);          // drain / stop check period
constexpr auto kCommitEvery = std::chrono::milliseconds(500);  // < 1 s: SIGKILL loses < 1 s
constexpr auto kStatusEvery = std::chrono::seconds(1);

std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free);

extern "C" void OnSignal(int /*sig*/) { g_stop.store(true); }

void InstallSignalHandlers() {
  struct sigaction sa {};
  sa.sa_handler = OnSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

std::string Fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

void PrintStatus(const auvsim::FormationStatus& st, double t_now) {
  std::string line = "t=" + Fixed(t_now, 1) + "s";
  line += " leader_err=" + (st.leader_err ? Fixed(*st.leader_err, 3) : std::string("-")) + "m";
  line += " worst_pair=" + (st.worst_pair ? Fixed(*st.worst_pair, 3) : std::string("-")) + "m";
  line += " (" + (st.worst_pair ? std::to_string(st.worst_pair_id) : std::string("-")) + ")";
  line += " delivery=" + (st.delivery ? Fixed(*st.delivery * 100.0, 1) : std::string("-")) + "%";
  line += " overruns=" + std::to_string(st.overruns);
  if (st.unintended_gaps > 0) line += " unintended_gaps=" + std::to_string(st.unintended_gaps);
  std::printf("%s\n", line.c_str());
  std::fflush(stdout);
}

/// One line for the events table: "#seq from 'issuer': links SEL, profile P, start T, duration D".
std::string DescribeCommand(const auvsim::LinkCommand& c) {
  std::string profile;
  if (c.profile_yaml.empty()) {
    profile = "clear";
  } else if (c.profile_yaml.find('\n') == std::string::npos &&
             c.profile_yaml.find(": ") == std::string::npos) {
    profile = c.profile_yaml;
  } else {
    profile = "inline (" + std::to_string(c.profile_yaml.size()) + " bytes)";
    const auto at = c.profile_yaml.find("name:");
    if (at != std::string::npos) {
      std::string name = c.profile_yaml.substr(at + 5, c.profile_yaml.find('\n', at) - at - 5);
      name.erase(0, name.find_first_not_of(" '\""));
      name.erase(name.find_last_not_of(" '\"") + 1);
      profile = "inline '" + name + "'";
    }
  }
  return "#" + std::to_string(c.cmd_seq) + " from '" + c.issuer + "': links " + c.selector +
         ", profile " + profile + ", start " +
         (c.start_t < 0.0 ? std::string("now") : Fixed(c.start_t, 3)) + ", duration " +
         (c.duration_s > 0.0 ? Fixed(c.duration_s, 3) : std::string("until cleared"));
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

}  // namespace

int main(int argc, char** argv) {
  auto log = spdlog::stderr_color_mt("formation_monitor");
  spdlog::set_default_logger(log);
  spdlog::cfg::load_env_levels();

  CLI::App app{"formation_monitor: records the run and shows the formation error"};
  auvsim::ProcessCli cli;
  double duration = -1.0;
  double linger_s = 0.0;
  std::string out_dir;
  auvsim::AddProcessOptions(app, cli);
  app.add_option("--out", out_dir, "run directory (default runs/<timestamp>-<scenario>)");
  app.add_option("--duration", duration,
                 "stop at this sim time (s); default the scenario's duration, 0 = never");
  app.add_option("--linger", linger_s,
                 "after the duration, keep recording until SIGTERM for at most this many wall "
                 "seconds (the launcher stops the emulator first, so its final counters and "
                 "event log are recorded)")
      ->check(CLI::NonNegativeNumber);
  if (const auto rc = auvsim::ParseProcessArgs(app, argc, argv, kExitConfig)) return *rc;

  auvsim::Scenario scenario;
  try {
    scenario = auvsim::LoadScenario(cli.scenario_path);
  } catch (const std::exception& e) {
    log->error("{}", e.what());
    return kExitConfig;
  }
  if (cli.epoch < 0.0) cli.epoch = auvsim::SimClock(0.0, 1.0).Now();
  if (duration < 0.0) duration = scenario.duration_s;
  if (out_dir.empty()) out_dir = auvsim::DefaultRunDirectory(scenario);
  auvsim::SimClock clock(cli.epoch, cli.time_scale);  // re-epoched below under the launcher

  std::unique_ptr<auvsim::RecordingWriter> rec;
  const std::string rec_path = (std::filesystem::path(out_dir) / "recording.sqlite").string();
  try {
    std::filesystem::create_directories(out_dir);
    rec = std::make_unique<auvsim::RecordingWriter>(rec_path);
  } catch (const std::exception& e) {
    log->error("cannot create the recording: {}", e.what());
    return kExitConfig;
  }
  rec->SetMeta("scenario", scenario.name);
  rec->SetMeta("scenario_file", scenario.source_file);
  rec->SetMeta("epoch", Fixed(cli.epoch, 6));
  rec->SetMeta("time_scale", Fixed(cli.time_scale, 6));
  rec->SetMeta("domain", std::to_string(cli.domain));
  rec->SetMeta("duration_s", Fixed(duration, 3));
  rec->SetMeta("monitor_hz", Fixed(scenario.monitor_hz, 3));
  rec->SetMeta("record_hz", Fixed(scenario.record_hz, 3));
  rec->SetMeta("complete", "0");
  rec->Commit();

  InstallSignalHandlers();
  std::string end_reason = "signal";
  try {
    auvsim::dds::ParticipantOptions options;
    options.domain = cli.domain;
    options.name = "formation_monitor";
    options.transport = auvsim::dds::ParseTransport(cli.transport);
    options.profile = cli.participant_profile;
    auvsim::MonitorNode node(options, log);
    auvsim::TouchReadyFile(cli.ready_file);
    if (!cli.epoch_file.empty()) {
      if (!auvsim::WaitForEpochFile(cli.epoch_file, g_stop, 120.0, cli.epoch)) {
        log->error("no epoch in {}", cli.epoch_file);
        return g_stop.load() ? 0 : 3;
      }
      clock.Reset(cli.epoch, cli.time_scale);
      rec->SetMeta("epoch", Fixed(cli.epoch, 6));
      rec->Commit();
    }
    auvsim::FormationTracker tracker(scenario, scenario.monitor_hz);
    log->info("scenario '{}', domain {}, epoch {:.3f}, time scale {}, recording {}", scenario.name,
              cli.domain, cli.epoch, cli.time_scale, rec_path);
    rec->Event(clock.Now(), "monitor_start", "recording started");

    std::vector<auvsim::VehicleTruth> truth;
    std::vector<auvsim::LinkStatsSample> links;
    std::vector<auvsim::LinkCommand> commands;
    std::vector<auvsim::LinkEvent> link_events;
    std::uint64_t lost_event_batches = 0, lost_reported = 0, events_recorded = 0;
    std::map<std::pair<int, int>, std::string> link_profile;  // last reported, per link
    const std::vector<auvsim::LinkKey> scenario_links = auvsim::ScenarioLinks(scenario);
    const auto profile_dirs = auvsim::ProfileSearchDirs(cli.scenario_path);
    const auto drain = [&] {
      truth.clear();
      links.clear();
      commands.clear();
      node.Drain(truth, links, commands);
      link_events.clear();
      node.DrainEvents(link_events, lost_event_batches);
      for (const auto& e : link_events) rec->Insert(e);
      events_recorded += link_events.size();
      if (lost_event_batches > lost_reported) {
        rec->Event(clock.Now(), "link_events_lost",
                   std::to_string(lost_event_batches - lost_reported) +
                       " batch(es) of the per-sample event log lost");
        log->warn("event log: {} batch(es) lost", lost_event_batches - lost_reported);
        lost_reported = lost_event_batches;
      }
      for (const auto& c : commands) {
        const double t = clock.Now();
        const std::string text = DescribeCommand(c);
        rec->Event(t, "link_command", text);
        log->info("link_command {}", text);
        if (const std::string why = RefusalOf(c, scenario_links, profile_dirs); !why.empty()) {
          rec->Event(t, "link_command_refused", "#" + std::to_string(c.cmd_seq) + ": " + why);
          log->warn("link_command #{} will be refused: {}", c.cmd_seq, why);
        }
      }
      for (const auto& v : truth) {
        rec->Insert(v);
        if (const auto missing = tracker.Add(v); missing > 0) {
          rec->Event(v.t, "truth_gap",
                     std::to_string(missing) + " truth sample(s) of vehicle " +
                         std::to_string(v.id) + " missing");
        }
      }
      for (const auto& l : links) {
        rec->Insert(l);
        tracker.Add(l);
        auto [it, first] = link_profile.try_emplace({l.src, l.dst}, l.profile);
        if (!first && it->second != l.profile) {
          const std::string text = std::to_string(l.src) + "-" + std::to_string(l.dst) + ": " +
                                   it->second + " -> " + l.profile;
          rec->Event(l.t, "link_profile", text);
          log->info("t={:.3f} s: link {}", l.t, text);
          it->second = l.profile;
        }
      }
    };
    std::optional<std::chrono::steady_clock::time_point> linger_until;
    auto last_commit = std::chrono::steady_clock::now();
    auto next_status = last_commit + kStatusEvery;
    while (true) {
      if (g_stop.load()) break;
      if (node.stop_requested()) {
        end_reason = "run_control";
        break;
      }
      if (duration > 0.0 && clock.Now() >= duration) {
        end_reason = "duration";
        if (linger_s <= 0.0) break;
        if (!linger_until) {
          linger_until = std::chrono::steady_clock::now() +
                         std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                             std::chrono::duration<double>(linger_s));
        } else if (std::chrono::steady_clock::now() >= *linger_until) {
          log->warn("no stop {} s after the duration; stopping", linger_s);
          break;
        }
      }
      std::this_thread::sleep_for(kPoll);
      drain();
      const auto now = std::chrono::steady_clock::now();
      if (now - last_commit >= kCommitEvery) {
        rec->Commit();
        last_commit = now;
      }
      if (now >= next_status) {
        PrintStatus(tracker.Status(), clock.Now());
        next_status += kStatusEvery;
        if (next_status < now) next_status = now + kStatusEvery;
      }
    }
    // What is still in the readers' queues; the emulator publishes its final counters
    // when it stops, which may be after this.
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    drain();
    const auto st = tracker.Status();
    PrintStatus(st, clock.Now());
    rec->Event(clock.Now(), "monitor_stop", end_reason);
    rec->SetMeta("truth_gaps", std::to_string(st.truth_gaps));
    rec->SetMeta("link_events", std::to_string(events_recorded));
    rec->SetMeta("link_event_batches_lost", std::to_string(lost_event_batches));
  } catch (const auvsim::dds::MiddlewareError& e) {
    log->error("middleware: {}", e.what());
    rec->Event(clock.Now(), "monitor_error", e.what());
    rec->Close();
    return kExitMiddleware;
  }
  rec->SetMeta("end_reason", end_reason);
  rec->SetMeta("t_end", Fixed(clock.Now(), 6));
  rec->SetMeta("write_failures", std::to_string(rec->failures()));
  rec->SetMeta("complete", "1");
  rec->Close();
  log->info("recording closed ({}), end: {}", rec_path, end_reason);

  try {
    const auvsim::Recording recording = auvsim::ReadRecording(rec_path);
    const auvsim::RunRecord run = auvsim::ToRunRecord(recording, scenario, scenario.record_hz);
    auvsim::WriteRunDirectory(out_dir, scenario, run);
    log->info("run directory written: {}", out_dir);
  } catch (const std::exception& e) {
    log->error("cannot write the run directory {}: {}", out_dir, e.what());
    return kExitOutput;
  }
  return 0;
}
