#include "common/channel/link.hpp"

#include <limits>

namespace auvsim {

SendOutcome IdealLink::Send(const PositionSample& s, double t_now, double /*range_m*/) {
  pending_.emplace_back(s, t_now);
  ++counters_.sent;
  ++counters_.in_flight;
  SendOutcome out;
  out.t_rx = t_now;
  return out;
}

void IdealLink::Deliver(double t, const DeliverFn& deliver) {
  while (!pending_.empty() && pending_.front().second <= t) {
    const auto [sample, t_rx] = pending_.front();
    pending_.pop_front();
    ++counters_.delivered;
    --counters_.in_flight;
    deliver(sample, t_rx, false);
  }
}

double IdealLink::NextDeliveryTime() const {
  return pending_.empty() ? std::numeric_limits<double>::infinity() : pending_.front().second;
}

}  // namespace auvsim
