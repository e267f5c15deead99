#include "link_emulator/relay.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/channel_link.hpp"

namespace auvsim {

std::vector<DirectedLink> LinksFromScenario(const Scenario& scenario) {
  return ScenarioLinks(scenario);
}

LinkFactory IdealLinkFactory() {
  return [](int /*src*/, int /*dst*/) -> std::unique_ptr<Link> {
    return std::make_unique<IdealLink>();
  };
}

Relay::Relay(std::vector<DirectedLink> links, const LinkFactory& make_link)
    : links_(std::move(links)) {
  state_.reserve(links_.size());
  for (std::size_t i = 0; i < links_.size(); ++i) {
    LinkState st;
    st.link = make_link(links_[i].src, links_[i].dst);
    state_.push_back(std::move(st));
    sources_[links_[i].src].links.push_back(i);
  }
}

bool Relay::Ingest(const PositionSample& s, const Vec3& p_true, double t_now,
                   const WriterId& writer) {
  std::lock_guard lock(mutex_);
  if (medium_) {
    AdvanceLocked(t_now);
    if (!medium_->Ingest(s, p_true, writer)) ++unrouted_;
    return true;
  }
  const auto it = sources_.find(s.src);
  if (it == sources_.end()) {
    ++unrouted_;
    return false;
  }
  positions_[s.src] = p_true;  // the sender where it was when it measured
  AdvanceLocked(t_now);        // the profile active at the sample's time decides its fate
  SourceState& src = it->second;
  // Sequence numbers start at 1, so a first sample with seq > 1 also reveals a local loss. The
  // guard handles wraparound and refuses jumps no sender's counter makes (a poisoned sample
  // counts no gaps and the next one re-synchronises).
  const SequenceGuard::Result order = src.seq.Offer(s.seq, true);
  const std::uint64_t missing = order.missing;
  if (order.order == SequenceGuard::Order::kOld) ++out_of_order_;
  if (order.order == SequenceGuard::Order::kJump) ++seq_jumps_;

  const auto p_src = positions_.find(s.src);
  for (const std::size_t i : src.links) {
    LinkState& st = state_[i];
    st.unintended_gaps += missing;
    double range_m = 0.0;
    const auto p_dst = positions_.find(links_[i].dst);
    if (p_src != positions_.end() && p_dst != positions_.end()) {
      range_m = (p_src->second - p_dst->second).norm();
    } else {
      ++unknown_range_;
    }
    const SendOutcome out = st.link->Send(s, t_now, range_m);
    if (!event_log_) continue;
    if (out.delivered()) {
      LinkState::Scheduled& sch = st.scheduled[s.seq];
      sch.t_in = t_now;
      sch.copies += out.t_rx_duplicate ? 2 : 1;
    } else {
      LinkEvent e;
      e.src = s.src;
      e.dst = links_[i].dst;
      e.seq = s.seq;
      e.t_tx = s.t_tx;
      e.t_in = t_now;
      e.fate = LinkEvent::Fate::kDropped;
      e.reason = std::string(out.drop_reason);
      events_.push_back(std::move(e));
    }
  }
  return true;
}

void Relay::WriterMatched(const WriterId& writer) {
  std::lock_guard lock(mutex_);
  if (medium_) medium_->WriterMatched(writer);
}

void Relay::WriterLost(const WriterId& writer) {
  std::lock_guard lock(mutex_);
  if (medium_) medium_->WriterLost(writer);
}

void Relay::EnableEventLog() {
  std::lock_guard lock(mutex_);
  event_log_ = true;
  if (medium_) medium_->EnableEventLog();
}

void Relay::UseMedium(std::unique_ptr<MediumRelay> medium) {
  std::lock_guard lock(mutex_);
  medium_ = std::move(medium);
  if (event_log_) medium_->EnableEventLog();
}

bool Relay::WithMedium(const std::function<void(const MediumRelay&)>& fn) const {
  std::lock_guard lock(mutex_);
  if (!medium_) return false;
  fn(*medium_);
  return true;
}

std::vector<std::string> Relay::TakeRefusals() {
  std::lock_guard lock(mutex_);
  std::vector<std::string> out;
  out.swap(refusals_);
  return out;
}

std::vector<LinkEvent> Relay::TakeEvents() {
  std::lock_guard lock(mutex_);
  std::vector<LinkEvent> out;
  out.swap(events_);
  return out;
}

void Relay::SetScheduler(std::unique_ptr<LinkScheduler> scheduler) {
  std::lock_guard lock(mutex_);
  scheduler_ = std::move(scheduler);
}

bool Relay::WithScheduler(const std::function<void(LinkScheduler&)>& fn) {
  std::lock_guard lock(mutex_);
  if (!scheduler_) return false;
  fn(*scheduler_);
  return true;
}

void Relay::AdvanceLocked(double t_now) {
  if (!scheduler_) return;
  for (LinkProfileChange& c : scheduler_->Advance(t_now)) {
    if (medium_) {
      const std::string why = medium_->Apply(c);
      if (!why.empty()) {
        refusals_.push_back(c.Describe() + ": " + why);
        continue;  // the medium stays as it was
      }
    } else if (auto* link = dynamic_cast<ChannelLink*>(state_[c.link].link.get())) {
      link->SetProfile(*c.profile);
    }
    changes_.push_back(std::move(c));
  }
}

std::vector<LinkProfileChange> Relay::AdvanceSchedule(double t_now) {
  std::lock_guard lock(mutex_);
  AdvanceLocked(t_now);
  std::vector<LinkProfileChange> out;
  out.swap(changes_);
  return out;
}

double Relay::NextScheduleChange() const {
  std::lock_guard lock(mutex_);
  return scheduler_ ? scheduler_->NextChange() : std::numeric_limits<double>::infinity();
}

void Relay::UpdatePosition(int id, const Vec3& p_N) {
  std::lock_guard lock(mutex_);
  positions_[id] = p_N;
  if (medium_) medium_->UpdatePosition(id, p_N);
}

double Relay::NextDeliveryTime() const {
  std::lock_guard lock(mutex_);
  if (medium_) return medium_->NextDueTime();
  double t = std::numeric_limits<double>::infinity();
  for (const auto& st : state_) t = std::min(t, st.link->NextDeliveryTime());
  return t;
}

std::vector<PositionDelivery> Relay::TakeDue(double t_now) {
  std::vector<PositionDelivery> due;
  std::lock_guard lock(mutex_);
  if (medium_) {
    AdvanceLocked(t_now);
    return medium_->TakeDue(t_now, event_log_ ? &events_ : nullptr);
  }
  for (std::size_t i = 0; i < state_.size(); ++i) {
    LinkState& st = state_[i];
    const int dst = links_[i].dst;
    st.link->Deliver(t_now, [&](const PositionSample& s, double t_rx, bool duplicate) {
      st.delay.Add(t_rx - s.t_tx);
      due.push_back(PositionDelivery{dst, s, t_rx});
      if (!event_log_) return;
      LinkEvent e;
      e.src = s.src;
      e.dst = dst;
      e.seq = s.seq;
      e.t_tx = s.t_tx;
      e.t_in = std::numeric_limits<double>::quiet_NaN();  // unknown: sent before the log began
      if (const auto it = st.scheduled.find(s.seq); it != st.scheduled.end()) {
        e.t_in = it->second.t_in;
        if (--it->second.copies <= 0) st.scheduled.erase(it);
      }
      e.fate = duplicate ? LinkEvent::Fate::kDuplicate : LinkEvent::Fate::kDelivered;
      e.t_rx = t_rx;
      e.t_out = t_now;
      events_.push_back(std::move(e));
    });
  }
  std::stable_sort(
      due.begin(), due.end(),
      [](const PositionDelivery& a, const PositionDelivery& b) { return a.t_rx < b.t_rx; });
  return due;
}

std::vector<LinkStatsSample> Relay::Stats(double t_now) const {
  std::lock_guard lock(mutex_);
  if (medium_) return medium_->Stats(links_, t_now);
  std::vector<LinkStatsSample> out;
  out.reserve(state_.size());
  for (std::size_t i = 0; i < state_.size(); ++i) {
    const LinkState& st = state_[i];
    const LinkCounters c = st.link->counters();
    LinkStatsSample s;
    s.src = links_[i].src;
    s.dst = links_[i].dst;
    s.sent = c.sent;
    s.delivered = c.delivered;
    s.dropped = c.dropped;
    s.in_flight = c.in_flight;
    s.unintended_gaps = st.unintended_gaps;
    s.dropped_by_reason = c.dropped_by_reason;
    s.delay_mean = st.delay.mean();
    s.delay_p50 = st.delay.Quantile(0.5);
    s.delay_p99 = st.delay.Quantile(0.99);
    s.delay_max = st.delay.max();
    if (const auto* link = dynamic_cast<const ChannelLink*>(st.link.get())) {
      s.profile = link->model().profile().name;
    } else {
      s.profile = "ideal";
    }
    s.t = t_now;
    out.push_back(std::move(s));
  }
  return out;
}

std::uint64_t Relay::out_of_order_inputs() const {
  std::lock_guard lock(mutex_);
  return out_of_order_;
}

std::uint64_t Relay::seq_jumps() const {
  std::lock_guard lock(mutex_);
  return seq_jumps_;
}

std::uint64_t Relay::unrouted_inputs() const {
  std::lock_guard lock(mutex_);
  return unrouted_;
}

std::uint64_t Relay::unknown_range_sends() const {
  std::lock_guard lock(mutex_);
  return unknown_range_;
}

}  // namespace auvsim
