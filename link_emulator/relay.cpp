#include "link_emulator/relay.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "common/channel/pipe_channel.hpp"

namespace auvsim {

Relay::Relay(std::unique_ptr<Channel> channel) : channel_(std::move(channel)) {}

Relay::Relay(std::vector<LinkKey> links, const LinkFactory& make_link)
    : Relay(std::make_unique<PipeChannel>(std::move(links), make_link, channel::IdealProfile())) {}

bool Relay::Ingest(const PositionSample& s, const Vec3& p_true, double t_now,
                   const WriterId& writer) {
  std::lock_guard lock(mutex_);
  if (!channel_->Carries(s.src)) {
    ++unrouted_;
    return false;
  }
  AdvanceLocked(t_now);  // the profile active at the sample's time decides its fate
  // Sequence numbers start at 1, so a first sample with seq > 1 also reveals a local loss. The
  // guard handles wraparound and refuses jumps no sender's counter makes (a poisoned sample
  // counts no gaps and the next one re-synchronises).
  SourceState& src = sources_[s.src];
  const SequenceGuard::Result order = src.seq.Offer(s.seq, true);
  src.gaps += order.missing;
  if (order.order == SequenceGuard::Order::kOld) ++out_of_order_;
  if (order.order == SequenceGuard::Order::kJump) ++seq_jumps_;
  if (!channel_->Submit(s, p_true, t_now, writer, EventsLocked())) ++unrouted_;
  return true;
}

void Relay::WriterMatched(const WriterId& writer) {
  std::lock_guard lock(mutex_);
  channel_->WriterMatched(writer);
}

void Relay::WriterLost(const WriterId& writer) {
  std::lock_guard lock(mutex_);
  channel_->WriterLost(writer);
}

void Relay::EnableEventLog() {
  std::lock_guard lock(mutex_);
  event_log_ = true;
  channel_->EnableEventLog();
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

void Relay::WithChannel(const std::function<void(const Channel&)>& fn) const {
  std::lock_guard lock(mutex_);
  fn(*channel_);
}

void Relay::AdvanceLocked(double t_now) {
  if (!scheduler_) return;
  for (LinkProfileChange& c : scheduler_->Advance(t_now)) {
    const std::string why = channel_->Apply(c);
    if (!why.empty()) {
      refusals_.push_back(c.Describe() + ": " + why);
      continue;  // the channel stays as it was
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
  channel_->UpdatePosition(id, p_N);
}

double Relay::NextDeliveryTime() const {
  std::lock_guard lock(mutex_);
  return channel_->NextDueTime();
}

std::vector<PositionDelivery> Relay::TakeDue(double t_now) {
  std::lock_guard lock(mutex_);
  AdvanceLocked(t_now);
  return channel_->TakeDue(t_now, EventsLocked());
}

std::vector<LinkStatsSample> Relay::Stats(double t_now) const {
  std::lock_guard lock(mutex_);
  std::vector<LinkStatsSample> out = channel_->Stats(t_now);
  for (LinkStatsSample& s : out) {
    const auto it = sources_.find(s.src);
    s.unintended_gaps = it != sources_.end() ? it->second.gaps : 0;
  }
  return out;
}

std::optional<MediumRecord> Relay::Record() const {
  std::lock_guard lock(mutex_);
  return channel_->Record();
}

std::string Relay::Check(const channel::LinkProfile& profile) const {
  std::lock_guard lock(mutex_);
  return channel_->Check(profile);
}

std::string Relay::Describe() const {
  std::lock_guard lock(mutex_);
  return channel_->Describe();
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
  return channel_->unknown_range_sends();
}

}  // namespace auvsim
