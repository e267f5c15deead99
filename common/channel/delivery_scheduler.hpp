// Deliveries waiting for their time: a min-heap on (t_rx, insertion sequence), so that equal
// times come out in the order they were scheduled (deterministic, and FIFO per link when the
// link model gives equal times). Used by the link emulator and the in-process engine.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "common/base/messages.hpp"
#include "common/base/types.hpp"
#include "common/channel/link_model.hpp"

namespace auvsim::channel {

struct ScheduledDelivery {
  double t_rx = 0.0;        // sim time at which to hand it over
  std::uint64_t order = 0;  // insertion sequence (tie-break)
  int dst = 0;              // receiving vehicle
  PositionSample sample;    // as sent (sample.src is the sender)
  bool duplicate = false;   // an extra copy made by the channel
};

class DeliveryScheduler {
 public:
  void Push(double t_rx, int dst, const PositionSample& sample, bool duplicate = false);
  /// Pushes the delivery (and the duplicate) of a fate; nothing for a dropped sample.
  void Schedule(int dst, const PositionSample& sample, const SampleFate& fate);

  [[nodiscard]] bool empty() const { return heap_.empty(); }
  [[nodiscard]] std::size_t size() const { return heap_.size(); }
  [[nodiscard]] std::optional<double> NextTime() const;
  /// The earliest delivery if it is due (t_rx <= t), removed from the scheduler.
  std::optional<ScheduledDelivery> PopDue(double t);
  /// Every due delivery, in (t_rx, order) order.
  std::vector<ScheduledDelivery> PopAllDue(double t);
  void Clear();

 private:
  std::vector<ScheduledDelivery> heap_;
  std::uint64_t next_order_ = 0;
};

}  // namespace auvsim::channel
