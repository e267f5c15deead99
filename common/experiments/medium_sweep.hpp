// The shared-medium sweep (`auvsim sweep SCENARIO --medium P1,P2 [--vehicles N,...]
// [--slot-s S,...]`), its pure part: the cases (medium profile x number of vehicles sharing the
// channel x TDMA / slotted-ALOHA slot length x follower policy x seed), one in-process run per
// case, and what each run says about the paper's "slow information exchange" claim: the
// per-follower update interval, the collision rate and the formation error. No threads, no
// clocks (tools/medium_sweep_command.cpp runs the cases).
#pragma once

#include <string>
#include <vector>

#include "common/channel/link_profile.hpp"
#include "common/model/scenario.hpp"

namespace auvsim::medium_sweep {

struct Spec {
  std::vector<std::string> profiles;  // medium profiles (names in deploy/profiles or paths)
  std::vector<int> vehicles;          // vehicles sharing the channel; empty: the scenario's
  std::vector<double> slot_s;         // slot lengths; empty: each profile's own
  std::vector<LeaderInputPolicy> policies = {LeaderInputPolicy::kHold, LeaderInputPolicy::kPredict};
  int seeds = 1;
  double duration_s = 0.0;  // 0: the scenario's
};

struct Case {
  std::string profile_name;
  channel::LinkProfile profile;  // slot length applied
  int vehicles = 0;
  double slot_s = 0.0;  // 0: the profile's own
  LeaderInputPolicy policy = LeaderInputPolicy::kHold;
  int seed_offset = 0;
};

struct Result {
  Case c;
  std::string mac;
  double airtime_s = 0.0;
  double cycle_s = 0.0;
  double update_interval_mean_s = 0.0;  // duration / deliveries, averaged over the followers
  double update_interval_max_s = 0.0;   // the worst follower's
  double collision_rate = 0.0;  // collisions / frames on the listened (leader -> follower) pairs
  double loss_rate = 0.0;       // 1 - delivered / frames on the listened pairs
  double worst_pair_rms_m = 0.0;
  double worst_pair_max_m = 0.0;
  double shape_rms_m = 0.0;
  bool diverged = false;
  bool converged = false;  // FormationHolds (metrics.hpp)
};

/// The scenario with `n` vehicles: the first n of its chain, or the chain extended by followers
/// that repeat its horizontal offsets (each following the previous vehicle). Sampled mode at
/// the scenario's rate (10 Hz if it was continuous).
Scenario WithVehicles(const Scenario& base, int n);

/// The profile with every TDMA slot (default slots) or the slotted-ALOHA slot `slot_s` long;
/// throws channel::ProfileError if that is shorter than the airtime or the MAC has no slots.
channel::LinkProfile WithSlot(const channel::LinkProfile& profile, double slot_s);

/// Every case of the spec, profiles resolved by `load` (name or path -> profile).
std::vector<Case> BuildCases(const Spec& spec, const Scenario& base,
                             const std::vector<channel::LinkProfile>& profiles);

/// One run; errors (a profile that does not fit, divergence) are results, not exceptions,
/// except channel::ProfileError for a profile that cannot run at all.
Result RunCase(const Scenario& base, const Case& c, double duration_s);

/// sweep_medium.csv: one row per run.
std::string Csv(const std::vector<Result>& results);

/// A Markdown table, one row per (profile, vehicles, slot) with hold and predict side by side
/// (means over seeds).
std::string MarkdownTable(const std::vector<Result>& results);

}  // namespace auvsim::medium_sweep
