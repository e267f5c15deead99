// The seam between a leader and its follower: a directed link (src -> dst) that carries
// position samples. The in-process engine and the link emulator both drive links through this
// interface; the ideal link delivers every sample at once, channel models (delay, loss,
// capacity) plug in behind the same calls.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include "common/base/messages.hpp"
#include "common/base/run_record.hpp"
#include "common/base/types.hpp"
#include "common/channel/link_profile.hpp"

namespace auvsim {

/// What a link decided for one sample at Send (the per-sample event log is built from it).
struct SendOutcome {
  std::string_view drop_reason;          // empty: scheduled for delivery; else why it was lost
  double t_rx = 0.0;                     // scheduled delivery time (sim s), if not dropped
  std::optional<double> t_rx_duplicate;  // a second copy is scheduled then
  [[nodiscard]] bool delivered() const { return drop_reason.empty(); }
};

/// Receives one due delivery: the sample, its delivery time, and whether it is an extra copy
/// made by the channel (a duplicate) rather than the sample itself.
using DeliverFn = std::function<void(const PositionSample&, double t_rx, bool duplicate)>;

class Link {
 public:
  virtual ~Link() = default;
  /// The source hands over a sample at sim time t_now; range_m is the true src-dst distance.
  virtual SendOutcome Send(const PositionSample& s, double t_now, double range_m) = 0;
  /// Calls `deliver(sample, t_rx, duplicate)` for every sample due at or before t, in
  /// delivery order.
  virtual void Deliver(double t, const DeliverFn& deliver) = 0;
  /// Sim time of the next pending delivery, +inf if none.
  [[nodiscard]] virtual double NextDeliveryTime() const = 0;
  [[nodiscard]] virtual LinkCounters counters() const = 0;
  /// Switches the channel (a schedule entry or a link command); counters carry on. The ideal
  /// link has no profile to switch and stays ideal.
  virtual void SetProfile(const channel::LinkProfile& /*profile*/) {}
  /// The name of the profile the link runs.
  [[nodiscard]] virtual std::string ProfileName() const { return "ideal"; }
};

/// Delivers every sample immediately (t_rx = t_now of the send), never drops.
class IdealLink final : public Link {
 public:
  SendOutcome Send(const PositionSample& s, double t_now, double range_m) override;
  void Deliver(double t, const DeliverFn& deliver) override;
  [[nodiscard]] double NextDeliveryTime() const override;
  [[nodiscard]] LinkCounters counters() const override { return counters_; }

 private:
  std::deque<std::pair<PositionSample, double>> pending_;  // (sample, t_rx), FIFO
  LinkCounters counters_;
};

}  // namespace auvsim
