// A Link (link.hpp) whose fates come from a channel model (channel/link_model.hpp): the same
// pure model, seeded per directed link, that the link emulator runs, so an in-process run and
// a distributed one with the same seed and inputs give the same fates.
#pragma once

#include <memory>
#include <string>

#include "common/channel/delivery_scheduler.hpp"
#include "common/channel/link_model.hpp"
#include "common/link.hpp"
#include "common/scenario.hpp"

namespace auvsim {

class ChannelLink final : public Link {
 public:
  ChannelLink(const channel::LinkProfile& profile, std::uint64_t scenario_seed, int src, int dst);

  SendOutcome Send(const PositionSample& s, double t_now, double range_m) override;
  void Deliver(double t, const DeliverFn& deliver) override;
  [[nodiscard]] double NextDeliveryTime() const override;
  [[nodiscard]] LinkCounters counters() const override;

  /// Switches the channel (a schedule entry or a link command); counters carry on.
  void SetProfile(const channel::LinkProfile& profile) { model_.SetProfile(profile); }
  [[nodiscard]] const channel::LinkModel& model() const { return model_; }

 private:
  int dst_;
  channel::LinkModel model_;
  channel::DeliveryScheduler scheduler_;
};

/// Converts the channel model's counters to the run record's (reason names as strings).
LinkCounters ToLinkCounters(const channel::LinkCounters& c);

/// Resolves a scenario's link_profile (a bare name such as "harsh", or a path) and loads it.
/// Bare names are looked up in $AUVSIM_PROFILES_DIR, then <scenario dir>/../profiles, then
/// `extra_dir`. Throws channel::ProfileError (bad file) or std::runtime_error (not found).
channel::LinkProfile LoadScenarioProfile(const Scenario& sc, const std::string& extra_dir = "");

}  // namespace auvsim
