#include "common/channel/medium_channel.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "common/channel/mac.hpp"

namespace auvsim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

MediumChannel::MediumChannel(const channel::LinkProfile& profile, const Scenario& scenario)
    : channel_(profile, scenario),
      links_(ScenarioLinks(scenario)),
      period_(1.0 / scenario.communication.rate_hz),
      nodes_(scenario.vehicles.size()),
      positions_(scenario.vehicles.size(), Vec3::Zero()) {
  for (std::size_t i = 0; i < scenario.vehicles.size(); ++i) {
    positions_[i] = scenario.vehicles[i].initial.position_m;
  }
}

std::size_t MediumChannel::IndexOf(int id) const {
  const std::vector<int>& ids = medium().node_ids();
  return static_cast<std::size_t>(std::find(ids.begin(), ids.end(), id) - ids.begin());
}

bool MediumChannel::Submit(const PositionSample& s, const Vec3& p_true, double /*t_now*/,
                           const WriterId& writer, std::vector<LinkEvent>* /*events*/) {
  const std::size_t i = IndexOf(s.src);
  if (i >= nodes_.size() || !std::isfinite(s.t_tx)) return false;
  Node& n = nodes_[i];
  started_ = true;
  n.writers.insert(writer);
  // A writer whose match was not seen (its data came first) is live until it is lost.
  if (writer != WriterId{} && lost_writers_.count(writer) == 0) live_writers_[writer] = true;
  n.stamp = std::max(n.stamp, s.t_tx);
  const auto at = std::upper_bound(n.queue.begin(), n.queue.end(), s.t_tx,
                                   [](double t, const Queued& q) { return t < q.sample.t_tx; });
  n.queue.insert(at, Queued{s, p_true});
  return true;
}

void MediumChannel::UpdatePosition(int id, const Vec3& p_N) {
  const std::size_t i = IndexOf(id);
  if (i >= nodes_.size()) return;
  if (!nodes_[i].has_position) positions_[i] = p_N;  // no sample yet
}

void MediumChannel::WriterMatched(const WriterId& writer) {
  tracking_writers_ = true;
  bool carried = false;  // its data may have come first
  for (const Node& n : nodes_) carried = carried || n.writers.count(writer) > 0;
  live_writers_.emplace(writer, carried);
  lost_writers_.erase(writer);  // rediscovered
}

void MediumChannel::WriterLost(const WriterId& writer) {
  std::vector<bool> before;
  for (const Node& n : nodes_) before.push_back(Awaited(n));
  live_writers_.erase(writer);
  lost_writers_.insert(writer);
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    if (before[i] && !Awaited(nodes_[i])) ++totals_.nodes_let_go;
  }
}

bool MediumChannel::Awaited(const Node& n) const {
  if (!n.writers.empty()) {
    return std::any_of(n.writers.begin(), n.writers.end(), [&](const WriterId& w) {
      return w == WriterId{} || live_writers_.count(w) > 0;
    });
  }
  // Not heard from yet: it may own a live writer that has carried nothing yet.
  if (!tracking_writers_) return true;
  return std::any_of(live_writers_.begin(), live_writers_.end(),
                     [](const auto& w) { return !w.second; });
}

double MediumChannel::Horizon() const {
  double h = kInf;
  for (const Node& n : nodes_) {
    if (Awaited(n)) h = std::min(h, n.stamp + period_);
  }
  return h;
}

double MediumChannel::EarliestQueued() const {
  double t = kInf;
  for (const Node& n : nodes_) {
    if (!n.queue.empty()) t = std::min(t, n.queue.front().sample.t_tx);
  }
  return t;
}

void MediumChannel::Advance(double t, std::vector<PositionDelivery>& out) {
  if (t <= t_medium_) return;
  t_medium_ = t;
  for (const channel::MediumDelivery& d : channel_.Advance(t, positions_)) {
    out.push_back(PositionDelivery{d.dst, d.sample, d.t_rx});
  }
}

std::vector<PositionDelivery> MediumChannel::TakeDue(double t_now, std::vector<LinkEvent>* events) {
  if (!started_) return {};  // before the first sample (the epoch): the medium waits at 0
  const double limit = std::min(t_now, channel::Medium::SettledBefore(Horizon()));
  std::vector<PositionDelivery> out;
  // Each queued sample is offered at its own stamp, after every event before it.
  for (double t_in = EarliestQueued(); t_in <= limit; t_in = EarliestQueued()) {
    Advance(channel::Medium::SettledBefore(t_in), out);
    for (std::size_t i = 0; i < nodes_.size(); ++i) {
      Node& n = nodes_[i];
      while (!n.queue.empty() && n.queue.front().sample.t_tx <= t_in) {
        const Queued& q = n.queue.front();
        if (q.sample.t_tx < t_medium_) ++totals_.late_inputs;
        // The sender's true position at its measurement time: the range of its next frames.
        positions_[i] = q.p_true;
        n.has_position = true;
        channel_.Offer(q.sample, t_in);
        n.queue.pop_front();
      }
    }
  }
  Advance(limit, out);
  if (events != nullptr) Log(t_now, out, *events);
  return out;
}

void MediumChannel::Log(double t_now, const std::vector<PositionDelivery>& due,
                        std::vector<LinkEvent>& events) {
  // A fate is logged when the medium decides it, a delivered frame when it is handed over.
  for (const channel::ArrivalRecord& r : channel_.TakeRecords()) {
    LinkEvent e;
    e.src = r.src;
    e.dst = r.dst;
    e.seq = r.sample.seq;
    e.t_tx = r.sample.t_tx;
    e.t_in = r.t_emit;  // on the air from then
    if (r.outcome == channel::Outcome::kDelivered && r.wanted) {
      e.t_rx = r.t_end + medium().profile().latency_s;
      awaiting_[{r.src, r.dst, r.sample.seq}] = std::move(e);
      continue;
    }
    e.fate = LinkEvent::Fate::kDropped;
    e.reason = r.outcome == channel::Outcome::kDelivered
                   ? std::string("overheard")
                   : std::string(channel::OutcomeName(r.outcome));
    events.push_back(std::move(e));
  }
  for (const PositionDelivery& d : due) {
    const auto it = awaiting_.find({d.sample.src, d.dst, d.sample.seq});
    if (it == awaiting_.end()) continue;
    LinkEvent e = std::move(it->second);
    awaiting_.erase(it);
    e.t_rx = d.t_rx;
    e.t_out = t_now;
    events.push_back(std::move(e));
  }
}

double MediumChannel::NextDueTime() const {
  const double next = std::min(medium().NextEventTime(), EarliestQueued());
  if (!started_ || !std::isfinite(next)) return kInf;
  // Settled: due at its time; otherwise it waits for the missing sample or the loss of its
  // writer (both wake the delivery thread).
  return next <= channel::Medium::SettledBefore(Horizon()) ? next : kInf;
}

std::string MediumChannel::Check(const channel::LinkProfile& profile) const {
  if (!profile.medium.present) return {};
  std::vector<channel::ProfileIssue> issues =
      channel::CheckMediumVehicles(profile, medium().node_ids());
  if (issues.empty()) {
    try {
      channel::MacSchedule probe(profile, medium().node_ids(), 0);
    } catch (const channel::ProfileError& e) {
      issues = e.issues();
    }
  }
  if (issues.empty()) return {};
  return channel::ProfileError(issues).what();
}

std::string MediumChannel::Apply(const LinkProfileChange& change) {
  std::string why = channel_.Apply(change);
  if (why.empty()) names_[{change.key.src, change.key.dst}] = change.profile->name;
  return why;
}

std::vector<LinkStatsSample> MediumChannel::Stats(double t) const {
  std::vector<LinkStatsSample> out;
  for (const LinkKey& k : links_) {
    const LinkCounters c = channel_.Counters(k.src, k.dst);
    LinkStatsSample s;
    s.src = k.src;
    s.dst = k.dst;
    s.t = t;
    const auto name = names_.find({k.src, k.dst});
    s.profile = name != names_.end() ? name->second : medium().profile().name;
    s.sent = c.sent;
    s.delivered = c.delivered;
    s.dropped = c.dropped;
    s.in_flight = c.in_flight;  // decided but not yet handed over, or still on the air
    for (const auto& [reason, n] : c.dropped_by_reason) {
      if (n > 0) s.dropped_by_reason[reason] = n;
    }
    s.delay_mean = c.delay_mean_s;
    s.delay_p50 = c.delay_p50_s;
    s.delay_p99 = c.delay_p99_s;
    s.delay_max = c.delay_max_s;
    out.push_back(std::move(s));
  }
  return out;
}

std::string MediumChannel::Describe() const {
  const channel::LinkProfile& p = medium().profile();
  return "shared medium '" + p.name + "': " + std::to_string(nodes_.size()) + " nodes, MAC " +
         std::string(channel::MacTypeName(p.mac.type)) + ", airtime " +
         std::to_string(MediumAirtimeS(p)) + " s";
}

}  // namespace auvsim
