#include "common/channel/pipe_channel.hpp"

#include <algorithm>
#include <limits>
#include <utility>

namespace auvsim {

PipeChannel::PipeChannel(std::vector<LinkKey> links, const LinkFactory& make_link,
                         channel::LinkProfile base)
    : links_(std::move(links)), base_(std::move(base)) {
  state_.reserve(links_.size());
  for (std::size_t i = 0; i < links_.size(); ++i) {
    LinkState st;
    st.link = make_link(links_[i].src, links_[i].dst);
    state_.push_back(std::move(st));
    sources_[links_[i].src].push_back(i);
  }
}

bool PipeChannel::Submit(const PositionSample& s, const Vec3& p_true, double t_now,
                         const WriterId& /*writer*/, std::vector<LinkEvent>* events) {
  const auto it = sources_.find(s.src);
  if (it == sources_.end()) return false;
  positions_[s.src] = p_true;  // the sender where it was when it measured
  for (const std::size_t i : it->second) {
    LinkState& st = state_[i];
    double range_m = 0.0;
    const auto p_dst = positions_.find(links_[i].dst);
    if (p_dst != positions_.end()) {
      range_m = (p_true - p_dst->second).norm();
    } else {
      ++unknown_range_;
    }
    const SendOutcome out = st.link->Send(s, t_now, range_m);
    if (events == nullptr) continue;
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
      events->push_back(std::move(e));
    }
  }
  return true;
}

std::vector<PositionDelivery> PipeChannel::TakeDue(double t_now, std::vector<LinkEvent>* events) {
  std::vector<PositionDelivery> due;
  for (std::size_t i = 0; i < state_.size(); ++i) {
    LinkState& st = state_[i];
    const int dst = links_[i].dst;
    st.link->Deliver(t_now, [&](const PositionSample& s, double t_rx, bool duplicate) {
      st.delay.Add(t_rx - s.t_tx);
      due.push_back(PositionDelivery{dst, s, t_rx});
      if (events == nullptr) return;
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
      events->push_back(std::move(e));
    });
  }
  std::stable_sort(
      due.begin(), due.end(),
      [](const PositionDelivery& a, const PositionDelivery& b) { return a.t_rx < b.t_rx; });
  return due;
}

double PipeChannel::NextDueTime() const {
  double t = std::numeric_limits<double>::infinity();
  for (const auto& st : state_) t = std::min(t, st.link->NextDeliveryTime());
  return t;
}

std::string PipeChannel::Check(const channel::LinkProfile& profile) const {
  if (!profile.medium.present) return {};
  return "a shared-medium profile needs the run to start on one (communication.link_profile)";
}

std::string PipeChannel::Apply(const LinkProfileChange& change) {
  std::string why = Check(*change.profile);
  if (why.empty()) state_[change.link].link->SetProfile(*change.profile);
  return why;
}

std::vector<LinkStatsSample> PipeChannel::Stats(double t) const {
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
    s.dropped_by_reason = c.dropped_by_reason;
    s.delay_mean = st.delay.mean();
    s.delay_p50 = st.delay.Quantile(0.5);
    s.delay_p99 = st.delay.Quantile(0.99);
    s.delay_max = st.delay.max();
    s.profile = st.link->ProfileName();
    s.t = t;
    out.push_back(std::move(s));
  }
  return out;
}

LinkCounters PipeChannel::Counters(const LinkKey& link) const {
  for (std::size_t i = 0; i < links_.size(); ++i) {
    if (links_[i] == link) return state_[i].link->counters();
  }
  return {};
}

std::string PipeChannel::Describe() const {
  return "pipes: " + std::to_string(links_.size()) + " links, profile '" + base_.name + "'";
}

}  // namespace auvsim
