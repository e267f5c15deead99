// A Link (link.hpp) whose fates come from a channel model (channel/link_model.hpp): the same
// pure model, seeded per directed link, that the link emulator runs, so an in-process run and
// a distributed one with the same seed and inputs give the same fates.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/base/run_record.hpp"
#include "common/channel/delivery_scheduler.hpp"
#include "common/channel/link.hpp"
#include "common/channel/link_model.hpp"
#include "common/channel/link_schedule.hpp"
#include "common/channel/medium.hpp"
#include "common/model/scenario.hpp"

namespace auvsim {

class ChannelLink final : public Link {
 public:
  ChannelLink(const channel::LinkProfile& profile, std::uint64_t scenario_seed, int src, int dst);

  SendOutcome Send(const PositionSample& s, double t_now, double range_m) override;
  void Deliver(double t, const DeliverFn& deliver) override;
  [[nodiscard]] double NextDeliveryTime() const override;
  [[nodiscard]] LinkCounters counters() const override;

  void SetProfile(const channel::LinkProfile& profile) override { model_.SetProfile(profile); }
  [[nodiscard]] std::string ProfileName() const override { return model_.profile().name; }
  [[nodiscard]] const channel::LinkModel& model() const { return model_; }

 private:
  int dst_;
  channel::LinkModel model_;
  channel::DeliveryScheduler scheduler_;
};

/// The shared acoustic medium of a scenario (channel/medium.hpp): every vehicle is a node, in
/// scenario order, and listens to its leader. Used by the in-process engine; the link emulator
/// can drive it the same way (Offer on each input sample, Advance with the true positions).
class ScenarioMedium {
 public:
  /// Throws channel::ProfileError when the profile does not fit the scenario's vehicles. The
  /// profile runs resolved for the scenario (formation_medium.hpp: transmit set, formation
  /// TDMA, encoding bounds), here and on every live change.
  ScenarioMedium(const channel::LinkProfile& profile, const Scenario& scenario);

  void Offer(const PositionSample& s, double t) { medium_.Offer(s.src, s, t); }
  std::vector<channel::MediumDelivery> Advance(double t, const std::vector<Vec3>& positions) {
    return medium_.Advance(t, positions);
  }

  /// Applies a live profile change of one directed link: a profile with a medium block switches
  /// the medium (and MAC) for everyone; any profile's loss / blackouts / range table apply on
  /// top on that link. Returns why it was refused (the medium then stays as it was), or empty.
  std::string Apply(const LinkProfileChange& change);

  /// The pipe-style counters of the directed link src -> dst: sent = src's emissions,
  /// delivered = handed over, dropped by outcome, delay of the deliveries.
  [[nodiscard]] LinkCounters Counters(int src, int dst) const;
  /// Every counter of the medium, for summary.json.
  [[nodiscard]] MediumRecord Record() const;
  [[nodiscard]] const channel::Medium& medium() const { return medium_; }
  /// The per-(emission, receiver) fates (channel::Medium::EnableRecords), for event logs.
  void EnableRecords() { medium_.EnableRecords(); }
  std::vector<channel::ArrivalRecord> TakeRecords() { return medium_.TakeRecords(); }

 private:
  Scenario scenario_;
  channel::Medium medium_;
};

/// What does not add up in a medium record (empty: everything does), with `undecided` the
/// emissions per sender whose fates may still be open (0 once the medium has run past every
/// frame; a snapshot of a running medium: its sender's frames still on the air or arriving):
///  * per sender i: sum over receivers of the pairs' outcomes <= (N - 1) x emissions, and
///    >= (N - 1) x (emissions - undecided): every emission gets one fate at each other node;
///  * per receiver j and outcome: node j's count = sum over the pairs into j;
///  * per receiver j: overheard = the frames decoded on pairs it does not listen to, and
///    delivered = from-leader deliveries + overheard.
std::vector<std::string> MediumCountProblems(const MediumRecord& record, std::uint64_t undecided);

/// Converts the channel model's counters to the run record's (reason names as strings).
LinkCounters ToLinkCounters(const channel::LinkCounters& c);

/// Resolves a scenario's link_profile (a bare name such as "harsh", or a path) and loads it, by
/// the one lookup rule of every profile reference (LoadProfileRef over ProfileSearchDirs,
/// common/channel/link_schedule.hpp). Throws channel::ProfileError (a bad file, or none found).
channel::LinkProfile LoadScenarioProfile(const Scenario& sc);

/// Whether the scenario's link profile is a shared medium (has a `medium:` block). A profile
/// that does not load counts as not: the link emulator reports it and the run stops.
bool OnSharedMedium(const Scenario& sc);

/// The scenario's channel resolved for the in-process engine (EngineOptions::profile, which
/// reads no files): LoadScenarioProfile, or nothing for "ideal" and the continuous mode (no
/// channel). Throws channel::ProfileError.
std::optional<channel::LinkProfile> ResolveScenarioChannel(const Scenario& sc);

}  // namespace auvsim
