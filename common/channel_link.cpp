#include "common/channel_link.hpp"

#include <cstdlib>
#include <filesystem>
#include <limits>
#include <stdexcept>

#include "common/channel/rng.hpp"

namespace auvsim {

ChannelLink::ChannelLink(const channel::LinkProfile& profile, std::uint64_t scenario_seed, int src,
                         int dst)
    : dst_(dst), model_(profile, channel::LinkSeed(scenario_seed, src, dst)) {}

SendOutcome ChannelLink::Send(const PositionSample& s, double t_now, double range_m) {
  const channel::SampleFate fate = model_.Submit(s, t_now, range_m);
  SendOutcome out;
  if (!fate.delivered()) {
    out.drop_reason = channel::DropReasonName(*fate.drop);
    return out;
  }
  scheduler_.Push(fate.t_rx, dst_, s, false);
  if (fate.t_rx_duplicate) scheduler_.Push(*fate.t_rx_duplicate, dst_, s, true);
  out.t_rx = fate.t_rx;
  out.t_rx_duplicate = fate.t_rx_duplicate;
  return out;
}

void ChannelLink::Deliver(double t, const DeliverFn& deliver) {
  model_.Due(t);
  while (auto d = scheduler_.PopDue(t)) deliver(d->sample, d->t_rx, d->duplicate);
}

double ChannelLink::NextDeliveryTime() const {
  return scheduler_.NextTime().value_or(std::numeric_limits<double>::infinity());
}

LinkCounters ToLinkCounters(const channel::LinkCounters& c) {
  LinkCounters out;
  out.sent = c.sent;
  out.delivered = c.delivered;
  out.dropped = c.dropped;
  out.in_flight = c.in_flight;
  out.duplicated = c.duplicated;
  for (channel::DropReason r : channel::kAllDropReasons) {
    out.dropped_by_reason[std::string(channel::DropReasonName(r))] = c.Dropped(r);
  }
  return out;
}

LinkCounters ChannelLink::counters() const {
  LinkCounters c = ToLinkCounters(model_.counters());
  const channel::DelayHistogram& d = model_.delay();
  c.delay_mean_s = d.mean();
  c.delay_p50_s = d.Quantile(0.5);
  c.delay_p99_s = d.Quantile(0.99);
  c.delay_max_s = d.max();
  return c;
}

channel::LinkProfile LoadScenarioProfile(const Scenario& sc, const std::string& extra_dir) {
  namespace fs = std::filesystem;
  const std::string& name = sc.communication.link_profile;
  if (name == "ideal") return channel::IdealProfile();
  std::vector<fs::path> dirs;
  if (const char* env = std::getenv("AUVSIM_PROFILES_DIR")) dirs.emplace_back(env);
  if (!sc.source_file.empty())
    dirs.push_back(fs::path(sc.source_file).parent_path() / ".." / "profiles");
  if (!extra_dir.empty()) dirs.emplace_back(extra_dir);
  const fs::path as_path(name);
  std::error_code ec;
  if (as_path.has_extension() || as_path.has_parent_path()) {
    fs::path p = as_path;
    if (p.is_relative() && !fs::exists(p, ec) && !sc.source_file.empty()) {
      p = fs::path(sc.source_file).parent_path() / as_path;
    }
    return channel::LoadLinkProfile(p);
  }
  for (const fs::path& d : dirs) {
    const fs::path p = channel::ResolveProfile(name, d);
    if (fs::exists(p, ec)) return channel::LoadLinkProfile(p);
  }
  throw std::runtime_error(sc.source_file + ": communication.link_profile: no profile named '" +
                           name + "' (looked in $AUVSIM_PROFILES_DIR and deploy/profiles/)");
}

}  // namespace auvsim
