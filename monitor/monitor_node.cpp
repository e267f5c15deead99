#include "monitor/monitor_node.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <exception>
#include <optional>
#include <thread>

#include "common/config/config.hpp"
#include "common/experiments/run_output.hpp"
#include "common/model/leader_input.hpp"
#include "idl/bridge/participant.hpp"
#include "runtime/command_guard.hpp"
#include "runtime/exit_status.hpp"
#include "runtime/startup.hpp"

namespace auvsim {

namespace {

constexpr auto kPoll = std::chrono::milliseconds(50);          // drain / stop check period
constexpr auto kCommitEvery = std::chrono::milliseconds(500);  // < 1 s: SIGKILL loses < 1 s
constexpr auto kStatusEvery = std::chrono::seconds(1);

/// The scenario, or MonitorSetupError saying why it cannot be read.
Scenario LoadMonitorScenario(const std::string& path) {
  try {
    return LoadScenario(path);
  } catch (const std::exception& e) {
    throw MonitorSetupError(e.what());
  }
}

void PrintStatus(const FormationStatus& st, double t_now) {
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

/// The profile a command asks for, as its event names it: the profile's own name, as the
/// emulator will report it in link_stats; when it was not read (the command is refused, and
/// the refusal says why), the name as given or "inline"; empty for a clear.
std::string ProfileAskedFor(const LinkCommand& c, const dds::LinkCommandPlan& plan) {
  if (c.profile_yaml.empty()) return "";
  if (plan.profile) return plan.profile->name;
  return dds::IsInlineProfile(c.profile_yaml) ? "inline" : c.profile_yaml;
}

/// The link_command event: from its start (now, if it is in the past) for its duration, asking
/// for `profile` (empty: a clear); its text is one line for the events table: "link_command
/// #seq from 'issuer': links SEL, profile P, start T, duration D".
RunEvent CommandEvent(const LinkCommand& c, const std::string& profile, double t_now) {
  RunEvent e;
  e.t = c.start_t < t_now ? t_now : c.start_t;
  e.kind = "link_command";
  e.link = c.selector;
  e.to = profile;
  if (c.duration_s > 0.0) e.t_end = e.t + c.duration_s;
  e.issuer = "link_command #" + std::to_string(c.cmd_seq) + " from '" + c.issuer + "'";
  e.text =
      e.issuer + ": links " + c.selector + ", profile " + (e.to.empty() ? "clear" : e.to) +
      ", start " + (c.start_t < 0.0 ? std::string("now") : fmt::format("{:.3f}", c.start_t)) +
      ", duration " +
      (c.duration_s > 0.0 ? fmt::format("{:.3f}", c.duration_s) : std::string("until cleared"));
  return e;
}

}  // namespace

MonitorNode::MonitorNode(MonitorOptions options, std::atomic<bool>& stop,
                         std::shared_ptr<spdlog::logger> log)
    : options_(std::move(options)),
      stop_(stop),
      log_(std::move(log)),
      scenario_(LoadMonitorScenario(options_.cli.scenario_path)),
      tracker_(scenario_, scenario_.monitor_hz),
      scenario_links_(ScenarioLinks(scenario_)),
      profile_dirs_(ProfileSearchDirs(options_.cli.scenario_path)) {
  if (options_.cli.epoch < 0.0) options_.cli.epoch = SimClock(0.0, 1.0).Now();
  if (options_.duration < 0.0) options_.duration = scenario_.duration_s;
  if (options_.out_dir.empty()) options_.out_dir = DefaultRunDirectory(scenario_);
  clock_.Reset(options_.cli.epoch, options_.cli.time_scale);
  if (options_.view_port >= 0) StartView();
  OpenRecording();
  CreateReaders();
}

MonitorNode::~MonitorNode() = default;

void MonitorNode::StartView() {
  try {
    view_ = std::make_unique<view::LiveView>(
        scenario_,
        view::LiveOptions{options_.view_address, options_.view_port, view::FindPageDir()}, log_);
  } catch (const std::exception& e) {
    fmt::print("formation_monitor: {}\n", e.what());  // the launcher's user reads stdout
    throw MonitorSetupError(e.what());
  }
  const std::string url = view_->url();
  std::filesystem::create_directories(options_.out_dir);
  const std::string info = fmt::format(
      "{{\n  \"url\": \"{}\",\n  \"websocket\": \"ws{}\",\n  \"address\": \"{}\",\n"
      "  \"port\": {}\n}}\n",
      url, url.substr(4), options_.view_address, view_->port());
  std::FILE* f = std::fopen((std::filesystem::path(options_.out_dir) / "view.json").c_str(), "w");
  if (f != nullptr) {
    std::fputs(info.c_str(), f);
    std::fclose(f);
  }
  log_->info("live view at {} (Foxglove WebSocket ws{}, subprotocol foxglove.websocket.v1)", url,
             url.substr(4));
}

void MonitorNode::OpenRecording() {
  try {
    std::filesystem::create_directories(options_.out_dir);
    rec_ = std::make_unique<RecordingWriter>(
        (std::filesystem::path(options_.out_dir) / "recording.sqlite").string());
    rec_->SetMeta("scenario", scenario_.name);
    rec_->SetMeta("scenario_file", scenario_.source_file);
    rec_->SetMeta("epoch", fmt::format("{:.6f}", options_.cli.epoch));
    rec_->SetMeta("time_scale", fmt::format("{:.6f}", options_.cli.time_scale));
    rec_->SetMeta("domain", std::to_string(options_.cli.domain));
    rec_->SetMeta("duration_s", fmt::format("{:.3f}", options_.duration));
    rec_->SetMeta("monitor_hz", fmt::format("{:.3f}", scenario_.monitor_hz));
    rec_->SetMeta("record_hz", fmt::format("{:.3f}", scenario_.record_hz));
    rec_->SetMeta("complete", "0");
    rec_->Commit();
  } catch (const std::exception& e) {
    throw MonitorSetupError(std::string("cannot create the recording: ") + e.what());
  }
}

void MonitorNode::CreateReaders() {
  MonitorChecks checks;  // what is accepted from the wire
  for (const auto& v : scenario_.vehicles) checks.ids.insert(v.id);
  for (const auto& l : scenario_links_) checks.links.insert({l.src, l.dst});
  checks.clock = &clock_;
  checks.max_future_s = ClockToleranceS(scenario_.step_s, options_.cli.time_scale);
  checks.truth_period_s = 1.0 / scenario_.monitor_hz;
  try {
    dds::ParticipantOptions participant =
        ParticipantFromCli(options_.cli, "formation_monitor", "formation_monitor");
    participant.hub = true;  // every agent's truth comes in here
    readers_ = std::make_unique<MonitorReaders>(participant, log_, checks);
  } catch (const dds::MiddlewareError& e) {
    rec_->Event(clock_.Now(), "monitor_error", e.what());
    rec_->Close();
    throw;
  }
  TouchReadyFile(options_.cli.ready_file);
}

bool MonitorNode::WaitForEpoch() {
  if (options_.cli.epoch_file.empty()) return true;
  if (!WaitForEpochFile(options_.cli.epoch_file, stop_, options_.cli.epoch_timeout_s,
                        options_.cli.epoch)) {
    log_->error("no epoch in {}", options_.cli.epoch_file);
    return false;
  }
  clock_.Reset(options_.cli.epoch, options_.cli.time_scale);
  rec_->SetMeta("epoch", fmt::format("{:.6f}", options_.cli.epoch));
  rec_->Commit();
  return true;
}

int MonitorNode::Run() {
  log_->info("scenario '{}', domain {}, epoch {:.3f}, time scale {}, recording {}", scenario_.name,
             options_.cli.domain, options_.cli.epoch, options_.cli.time_scale, rec_->path());
  std::string end_reason;
  try {
    end_reason = RecordUntilEnd();
    readers_->rejections().WriteJson(options_.cli.stats_out);
  } catch (const dds::MiddlewareError& e) {
    log_->error("middleware: {}", e.what());
    readers_.reset();
    rec_->Event(clock_.Now(), "monitor_error", e.what());
    rec_->Close();
    return kExitMiddleware;
  }
  readers_.reset();  // the participant goes before the recording is complete
  CloseRecording(end_reason);
  if (view_) view_->Stop();  // its clients are told the run ended
  return WriteRun() ? kExitOk : kExitRunFailed;
}

void MonitorNode::CloseRecording(const std::string& end_reason) {
  rec_->SetMeta("end_reason", end_reason);
  rec_->SetMeta("t_end", fmt::format("{:.6f}", clock_.Now()));
  rec_->SetMeta("write_failures", std::to_string(rec_->failures()));
  rec_->SetMeta("complete", "1");
  rec_->Close();
  log_->info("recording closed ({}), end: {}", rec_->path(), end_reason);
}

bool MonitorNode::WriteRun() const {
  try {
    const Recording recording = ReadRecording(rec_->path());
    const RunRecord run = ToRunRecord(recording, scenario_, scenario_.record_hz);
    WriteRunDirectory(options_.out_dir, scenario_, run);
    log_->info("run directory written: {}", options_.out_dir);
  } catch (const std::exception& e) {
    log_->error("cannot write the run directory {}: {}", options_.out_dir, e.what());
    return false;
  }
  return true;
}

std::string MonitorNode::RecordUntilEnd() {
  const double duration = options_.duration, linger_s = options_.linger_s;
  Event({clock_.Now(), "monitor_start", "recording started"});
  std::string end_reason = "signal";
  std::optional<std::chrono::steady_clock::time_point> linger_until;
  auto last_commit = std::chrono::steady_clock::now();
  auto next_status = last_commit + kStatusEvery;
  while (!stop_.load()) {
    if (readers_->stop_requested()) return Ended("run_control");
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
      rec_->Commit();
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

void MonitorNode::Event(const RunEvent& e) {
  rec_->Event(e);
  if (view_ != nullptr) view_->Offer(e);
}

std::string MonitorNode::Ended(const std::string& end_reason) {
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  Drain();
  const auto st = tracker_.Status();
  PrintStatus(st, clock_.Now());
  Event({clock_.Now(), "monitor_stop", end_reason});
  rec_->SetMeta("truth_gaps", std::to_string(st.truth_gaps));
  RecordTruthGaps();
  rec_->SetMeta("link_events", std::to_string(events_recorded_));
  rec_->SetMeta("link_event_batches_lost", std::to_string(lost_event_batches_));
  return end_reason;
}

void MonitorNode::Drain() {
  truth_.clear();
  links_.clear();
  commands_.clear();
  readers_->Drain(truth_, links_, commands_);
  RecordEventLog();
  for (const auto& c : commands_) RecordCommand(c);
  for (const auto& v : truth_) {
    rec_->Insert(v);
    tracker_.Add(v);
  }
  for (const auto& l : links_) RecordLinkStats(l);
  const auto medium = readers_->TakeMedium();
  if (medium) rec_->SetMedium(*medium);
  if (view_ != nullptr) {  // what was recorded, after it was
    view_->Offer(truth_, links_, link_events_);
    if (medium) view_->Offer(*medium);
  }
}

void MonitorNode::RecordTruthGaps() {
  for (const auto& [id, g] : tracker_.truth_gaps()) {
    Event({g.first_t, "truth_gap",
           "vehicle " + std::to_string(id) + ": " + std::to_string(g.missing) +
               " truth sample(s) missing in " + std::to_string(g.gaps) + " gap(s), the longest " +
               fmt::format("{:.3f}", g.longest_s) + " s between samples"});
  }
}

void MonitorNode::RecordEventLog() {
  link_events_.clear();
  readers_->DrainEvents(link_events_, lost_event_batches_);
  for (const auto& e : link_events_) rec_->Insert(e);
  events_recorded_ += link_events_.size();
  if (lost_event_batches_ > lost_reported_) {
    Event({clock_.Now(), "link_events_lost",
           std::to_string(lost_event_batches_ - lost_reported_) +
               " batch(es) of the per-sample event log lost"});
    log_->warn("event log: {} batch(es) lost", lost_event_batches_ - lost_reported_);
    lost_reported_ = lost_event_batches_;
  }
}

void MonitorNode::RecordCommand(const LinkCommand& c) {
  const double t = clock_.Now();
  // The emulator's own reading of the command, so that what is recorded as refused is what
  // it refuses.
  const dds::LinkCommandPlan plan = dds::PlanLinkCommand(c, scenario_links_, profile_dirs_);
  const RunEvent e = CommandEvent(c, ProfileAskedFor(c, plan), t);
  Event(e);
  log_->info("{}", e.text);
  if (plan.refused()) {
    Event({t, "link_command_refused", "#" + std::to_string(c.cmd_seq) + ": " + plan.refusal});
    log_->warn("link_command #{} will be refused: {}", c.cmd_seq, plan.refusal);
  }
}

void MonitorNode::RecordLinkStats(const LinkStatsSample& l) {
  rec_->Insert(l);
  tracker_.Add(l);
  auto [it, first] = link_profile_.try_emplace({l.src, l.dst}, l.profile);
  if (first || it->second == l.profile) return;
  RunEvent e;
  e.t = l.t;
  e.kind = "link_profile";
  e.link = LinkName({l.src, l.dst});
  e.from = it->second;
  e.to = l.profile;
  e.issuer = "link_stats";
  e.text = e.link + ": " + e.from + " -> " + e.to;
  Event(e);
  log_->info("t={:.3f} s: link {}", l.t, e.text);
  it->second = l.profile;
}

}  // namespace auvsim
