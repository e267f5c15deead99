#include "view/feed.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <nlohmann/json.hpp>
#include <utility>

#include "common/channel/channel_link.hpp"
#include "common/channel/link_profile.hpp"
#include "view/channels.hpp"

namespace auvsim::view {
namespace {

using nlohmann::json;

constexpr std::size_t kHistory = 1000;          // /events kept for new subscribers
constexpr std::size_t kMaxPendingTicks = 4096;  // ticks waiting for a vehicle
constexpr std::size_t kMaxFrames = 65536;       // frames waiting for receivers
constexpr std::size_t kEmittedFrames = 16384;   // frame keys remembered against late events
constexpr double kFrameWaitS = 30.0;            // sim s a frame waits for its receivers
constexpr std::size_t kLinkReports = 8;         // per link, for /status

json Stamp(std::uint64_t ns) { return {{"sec", ns / 1000000000u}, {"nsec", ns % 1000000000u}}; }
json Vec(double x, double y, double z) { return {{"x", x}, {"y", y}, {"z", z}}; }
json Vec(const Vec3& p) { return Vec(p.x(), p.y(), p.z()); }
json Rgba(double r, double g, double b, double a) {
  return {{"r", r}, {"g", g}, {"b", b}, {"a", a}};
}
json Identity() { return {{"x", 0.0}, {"y", 0.0}, {"z", 0.0}, {"w", 1.0}}; }
json Pose(const Vec3& p, const json& q) { return {{"position", Vec(p)}, {"orientation", q}}; }
json OrNull(double v, bool present) { return present ? json(v) : json(nullptr); }

/// The body orientation of eta (phi, theta, psi: ZYX Euler angles) as a quaternion.
json Orientation(const Vec6& eta) {
  const double cr = std::cos(eta(3) / 2), sr = std::sin(eta(3) / 2);
  const double cp = std::cos(eta(4) / 2), sp = std::sin(eta(4) / 2);
  const double cy = std::cos(eta(5) / 2), sy = std::sin(eta(5) / 2);
  return {{"x", sr * cp * cy - cr * sp * sy},
          {"y", cr * sp * cy + sr * cp * sy},
          {"z", cr * cp * sy - sr * sp * cy},
          {"w", cr * cp * cy + sr * sp * sy}};
}

/// Colour of a link by the age of the follower's newest leader sample: green when fresh, red
/// from 5 s on, grey before any (docs/view/README.md "The page").
json AgeColor(double age_s) {
  if (age_s < 0.0) return Rgba(0.6, 0.6, 0.6, 0.8);
  if (age_s < 0.5) return Rgba(0.1, 0.75, 0.2, 1.0);
  if (age_s < 2.0) return Rgba(0.85, 0.8, 0.1, 1.0);
  if (age_s < 5.0) return Rgba(0.95, 0.5, 0.1, 1.0);
  return Rgba(0.9, 0.1, 0.1, 1.0);
}

std::string Seconds(double s) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2f", s);
  return text;
}

int EventLevel(const std::string& kind) {
  static const std::set<std::string> kWarnings = {"link_command_refused", "truth_gap",
                                                  "link_events_lost", "vehicle_silent"};
  if (kind == "monitor_error") return 4;
  return kWarnings.count(kind) > 0 ? 3 : 2;
}

json LinkJson(const LinkStatsSample& s) {
  json reasons = json::object();
  for (const auto& [reason, n] : s.dropped_by_reason) reasons[reason] = n;
  return {{"timestamp", Stamp(LogTimeNs(s.t))},
          {"t", s.t},
          {"src", s.src},
          {"dst", s.dst},
          {"profile", s.profile},
          {"sent", s.sent},
          {"delivered", s.delivered},
          {"dropped", s.dropped},
          {"in_flight", s.in_flight},
          {"unintended_gaps", s.unintended_gaps},
          {"delivery_ratio", OrNull(static_cast<double>(s.delivered) /
                                        static_cast<double>(std::max<std::uint64_t>(s.sent, 1)),
                                    s.sent > 0)},
          {"delay_mean_s", s.delay_mean},
          {"delay_p50_s", s.delay_p50},
          {"delay_p99_s", s.delay_p99},
          {"delay_max_s", s.delay_max},
          {"dropped_by_reason", reasons}};
}

json MediumJson(const MediumStatsSample& m) {
  json nodes = json::array(), pairs = json::array();
  for (const MediumNodeRecord& n : m.medium.nodes) {
    nodes.push_back({{"id", n.id},
                     {"airtime_s", n.airtime_s},
                     {"sender", n.sender},
                     {"received", n.received},
                     {"overheard", n.overheard}});
  }
  for (const MediumPairRecord& p : m.medium.pairs) {
    pairs.push_back(
        {{"src", p.src}, {"dst", p.dst}, {"listened", p.listened}, {"outcomes", p.outcomes}});
  }
  return {{"timestamp", Stamp(LogTimeNs(m.t))},
          {"t", m.t},
          {"profile", m.medium.profile},
          {"mac", m.medium.mac},
          {"mode", m.medium.mode},
          {"airtime_s", m.medium.airtime_s},
          {"cycle_s", m.medium.cycle_s},
          {"nodes", nodes},
          {"pairs", pairs}};
}

// SQLite stores an integral REAL as an integer, so a recorded -0.0 reads back as 0.0: the feed
// drops the sign of zero from everything it is given (x + 0.0 is +0.0 for x = -0.0 and x
// otherwise), so that a live run and its replay show the same numbers.
double Unsigned0(double x) { return x + 0.0; }
template <class M>
void Unsigned0(M& m) {
  m.array() += 0.0;
}

}  // namespace

std::uint64_t LogTimeNs(double t) {
  if (!(t > 0.0)) return 0;
  return static_cast<std::uint64_t>(std::llround(t * 1e9));
}

FeedConfig FeedConfigFor(const Scenario& sc) {
  FeedConfig c;
  c.scenario = sc.name;
  c.duration_s = sc.duration_s;
  c.monitor_hz = sc.monitor_hz;
  for (const VehicleSpec& v : sc.vehicles) {
    c.ids.push_back(v.id);
    if (v.leader) {
      c.leader[v.id] = *v.leader;
      c.offset[v.id] = v.offset_m;
    }
  }
  if (OnSharedMedium(sc)) {
    try {
      c.frame_airtime_s = channel::MediumAirtimeS(LoadScenarioProfile(sc));
      c.medium = true;
    } catch (const std::exception&) {
      c.medium = false;  // the emulator reports the profile; the view shows no frames
    }
  }
  c.grace_s = std::max(2.0, 5.0 / sc.monitor_hz);
  c.silence_s = std::max(2.0, 10.0 / sc.monitor_hz);
  c.scene_every = std::max(1, static_cast<int>(std::lround(sc.monitor_hz / 5.0)));
  return c;
}

ViewFeed::ViewFeed(FeedConfig config) : c_(std::move(config)) {
  for (std::size_t i = 0; i < c_.ids.size(); ++i) index_[c_.ids[i]] = i;
}

void ViewFeed::Push(std::uint32_t channel, double t, std::string payload) {
  out_.push_back(Message{channel, LogTimeNs(t), std::move(payload)});
}

void ViewFeed::Take(std::vector<Message>& out) {
  out.insert(out.end(), std::make_move_iterator(out_.begin()), std::make_move_iterator(out_.end()));
  out_.clear();
  events_pending_ = 0;
  status_pending_ = false;
}

void ViewFeed::Latched(std::uint32_t channel, std::vector<Message>& out) const {
  // What is still waiting for Take() reaches this subscriber then: not twice.
  if (channel == kEvents) {
    out.insert(out.end(), history_.begin(),
               history_.end() - static_cast<std::ptrdiff_t>(events_pending_));
  }
  if (channel == kStatus && status_ && !status_pending_) out.push_back(*status_);
  if (channel == kMediumStats && medium_) out.push_back(*medium_);
  if (channel == kLinks) {
    for (const auto& [key, s] : newest_link_) {
      out.push_back(Message{kLinks, LogTimeNs(s.t), LinkJson(s).dump()});
    }
  }
}

// --- truth ------------------------------------------------------------------------------------

void ViewFeed::Add(const VehicleTruth& sample) {
  if (index_.count(sample.id) == 0) return;
  VehicleTruth v = sample;
  v.t = Unsigned0(v.t);
  Unsigned0(v.eta);
  Unsigned0(v.nu);
  Unsigned0(v.p_desired);
  Unsigned0(v.p_estimate);
  v.info_age_s = Unsigned0(v.info_age_s);
  if (v.t <= last_tick_t_) {
    ++counters_.late_truth;
    return;
  }
  std::vector<VehicleTruth>& tick = pending_[v.t];
  for (const VehicleTruth& s : tick) {
    if (s.id == v.id) return;  // the monitor accepts one per half period: never twice
  }
  tick.push_back(v);
  newest_truth_t_ = std::max(newest_truth_t_, v.t);
  newest_t_ = std::max(newest_t_, v.t);
  EmitReadyTicks(false);
}

void ViewFeed::EmitReadyTicks(bool all) {
  while (!pending_.empty()) {
    auto first = pending_.begin();
    const bool complete = first->second.size() == c_.ids.size();
    if (!all && !complete && newest_truth_t_ - first->first <= c_.grace_s &&
        pending_.size() <= kMaxPendingTicks) {
      return;
    }
    if (!complete) ++counters_.partial_ticks;
    const double t = first->first;
    std::vector<VehicleTruth> samples = std::move(first->second);
    pending_.erase(first);
    EmitTick(t, samples);
  }
}

void ViewFeed::EmitTick(double t, std::vector<VehicleTruth>& samples) {
  ++counters_.ticks;
  last_tick_t_ = t;
  std::sort(samples.begin(), samples.end(), [this](const VehicleTruth& a, const VehicleTruth& b) {
    return index_[a.id] < index_[b.id];
  });
  DetectSilence(t, samples);
  const json stamp = Stamp(LogTimeNs(t));
  if (Want(kVehicles)) {
    json vehicles = json::array();
    for (const VehicleTruth& v : samples) {
      const auto leader = c_.leader.find(v.id);
      vehicles.push_back({{"id", v.id},
                          {"leader", leader == c_.leader.end() ? 0 : leader->second},
                          {"x", v.eta(0)},
                          {"y", v.eta(1)},
                          {"z", v.eta(2)},
                          {"phi", v.eta(3)},
                          {"theta", v.eta(4)},
                          {"psi", v.eta(5)},
                          {"u", v.nu(0)},
                          {"v", v.nu(1)},
                          {"w", v.nu(2)},
                          {"xd", v.p_desired.x()},
                          {"yd", v.p_desired.y()},
                          {"zd", v.p_desired.z()},
                          {"xe", v.p_estimate.x()},
                          {"ye", v.p_estimate.y()},
                          {"ze", v.p_estimate.z()},
                          {"info_age_s", OrNull(v.info_age_s, v.info_age_s >= 0.0)},
                          {"ticks", v.ticks},
                          {"overruns", v.overruns},
                          {"accepted", v.accepted},
                          {"stale", v.stale},
                          {"rejected", v.rejected}});
    }
    Push(kVehicles, t, json{{"timestamp", stamp}, {"t", t}, {"vehicles", vehicles}}.dump());
  }
  const auto poses = [&](std::uint32_t channel, auto&& pose_of) {
    if (!Want(channel)) return;
    json list = json::array();
    for (const VehicleTruth& v : samples) list.push_back(pose_of(v));
    Push(channel, t, json{{"timestamp", stamp}, {"frame_id", "ned"}, {"poses", list}}.dump());
  };
  poses(kPosesTrue,
        [](const VehicleTruth& v) { return Pose(v.eta.head<3>(), Orientation(v.eta)); });
  poses(kPosesEstimate, [](const VehicleTruth& v) { return Pose(v.p_estimate, Identity()); });
  poses(kPosesDesired, [](const VehicleTruth& v) { return Pose(v.p_desired, Identity()); });
  if (Want(kPairs)) {
    std::map<int, const VehicleTruth*> by_id;
    for (const VehicleTruth& v : samples) by_id[v.id] = &v;
    json pairs = json::array();
    for (const VehicleTruth& f : samples) {
      const auto leader = c_.leader.find(f.id);
      if (leader == c_.leader.end() || by_id.count(leader->second) == 0) continue;
      const Vec3 e = f.eta.head<3>() - by_id[leader->second]->eta.head<3>() - c_.offset[f.id];
      pairs.push_back({{"leader", leader->second},
                       {"follower", f.id},
                       {"error_m", e.norm()},
                       {"ex", e.x()},
                       {"ey", e.y()},
                       {"ez", e.z()},
                       {"info_age_s", OrNull(f.info_age_s, f.info_age_s >= 0.0)}});
    }
    Push(kPairs, t, json{{"timestamp", stamp}, {"t", t}, {"pairs", pairs}}.dump());
  }
  const long tick = std::lround(t * c_.monitor_hz);
  if (Want(kScene) && tick % c_.scene_every == 0) EmitScene(t, samples);
  const long second = static_cast<long>(std::floor(t + 1e-9));
  if (second != last_status_second_) {
    last_status_second_ = second;
    EmitStatus(t, samples);
    if (Want(kTf)) {
      const double a = std::sqrt(0.5);  // NED -> x east, y north, z up: 180 deg about (1,1,0)
      json tf = {{"timestamp", stamp},
                 {"parent_frame_id", "world"},
                 {"child_frame_id", "ned"},
                 {"translation", Vec(0.0, 0.0, 0.0)},
                 {"rotation", {{"x", a}, {"y", a}, {"z", 0.0}, {"w", 0.0}}}};
      Push(kTf, t, json{{"transforms", json::array({tf})}}.dump());
    }
  }
  EmitOldFrames(t);
}

void ViewFeed::DetectSilence(double t, const std::vector<VehicleTruth>& samples) {
  std::set<int> present;
  for (const VehicleTruth& v : samples) present.insert(v.id);
  for (const int id : c_.ids) {
    const auto seen = last_seen_.find(id);
    if (present.count(id) > 0) {
      if (silent_.erase(id) > 0) {
        Add(RunEvent(t, "vehicle_resumed",
                     "vehicle " + std::to_string(id) + ": truth again after " +
                         Seconds(t - seen->second) + " s"));
      }
      last_seen_[id] = t;
    } else if (seen != last_seen_.end() && silent_.count(id) == 0 &&
               t - seen->second > c_.silence_s) {
      silent_.insert(id);
      Add(RunEvent(t, "vehicle_silent",
                   "vehicle " + std::to_string(id) +
                       ": no truth since t = " + Seconds(seen->second) +
                       " s while the others report (its process died or stalled)"));
    }
  }
}

std::optional<double> ViewFeed::DeliveryBefore(double t) const {
  std::uint64_t sent = 0, delivered = 0;
  for (const auto& [key, reports] : reports_) {
    for (auto r = reports.rbegin(); r != reports.rend(); ++r) {
      if (r->t <= t - 1.0) {
        sent += r->sent;
        delivered += r->delivered;
        break;
      }
    }
  }
  if (sent == 0) return std::nullopt;
  return static_cast<double>(delivered) / static_cast<double>(sent);
}

void ViewFeed::EmitStatus(double t, const std::vector<VehicleTruth>& samples) {
  std::map<int, const VehicleTruth*> by_id;
  for (const VehicleTruth& v : samples) by_id[v.id] = &v;
  std::optional<double> leader_err, worst;
  int worst_id = 0, slowest = 0;
  double slowest_rate = 0.0;
  std::uint64_t ticks = 0, overruns = 0;
  for (const VehicleTruth& v : samples) {
    ticks += v.ticks;
    overruns += v.overruns;
    const std::uint64_t all = v.ticks + v.overruns;
    const double rate = all == 0 ? 0.0 : static_cast<double>(v.overruns) / static_cast<double>(all);
    if (rate > slowest_rate) {
      slowest_rate = rate;
      slowest = v.id;
    }
    const auto leader = c_.leader.find(v.id);
    if (leader == c_.leader.end()) {
      leader_err = (v.eta.head<3>() - v.p_desired).norm();
      continue;
    }
    if (by_id.count(leader->second) == 0) continue;
    const double e =
        (v.eta.head<3>() - by_id[leader->second]->eta.head<3>() - c_.offset[v.id]).norm();
    if (!worst || e > *worst) {
      worst = e;
      worst_id = v.id;
    }
  }
  const std::optional<double> delivery = DeliveryBefore(t);
  const bool any = ticks + overruns > 0;
  const json status = {{"timestamp", Stamp(LogTimeNs(t))},
                       {"t", t},
                       {"scenario", c_.scenario},
                       {"duration_s", c_.duration_s},
                       {"vehicles", c_.ids.size()},
                       {"reporting", samples.size()},
                       {"silent", silent_},
                       {"leader_error_m", OrNull(leader_err.value_or(0.0), leader_err.has_value())},
                       {"worst_pair_m", OrNull(worst.value_or(0.0), worst.has_value())},
                       {"worst_pair_follower", worst_id},
                       {"delivery_ratio", OrNull(delivery.value_or(0.0), delivery.has_value())},
                       {"miss_rate", OrNull(static_cast<double>(overruns) /
                                                static_cast<double>(any ? ticks + overruns : 1),
                                            any)},
                       {"slowest_id", slowest},
                       {"slowest_miss_rate", slowest_rate},
                       {"overruns", overruns}};
  status_ = Message{kStatus, LogTimeNs(t), status.dump()};
  if (Want(kStatus)) {
    out_.push_back(*status_);
    status_pending_ = true;
  }
}

void ViewFeed::EmitScene(double t, const std::vector<VehicleTruth>& samples) {
  const json stamp = Stamp(LogTimeNs(t));
  std::map<int, const VehicleTruth*> by_id;
  for (const VehicleTruth& v : samples) by_id[v.id] = &v;
  json entities = json::array();
  for (const VehicleTruth& v : samples) {
    const auto leader = c_.leader.find(v.id);
    const bool global = leader == c_.leader.end();
    const Vec3 p = v.eta.head<3>();
    const json body = global ? Rgba(0.85, 0.15, 0.15, 1.0) : Rgba(0.15, 0.4, 0.9, 1.0);
    json lines = json::array();
    if (!global && by_id.count(leader->second) > 0) {
      lines.push_back({{"type", 0},
                       {"pose", Pose(Vec3::Zero(), Identity())},
                       {"thickness", 2.0},
                       {"scale_invariant", true},
                       {"points", json::array({Vec(p), Vec(by_id[leader->second]->eta.head<3>())})},
                       {"color", AgeColor(v.info_age_s)},
                       {"colors", json::array()},
                       {"indices", json::array()}});
    }
    entities.push_back(
        {{"timestamp", stamp},
         {"frame_id", "ned"},
         {"id", "vehicle/" + std::to_string(v.id)},
         {"lifetime", {{"sec", 0}, {"nsec", 0}}},
         {"frame_locked", false},
         {"metadata", json::array({{{"key", "leader"},
                                    {"value", global ? std::string("none")
                                                     : std::to_string(leader->second)}}})},
         {"arrows", json::array({{{"pose", Pose(p, Orientation(v.eta))},
                                  {"shaft_length", 1.2},
                                  {"shaft_diameter", 0.15},
                                  {"head_length", 0.5},
                                  {"head_diameter", 0.35},
                                  {"color", body}}})},
         {"cubes", json::array({{{"pose", Pose(v.p_desired, Identity())},
                                 {"size", Vec(0.5, 0.5, 0.5)},
                                 {"color", Rgba(0.2, 0.7, 0.3, 0.5)}}})},
         {"spheres",
          json::array(
              {{{"pose", Pose(p, Identity())}, {"size", Vec(0.6, 0.6, 0.6)}, {"color", body}},
               {{"pose", Pose(v.p_estimate, Identity())},
                {"size", Vec(0.3, 0.3, 0.3)},
                {"color", Rgba(0.95, 0.6, 0.1, 0.8)}}})},
         {"cylinders", json::array()},
         {"lines", lines},
         {"triangles", json::array()},
         {"texts", json::array({{{"pose", Pose(p + Vec3(0.0, 0.0, -1.0), Identity())},
                                 {"billboard", true},
                                 {"font_size", 14.0},
                                 {"scale_invariant", true},
                                 {"color", Rgba(1.0, 1.0, 1.0, 1.0)},
                                 {"text", std::to_string(v.id)}}})},
         {"models", json::array()}});
  }
  Push(kScene, t, json{{"deletions", json::array()}, {"entities", entities}}.dump());
}

// --- links, events, medium ----------------------------------------------------------------------

void ViewFeed::Add(const LinkStatsSample& sample) {
  LinkStatsSample s = sample;
  s.t = Unsigned0(s.t);
  for (double* d : {&s.delay_mean, &s.delay_p50, &s.delay_p99, &s.delay_max}) *d = Unsigned0(*d);
  std::deque<LinkReport>& reports = reports_[{s.src, s.dst}];
  reports.push_back(LinkReport{s.t, s.sent, s.delivered});
  std::sort(reports.begin(), reports.end(),
            [](const LinkReport& a, const LinkReport& b) { return a.t < b.t; });
  if (reports.size() > kLinkReports) reports.pop_front();
  auto [it, added] = newest_link_.try_emplace({s.src, s.dst}, s);
  if (!added && s.t >= it->second.t) it->second = s;
  if (Want(kLinks)) Push(kLinks, s.t, LinkJson(s).dump());
}

void ViewFeed::Add(const RunEvent& event) {
  RunEvent e = event;
  e.t = Unsigned0(e.t);
  newest_t_ = std::max(newest_t_, e.t);
  std::string message = e.text.empty() ? e.kind : e.text;
  const json log = {{"timestamp", Stamp(LogTimeNs(e.t))},
                    {"level", EventLevel(e.kind)},
                    {"message", message},
                    {"name", e.kind},
                    {"file", ""},
                    {"line", 0}};
  Message m{kEvents, LogTimeNs(e.t), log.dump()};
  history_.push_back(m);
  if (history_.size() > kHistory) history_.pop_front();
  if (Want(kEvents)) {
    out_.push_back(std::move(m));
    events_pending_ = std::min(events_pending_ + 1, history_.size());
  }
}

void ViewFeed::Add(const MediumStatsSample& sample) {
  MediumStatsSample m = sample;
  m.t = Unsigned0(m.t);
  medium_ = Message{kMediumStats, LogTimeNs(m.t), MediumJson(m).dump()};
  if (Want(kMediumStats)) out_.push_back(*medium_);
}

void ViewFeed::Add(const LinkEvent& event) {
  if (!c_.medium) return;  // independent pipes: samples, not frames
  LinkEvent e = event;
  e.t_in = Unsigned0(e.t_in);
  e.t_rx = Unsigned0(e.t_rx);
  const FrameKey key{e.src, e.seq, e.t_in};
  if (emitted_frames_.count(key) > 0) return;  // its frame is out: late
  std::vector<LinkEvent>& receivers = frames_[key];
  for (const LinkEvent& r : receivers) {
    if (r.dst == e.dst) return;  // a duplicate copy: one outcome per receiver
  }
  receivers.push_back(e);
  const auto it = frames_.find(key);
  if (receivers.size() + 1 >= c_.ids.size()) {
    EmitFrame(it);
  } else if (frames_.size() > kMaxFrames) {
    EmitFrame(frames_.begin());
  }
}

void ViewFeed::EmitOldFrames(double t) {
  while (!frames_.empty()) {
    auto oldest = std::min_element(
        frames_.begin(), frames_.end(),
        [](const auto& a, const auto& b) { return std::get<2>(a.first) < std::get<2>(b.first); });
    if (std::get<2>(oldest->first) > t - kFrameWaitS) return;
    EmitFrame(oldest);
  }
}

void ViewFeed::EmitFrame(std::map<FrameKey, std::vector<LinkEvent>>::iterator it) {
  const auto [sender, seq, t_start] = it->first;
  std::vector<LinkEvent>& receivers = it->second;
  ++counters_.frames;
  if (receivers.size() + 1 < c_.ids.size()) ++counters_.partial_frames;
  std::sort(receivers.begin(), receivers.end(),
            [](const LinkEvent& a, const LinkEvent& b) { return a.dst < b.dst; });
  if (Want(kFrames)) {
    json list = json::array();
    for (const LinkEvent& r : receivers) {
      const bool dropped = r.fate == LinkEvent::Fate::kDropped;
      list.push_back({{"id", r.dst},
                      {"outcome", dropped ? r.reason : std::string("delivered")},
                      {"t_rx", OrNull(r.t_rx, !dropped)}});
    }
    Push(kFrames, t_start,
         json{{"timestamp", Stamp(LogTimeNs(t_start))},
              {"t_start", t_start},
              {"airtime_s", c_.frame_airtime_s},
              {"sender", sender},
              {"seq", seq},
              {"receivers", list}}
             .dump());
  }
  emitted_frames_.insert(it->first);
  emitted_order_.push_back(it->first);
  if (emitted_order_.size() > kEmittedFrames) {
    emitted_frames_.erase(emitted_order_.front());
    emitted_order_.pop_front();
  }
  frames_.erase(it);
}

void ViewFeed::Finish() {
  EmitReadyTicks(true);
  while (!frames_.empty()) EmitFrame(frames_.begin());
}

}  // namespace auvsim::view
