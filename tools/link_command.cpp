#include "tools/link_command.hpp"

#include <fmt/format.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <thread>
#include <utility>
#include <vector>

#include "auvsim_msgs.h"
#include "common/channel/channel_link.hpp"
#include "common/channel/link_profile.hpp"
#include "common/channel/link_schedule.hpp"
#include "common/config/config.hpp"
#include "idl/bridge/convert.hpp"
#include "idl/bridge/participant.hpp"
#include "launcher/programs.hpp"
#include "runtime/sim_clock.hpp"

namespace auvsim::cli {

namespace fs = std::filesystem;
namespace fdds = eprosima::fastdds::dds;

namespace {

using Clock = std::chrono::steady_clock;

/// A number as written in a profile (shortest form that reads back exactly).
std::string Num(double x) {
  std::array<char, 64> buf{};
  const auto res = std::to_chars(buf.data(), buf.data() + buf.size(), x);
  return std::string(buf.data(), res.ptr);
}

/// Where the run is and what it runs.
struct Target {
  int domain = -1;
  std::string transport = "shm";
  double time_scale = 1.0;
  std::optional<double> epoch;  // from RUN_DIR/epoch, once the run has started
  std::string scenario_file;
  Scenario scenario;
  std::vector<LinkKey> links;
  std::string base_profile;       // the name of the scenario's profile (what `clear` returns to)
  std::string not_running;        // why the run is known to be over (its launcher is gone)
  std::string security_dir;       // the run's DDS-Security files (identity "operator"); empty: none
  std::vector<int> announce_ids;  // the run's link emulator and monitor (run.json); empty: all
};

void Fail(const std::string& msg) { std::cerr << "auvsim link: " << msg << '\n'; }

/// Finds the run and loads its scenario; returns an exit status, kExitOk when found.
int FindTarget(const LinkOptions& o, Target& t) {
  if (!o.run_dir.empty()) {
    const fs::path dir(o.run_dir);
    std::ifstream f(dir / "run.json");
    if (!f) {
      Fail(o.run_dir + " is not a live run directory (no run.json; started by `auvsim run`?)");
      return kExitBadInput;
    }
    try {
      nlohmann::json j;
      f >> j;
      t.domain = j.at("domain").get<int>();
      t.transport = j.value("transport", std::string("shm"));
      t.time_scale = j.value("time_scale", 1.0);
      if (j.contains("security") && j.at("security").is_string()) {
        t.security_dir = j.at("security").get<std::string>();
      }
      if (j.contains("infrastructure_participant_ids")) {
        t.announce_ids = j.at("infrastructure_participant_ids").get<std::vector<int>>();
      }
      if (j.contains("pid")) {
        const auto pid = static_cast<pid_t>(j.at("pid").get<long>());
        if (kill(pid, 0) != 0 && errno == ESRCH) {
          t.not_running = "the run in " + o.run_dir + " (launcher pid " + std::to_string(pid) +
                          ") is not running any more";
        }
      }
    } catch (const std::exception& e) {
      Fail("cannot read " + (dir / "run.json").string() + ": " + e.what());
      return kExitBadInput;
    }
    t.scenario_file = (dir / "scenario.yaml").string();
    double epoch = 0.0;
    if (std::ifstream ef(dir / "epoch"); ef >> epoch) t.epoch = epoch;
  } else {
    if (o.domain < 0 || o.scenario.empty()) {
      Fail("give --run RUN_DIR, or both --domain N and --scenario FILE");
      return kExitBadInput;
    }
    t.domain = o.domain;
    t.transport = o.transport;
    t.scenario_file = o.scenario;
    t.security_dir = o.security_dir;
  }
  try {
    t.scenario = LoadScenario(t.scenario_file);
  } catch (const ConfigError& e) {
    std::cerr << e.what() << '\n';
    return kExitBadInput;
  }
  t.links = ScenarioLinks(t.scenario);
  try {
    t.base_profile = LoadScenarioProfile(t.scenario).name;
  } catch (const std::exception& e) {
    Fail("the run's link profile: " + std::string(e.what()));
    return kExitBadInput;
  }
  return kExitOk;
}

/// The profile `set` sends, as validated YAML text; nullopt (after a message) on bad input.
std::optional<channel::LinkProfile> BuildProfile(const LinkOptions& o, const Target& t) {
  const bool by_numbers = o.loss >= 0.0 || o.delay_ms >= 0.0;
  if (!o.noise_offset_db.empty()) {
    if (by_numbers) {
      Fail(
          "link set: --noise-offset-db changes a shared medium; it does not go with "
          "--loss/--delay-ms");
      return std::nullopt;
    }
    try {
      LinkOptions with_profile = o;
      with_profile.noise_offset_db.clear();
      channel::LinkProfile base;
      if (o.profile.empty()) {
        base = LoadScenarioProfile(t.scenario);
      } else if (auto p = BuildProfile(with_profile, t)) {
        base = *p;
      } else {
        return std::nullopt;
      }
      return WithNoiseOffset(base, o.noise_offset_db, "--noise-offset-db");
    } catch (const std::exception& e) {
      Fail("link set: " + std::string(e.what()));
      return std::nullopt;
    }
  }
  if (by_numbers == !o.profile.empty()) {
    Fail("link set: give either --profile NAME_OR_FILE or --loss P --delay-ms D [--jitter-ms J]");
    return std::nullopt;
  }
  try {
    std::vector<fs::path> extra;
    if (const std::string shared = FindShared("profiles"); !shared.empty()) extra.push_back(shared);
    const auto dirs = ProfileSearchDirs(t.scenario_file, extra);
    if (!by_numbers) {
      // A file or a name is read here and sent inline: the emulator runs exactly this.
      std::error_code ec;
      if (fs::is_regular_file(o.profile, ec)) return channel::LoadLinkProfile(o.profile);
      return ParseProfileArgument(o.profile, dirs, "--profile", "cli");
    }
    const double loss = std::max(0.0, o.loss);
    const double delay = std::max(0.0, o.delay_ms);
    std::string name = "loss" + Num(loss) + "_delay" + Num(delay) + "ms";
    if (o.jitter_ms > 0.0) name += "_jitter" + Num(o.jitter_ms) + "ms";
    std::string yaml = "name: " + name + "\nlatency_ms: " + Num(o.delay_ms < 0 ? 0.0 : o.delay_ms) +
                       "\npropagation: true\n";
    yaml += o.jitter_ms > 0.0
                ? "jitter: {model: uniform, min_ms: 0, max_ms: " + Num(o.jitter_ms) + "}\n"
                : "jitter: {model: none}\n";
    yaml += o.loss > 0.0 ? "loss: {model: bernoulli, probability: " + Num(o.loss) + "}\n"
                         : "loss: {model: none}\n";
    return channel::ParseLinkProfile(yaml, "--loss/--delay-ms");
  } catch (const channel::ProfileError& e) {
    Fail("bad profile:\n" + std::string(e.what()));
    return std::nullopt;
  }
}

/// Latest link_stats per link.
class StatsWatcher {
 public:
  explicit StatsWatcher(dds::Participant& p)
      : reader_(p.CreateReader(dds::TopicKind::kLinkStats)) {}
  /// Takes what arrived; returns how many reports.
  std::size_t Poll() {
    msgs::LinkStats m;
    std::size_t n = 0;
    while (dds::TakeNext(reader_, m)) {
      const LinkStatsSample s = dds::FromMsg(m);
      latest_[{s.src, s.dst}] = s;
      ++n;
    }
    return n;
  }
  [[nodiscard]] const LinkStatsSample* Get(const LinkKey& k) const {
    const auto it = latest_.find({k.src, k.dst});
    return it == latest_.end() ? nullptr : &it->second;
  }
  [[nodiscard]] bool any() const { return !latest_.empty(); }
  [[nodiscard]] double LatestT() const {
    double t = -1e300;
    for (const auto& [k, s] : latest_) t = std::max(t, s.t);
    return t;
  }

 private:
  fdds::DataReader* reader_;
  std::map<std::pair<int, int>, LinkStatsSample> latest_;
};

/// The newest medium_stats (shared medium only).
class MediumWatcher {
 public:
  explicit MediumWatcher(dds::Participant& p)
      : reader_(p.CreateReader(dds::TopicKind::kMediumStats)) {}
  void Poll() {
    msgs::MediumStats m;
    while (dds::TakeNext(reader_, m)) {
      MediumStatsSample s = dds::FromMsg(m);
      if (!latest_ || s.t >= latest_->t) latest_ = std::move(s);
    }
  }
  [[nodiscard]] const std::optional<MediumStatsSample>& latest() const { return latest_; }

 private:
  fdds::DataReader* reader_;
  std::optional<MediumStatsSample> latest_;
};

dds::ParticipantOptions ParticipantFor(const Target& t, const std::string& what) {
  dds::ParticipantOptions p;
  p.domain = t.domain;
  p.name = "auvsim_link_" + what;
  p.transport = dds::ParseTransport(t.transport);
  p.security_dir = t.security_dir;
  p.security_identity = "operator";
  p.announce_ids = t.announce_ids;
  return p;
}

std::string Selected(const Target& t, const std::vector<std::size_t>& sel) {
  std::string s;
  for (const std::size_t i : sel) {
    if (!s.empty()) s += ' ';
    s += LinkName(t.links[i]);
  }
  return s;
}

int Publish(const LinkOptions& o, const Target& t, const std::vector<std::size_t>& sel,
            const std::string& profile_yaml, const std::string& expected_profile) {
  dds::Participant p(ParticipantFor(t, o.action));
  StatsWatcher stats(p);
  fdds::DataWriter* writer = p.CreateWriter(dds::TopicKind::kLinkCommand);
  // The emulator is there once its link_stats arrive and our writer has matched a reader.
  const auto deadline = Clock::now() + std::chrono::duration<double>(o.timeout_s);
  bool matched = false;
  while (Clock::now() < deadline) {
    stats.Poll();
    fdds::PublicationMatchedStatus st;
    writer->get_publication_matched_status(st);
    matched = st.current_count >= 1 && stats.any();
    if (matched) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (!matched) {
    Fail("no link emulator answered on domain " + std::to_string(t.domain) + " within " +
         fmt::format("{:.1f}", o.timeout_s) + " s (is the run still going?)");
    return kExitMiddleware;
  }
  const double sim_now = t.epoch ? SimClock(*t.epoch, t.time_scale).Now() : stats.LatestT();
  LinkCommand c;
  c.cmd_seq = static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::milliseconds>(
                                             std::chrono::system_clock::now().time_since_epoch())
                                             .count());
  c.selector = o.links;
  c.profile_yaml = profile_yaml;
  c.start_t = o.at;
  c.duration_s = o.duration;
  c.issuer = "auvsim link " + o.action + " (pid " + std::to_string(getpid()) + ")";
  msgs::LinkCommand m = dds::ToMsg(c);
  if (!writer->write(&m)) {
    Fail("cannot publish the link_command");
    return kExitMiddleware;
  }
  if (writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(o.timeout_s)) !=
      ReturnCode_t::RETCODE_OK) {
    Fail("the link_command was not acknowledged within " + fmt::format("{:.1f}", o.timeout_s) +
         " s");
    return kExitMiddleware;
  }
  const std::string what = o.action == "clear" ? "cleared (back to '" + expected_profile + "')"
                                               : "-> profile '" + expected_profile + "'";
  const std::string window = o.duration > 0.0 ? " for " + fmt::format("{:.1f}", o.duration) + " s"
                                              : std::string(" until cleared");
  if (o.at >= 0.0 && o.at > sim_now + 0.5) {
    std::printf("link_command #%llu: links %s %s from t=%.1f s%s (scheduled; now t=%.1f s)\n",
                static_cast<unsigned long long>(c.cmd_seq), Selected(t, sel).c_str(), what.c_str(),
                o.at, o.action == "clear" ? "" : window.c_str(), sim_now);
    return kExitOk;
  }
  // Acknowledged by the emulator's reader; applied once link_stats show it on every link.
  const auto applied_by = Clock::now() + std::chrono::duration<double>(o.timeout_s + 5.0);
  while (Clock::now() < applied_by) {
    stats.Poll();
    bool all = true;
    double t_seen = -1e300;
    for (const std::size_t i : sel) {
      const LinkStatsSample* s = stats.Get(t.links[i]);
      all = all && s != nullptr && s->profile == expected_profile && s->t >= sim_now - 1e-6;
      if (s != nullptr) t_seen = std::max(t_seen, s->t);
    }
    if (all) {
      std::printf("link_command #%llu applied at t=%.1f s: links %s %s%s\n",
                  static_cast<unsigned long long>(c.cmd_seq), t_seen, Selected(t, sel).c_str(),
                  what.c_str(), o.action == "clear" ? "" : window.c_str());
      return kExitOk;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  Fail("the emulator received link_command #" + std::to_string(c.cmd_seq) +
       " but link_stats do not show it applied (refused? see logs/link_emulator.log)");
  return kExitMiddleware;
}

std::string Reasons(const LinkStatsSample& s) {
  std::string r;
  for (const auto& [reason, n] : s.dropped_by_reason) {
    if (n == 0) continue;
    if (!r.empty()) r += ' ';
    r += reason + "=" + std::to_string(n);
  }
  return r.empty() ? "-" : r;
}

std::uint64_t CountOf(const std::map<std::string, std::uint64_t>& m, const std::string& k) {
  const auto it = m.find(k);
  return it == m.end() ? 0 : it->second;
}

/// The shared medium's counters per vehicle: as sender, and its arrivals by outcome.
void ShowMedium(const MediumStatsSample& s) {
  const MediumRecord& r = s.medium;
  std::printf("\nshared medium '%s' (%s, %s): airtime %.3f s, cycle %.3f s (t=%.1f s)\n",
              r.profile.c_str(), r.mac.c_str(), r.mode.c_str(), r.airtime_s, r.cycle_s, s.t);
  static const char* kOutcomes[] = {"delivered",    "noise",        "collision", "half_duplex",
                                    "out_of_range", "not_detected", "link_loss"};
  std::printf("%-7s %9s %9s %6s |", "vehicle", "emissions", "airtime_s", "no_fit");
  for (const char* o : kOutcomes) std::printf(" %12s", o);
  std::printf(" | %9s %11s\n", "overheard", "from_leader");
  for (const MediumNodeRecord& n : r.nodes) {
    std::uint64_t from_leader = 0;
    for (const MediumPairRecord& p : r.pairs) {
      if (p.dst == n.id && p.listened) from_leader += CountOf(p.outcomes, "delivered");
    }
    std::printf("%-7d %9llu %9.1f %6llu |", n.id,
                static_cast<unsigned long long>(CountOf(n.sender, "emissions")), n.airtime_s,
                static_cast<unsigned long long>(CountOf(n.sender, "no_fit")));
    for (const char* o : kOutcomes) {
      std::printf(" %12llu", static_cast<unsigned long long>(CountOf(n.received, o)));
    }
    std::printf(" | %9llu %11llu\n", static_cast<unsigned long long>(n.overheard),
                static_cast<unsigned long long>(from_leader));
  }
  std::printf(
      "(outcomes of the arrivals at each vehicle; overheard: decoded from a vehicle "
      "it does not follow, discarded)\n");
}

int Show(const LinkOptions& o, const Target& t) {
  dds::Participant p(ParticipantFor(t, "show"));
  StatsWatcher stats(p);
  MediumWatcher medium(p);
  const auto deadline = Clock::now() + std::chrono::duration<double>(o.timeout_s);
  std::optional<Clock::time_point> first;
  while (Clock::now() < deadline) {
    medium.Poll();
    if (stats.Poll() > 0 && !first) first = Clock::now();
    if (first && Clock::now() - *first > std::chrono::milliseconds(1500)) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (!stats.any()) {
    Fail("no link_stats on domain " + std::to_string(t.domain) + " within " +
         fmt::format("{:.1f}", o.timeout_s) + " s (is the run still going?)");
    return kExitMiddleware;
  }
  std::printf("%-7s %-22s %9s %9s %8s %9s %6s %10s %10s  %s\n", "link", "profile", "sent",
              "delivered", "dropped", "in_flight", "gaps", "p50_ms", "p99_ms", "dropped by reason");
  for (const LinkKey& k : t.links) {
    const LinkStatsSample* s = stats.Get(k);
    if (s == nullptr) {
      std::printf("%-7s (no report)\n", LinkName(k).c_str());
      continue;
    }
    std::printf("%-7s %-22s %9llu %9llu %8llu %9llu %6llu %10.1f %10.1f  %s\n", LinkName(k).c_str(),
                s->profile.c_str(), static_cast<unsigned long long>(s->sent),
                static_cast<unsigned long long>(s->delivered),
                static_cast<unsigned long long>(s->dropped),
                static_cast<unsigned long long>(s->in_flight),
                static_cast<unsigned long long>(s->unintended_gaps), s->delay_p50 * 1000.0,
                s->delay_p99 * 1000.0, Reasons(*s).c_str());
  }
  std::printf("(t=%.1f s)\n", stats.LatestT());
  medium.Poll();
  if (medium.latest()) ShowMedium(*medium.latest());
  return kExitOk;
}

}  // namespace

int RunLinkCommand(const LinkOptions& o) {
  Target t;
  if (const int rc = FindTarget(o, t); rc != kExitOk) return rc;
  try {
    if (o.action == "show") {
      if (!t.not_running.empty()) {
        Fail(t.not_running);
        return kExitMiddleware;
      }
      return Show(o, t);
    }
    const LinkSelection sel = SelectLinks(o.links, t.links);
    if (!sel.ok()) {
      Fail("--links: " + sel.error);
      return kExitBadInput;
    }
    if (!std::isfinite(o.at) || !std::isfinite(o.duration) || o.duration < 0.0) {
      Fail("--duration must be >= 0 (0: until cleared)");
      return kExitBadInput;
    }
    std::optional<channel::LinkProfile> profile;
    if (o.action == "set") {
      profile = BuildProfile(o, t);
      if (!profile) return kExitBadInput;
    }
    // Validated: now the run must be there.
    if (!t.not_running.empty()) {
      Fail(t.not_running);
      return kExitMiddleware;
    }
    if (o.action == "clear") return Publish(o, t, sel.links, "", t.base_profile);
    return Publish(o, t, sel.links, channel::LinkProfileToYaml(*profile), profile->name);
  } catch (const dds::MiddlewareError& e) {
    Fail(std::string("middleware: ") + e.what());
    return kExitMiddleware;
  } catch (const std::invalid_argument& e) {
    Fail(e.what());
    return kExitBadInput;
  }
}

}  // namespace auvsim::cli
