#include "common/channel/delivery_scheduler.hpp"

#include <algorithm>

namespace auvsim::channel {
namespace {
// Heap order: the top is the smallest (t_rx, order).
bool Later(const ScheduledDelivery& a, const ScheduledDelivery& b) {
  if (a.t_rx != b.t_rx) return a.t_rx > b.t_rx;
  return a.order > b.order;
}
}  // namespace

void DeliveryScheduler::Push(double t_rx, int dst, const PositionSample& sample, bool duplicate) {
  heap_.push_back(ScheduledDelivery{t_rx, next_order_++, dst, sample, duplicate});
  std::push_heap(heap_.begin(), heap_.end(), Later);
}

void DeliveryScheduler::Schedule(int dst, const PositionSample& sample, const SampleFate& fate) {
  if (!fate.delivered()) return;
  Push(fate.t_rx, dst, sample, false);
  if (fate.t_rx_duplicate) Push(*fate.t_rx_duplicate, dst, sample, true);
}

std::optional<double> DeliveryScheduler::NextTime() const {
  if (heap_.empty()) return std::nullopt;
  return heap_.front().t_rx;
}

std::optional<ScheduledDelivery> DeliveryScheduler::PopDue(double t) {
  if (heap_.empty() || heap_.front().t_rx > t) return std::nullopt;
  std::pop_heap(heap_.begin(), heap_.end(), Later);
  ScheduledDelivery d = std::move(heap_.back());
  heap_.pop_back();
  return d;
}

std::vector<ScheduledDelivery> DeliveryScheduler::PopAllDue(double t) {
  std::vector<ScheduledDelivery> out;
  while (auto d = PopDue(t)) out.push_back(std::move(*d));
  return out;
}

void DeliveryScheduler::Clear() {
  heap_.clear();
  next_order_ = 0;
}

}  // namespace auvsim::channel
