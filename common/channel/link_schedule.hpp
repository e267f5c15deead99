// Run-time switching of link profiles, shared by the in-process engine and the link emulator:
// which directed links a selector names, how a profile reference is resolved, and the
// scheduler that says, given the sim time, which links switch to which profile. A scenario's
// `link_schedule:` and the link_command topic feed the same LinkScheduler. Pure: no clock, no
// DDS, no threads (callers lock).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/channel/link_profile.hpp"
#include "common/model/scenario.hpp"

namespace auvsim {

/// A directed link: `src` (the leader, whose position is carried) -> `dst` (its follower).
struct LinkKey {
  int src = 0;
  int dst = 0;
  bool operator==(const LinkKey&) const = default;
};

/// Every directed link of a scenario, leader -> follower, in vehicle order.
std::vector<LinkKey> ScenarioLinks(const Scenario& scenario);

/// "src-dst", e.g. "1-2".
std::string LinkName(const LinkKey& link);

/// The links a selector names, as indices into `links` (increasing), or why it names none:
///   "all" or "*"   every link;
///   "S-D"          the directed link S -> D (it must exist);
///   "vehicle:N"    every link into or out of vehicle N (it must have one).
struct LinkSelection {
  std::vector<std::size_t> links;
  std::string error;  // empty: valid
  [[nodiscard]] bool ok() const { return error.empty(); }
};
LinkSelection SelectLinks(std::string_view selector, const std::vector<LinkKey>& links);

/// Where bare profile names are looked up, in this order: $AUVSIM_PROFILES_DIR, `extra`,
/// <scenario dir>/../profiles (deploy/scenarios -> deploy/profiles) and the build's shared data
/// next to the running executable (<exe dir>/../share/auvsim/profiles).
std::vector<std::filesystem::path> ProfileSearchDirs(
    const std::string& scenario_file, const std::vector<std::filesystem::path>& extra = {});

/// Loads a profile named by reference: "ideal" (built in), a bare name (<dir>/<name>.yaml in
/// the first of `dirs` that has it) or a path (as given, else relative to `base_dir`).
/// Throws channel::ProfileError (a bad file, or none found).
channel::LinkProfile LoadProfileRef(const std::string& ref,
                                    const std::vector<std::filesystem::path>& dirs,
                                    const std::filesystem::path& base_dir = {});

/// A profile as given on a link_command or on the command line: inline YAML (a mapping; the
/// text has a ':' or a newline) or a reference (LoadProfileRef). `display_name` names inline
/// text in messages; an inline profile without `name:` is called `default_name`.
/// Throws channel::ProfileError.
/// `base` with its shared medium's noise offset set to `offset_db_text` dB (`auvsim link set
/// --noise-offset-db`), named "<base>_noise<X>dB". Throws channel::ProfileError, naming
/// `option`, if the text is not a finite number within +-channel::kMaxNoiseOffsetDb, or if
/// `base` has no shared medium in physics mode (protocol mode has no noise).
channel::LinkProfile WithNoiseOffset(const channel::LinkProfile& base,
                                     const std::string& offset_db_text, const std::string& option);

channel::LinkProfile ParseProfileArgument(const std::string& text,
                                          const std::vector<std::filesystem::path>& dirs,
                                          const std::string& display_name,
                                          const std::string& default_name = "inline");

/// A change of the active profile of one link.
struct LinkProfileChange {
  double t = 0.0;        // sim time at which it takes effect
  std::size_t link = 0;  // index into the scheduler's links
  LinkKey key;
  std::string from;  // profile names
  std::string to;
  std::string origin;  // what caused it ("link_schedule[0]", "link_command #3", ...)
  std::shared_ptr<const channel::LinkProfile> profile;  // the profile active from t on

  /// "1-2 -> blackout_30s" (the text of the RunEvent / log line).
  [[nodiscard]] std::string Describe() const;
};

/// The active profile of every link over time. Each override switches some links to a profile
/// during [start, end); where several are active on a link, the one that started last wins
/// (ties: the one added last); where none is, the base profile runs.
class LinkScheduler {
 public:
  static constexpr double kForever = std::numeric_limits<double>::infinity();

  LinkScheduler(std::vector<LinkKey> links, channel::LinkProfile base);

  /// Switches `links` to `profile` from `start` for `duration` (empty: until cleared).
  void Add(double start, std::optional<double> duration, const std::vector<std::size_t>& links,
           const channel::LinkProfile& profile, const std::string& origin);
  /// From `t` on, `links` run the base profile: every override on them that started at or
  /// before t ends at t (later ones stay scheduled).
  void Clear(double t, const std::vector<std::size_t>& links, const std::string& origin);
  /// Adds every entry of a scenario's link_schedule (selectors and profiles as validated by
  /// the config loader; throws std::invalid_argument or channel::ProfileError otherwise).
  void AddScenarioSchedule(const Scenario& scenario);

  /// Advances to sim time t: every change of a link's active profile since the previous call
  /// (at the times they took effect, in time order; a change whose time has already passed
  /// when it was added takes effect at t).
  std::vector<LinkProfileChange> Advance(double t);

  /// The earliest time after the last Advance at which an active profile may change (+inf if
  /// none is scheduled).
  [[nodiscard]] double NextChange() const;

  [[nodiscard]] const channel::LinkProfile& Active(std::size_t link) const;
  [[nodiscard]] const channel::LinkProfile& base() const { return *base_; }
  [[nodiscard]] const std::vector<LinkKey>& links() const { return links_; }
  [[nodiscard]] bool empty() const { return entries_.empty(); }

 private:
  struct Entry {
    std::size_t link;
    double start;
    double end;
    std::uint64_t order;
    std::shared_ptr<const channel::LinkProfile> profile;
    std::string origin;
    std::string end_origin;  // what ended it early (a clear), else empty
  };
  /// The entry active on `link` at time t (index into entries_), or -1 for the base profile.
  [[nodiscard]] long ActiveEntry(std::size_t link, double t) const;
  void Evaluate(double t, std::vector<LinkProfileChange>& out);

  std::vector<LinkKey> links_;
  std::shared_ptr<const channel::LinkProfile> base_;
  std::vector<Entry> entries_;
  std::vector<long> active_;  // per link: index into entries_, -1: base
  std::uint64_t next_order_ = 0;
  double last_t_ = -std::numeric_limits<double>::infinity();
};

}  // namespace auvsim
