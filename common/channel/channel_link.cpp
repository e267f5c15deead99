#include "common/channel/channel_link.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <map>
#include <stdexcept>

#include "common/base/rng.hpp"
#include "common/channel/formation_medium.hpp"
#include "common/channel/link_schedule.hpp"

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

namespace {

std::vector<std::pair<int, int>> LeaderLinks(const Scenario& sc) {
  std::vector<std::pair<int, int>> out;
  for (const LinkKey& k : ScenarioLinks(sc)) out.emplace_back(k.src, k.dst);
  return out;
}

std::vector<int> VehicleIds(const Scenario& sc) {
  std::vector<int> ids;
  for (const VehicleSpec& v : sc.vehicles) ids.push_back(v.id);
  return ids;
}

std::map<std::string, std::uint64_t> ByOutcome(const channel::OutcomeCounts& c) {
  std::map<std::string, std::uint64_t> out;
  for (std::size_t k = 0; k < channel::kOutcomeCount; ++k) {
    out[std::string(channel::OutcomeName(static_cast<channel::Outcome>(k)))] = c[k];
  }
  return out;
}

}  // namespace

ScenarioMedium::ScenarioMedium(const channel::LinkProfile& profile, const Scenario& scenario)
    : scenario_(scenario),
      medium_(ResolveFormationMedium(profile, scenario), VehicleIds(scenario),
              LeaderLinks(scenario), scenario.seed) {}

std::string ScenarioMedium::Apply(const LinkProfileChange& change) {
  channel::LinkProfile p = *change.profile;
  try {
    p = ResolveFormationMedium(p, scenario_);
  } catch (const channel::ProfileError& e) {
    return e.what();
  }
  if (p.medium.present && !(p == medium_.profile())) {
    const std::vector<channel::ProfileIssue> issues = medium_.SetProfile(p);
    if (!issues.empty()) return channel::ProfileError(issues).what();
  }
  medium_.SetLinkOverlay(change.key.src, change.key.dst, p);
  return "";
}

LinkCounters ScenarioMedium::Counters(int src, int dst) const {
  const channel::PairCounters& pc = medium_.pair(src, dst);
  LinkCounters c;
  c.sent = medium_.node(src).emissions;
  c.delivered = pc.due;
  for (std::size_t k = 0; k < channel::kOutcomeCount; ++k) {
    const auto o = static_cast<channel::Outcome>(k);
    if (o == channel::Outcome::kDelivered) continue;
    c.dropped_by_reason[std::string(channel::OutcomeName(o))] = pc.outcomes[k];
    c.dropped += pc.outcomes[k];
  }
  c.in_flight = c.sent - std::min(c.sent, c.delivered + c.dropped);
  if (medium_.listens(src, dst)) {
    const channel::DelayHistogram& d = medium_.delay(src, dst);
    c.delay_mean_s = d.mean();
    c.delay_p50_s = d.Quantile(0.5);
    c.delay_p99_s = d.Quantile(0.99);
    c.delay_max_s = d.max();
  }
  return c;
}

MediumRecord ScenarioMedium::Record() const {
  MediumRecord r;
  r.present = true;
  const channel::LinkProfile& p = medium_.profile();
  r.profile = p.name;
  r.mac = channel::MacTypeName(p.mac.type);
  r.mode = channel::MediumModeName(p.medium.mode);
  r.airtime_s = medium_.airtime_s();
  r.cycle_s = medium_.mac().type() == channel::MacType::kTdma ? medium_.mac().cycle_s()
                                                              : medium_.mac().slot_s();
  r.transmitters = channel::TransmittersName(p.mac.transmitters);
  r.silent = static_cast<int>(p.mac.silent.size());
  r.schedule = DescribeCycle(p, scenario_);
  r.payload_bits = p.modem.packet_bits;
  r.encoded = p.encoding.present;
  for (const int id : medium_.node_ids()) {
    const channel::NodeCounters& n = medium_.node(id);
    MediumNodeRecord nr;
    nr.id = id;
    nr.sender = {{"offered", n.offered},     {"replaced", n.replaced},
                 {"mac_busy", n.mac_busy},   {"no_fit", n.no_fit},
                 {"deferred", n.deferred},   {"waited", n.waited},
                 {"emissions", n.emissions}, {"aborted_receptions", n.aborted_receptions}};
    nr.airtime_s = n.airtime_s;
    nr.received = ByOutcome(n.received);
    nr.overheard = n.overheard;
    nr.transmits = medium_.transmits(id);
    r.nodes.push_back(std::move(nr));
    for (const int dst : medium_.node_ids()) {
      if (dst == id || medium_.pair(id, dst).Total() == 0) continue;
      r.pairs.push_back(MediumPairRecord{id, dst, medium_.listens(id, dst),
                                         ByOutcome(medium_.pair(id, dst).outcomes)});
    }
  }
  return r;
}

namespace {

std::uint64_t CountOf(const std::map<std::string, std::uint64_t>& m, const std::string& key) {
  const auto it = m.find(key);
  return it == m.end() ? 0 : it->second;
}

std::uint64_t TotalOf(const std::map<std::string, std::uint64_t>& m) {
  std::uint64_t n = 0;
  for (const auto& [k, v] : m) n += v;
  return n;
}

}  // namespace

std::vector<std::string> MediumCountProblems(const MediumRecord& record, std::uint64_t undecided) {
  std::vector<std::string> out;
  const auto others =
      static_cast<std::uint64_t>(record.nodes.empty() ? 0 : record.nodes.size() - 1);
  std::map<int, std::uint64_t> fated_from;                   // sender -> fates
  std::map<int, std::map<std::string, std::uint64_t>> into;  // receiver -> outcome -> n
  std::map<int, std::uint64_t> overheard, from_leader;       // receiver -> n
  for (const MediumPairRecord& p : record.pairs) {
    fated_from[p.src] += TotalOf(p.outcomes);
    for (const auto& [o, n] : p.outcomes) into[p.dst][o] += n;
    (p.listened ? from_leader : overheard)[p.dst] += CountOf(p.outcomes, "delivered");
  }
  const auto name = [](int id) { return "vehicle " + std::to_string(id); };
  for (const MediumNodeRecord& n : record.nodes) {
    const std::uint64_t emissions = CountOf(n.sender, "emissions");
    const std::uint64_t fated = fated_from[n.id];
    const std::uint64_t most = others * emissions;
    const std::uint64_t least = others * (emissions - std::min(emissions, undecided));
    if (fated > most || fated < least) {
      out.push_back(name(n.id) + ": " + std::to_string(emissions) + " emissions x " +
                    std::to_string(others) + " receivers, but " + std::to_string(fated) +
                    " fates at the receivers (allowed " + std::to_string(least) + ".." +
                    std::to_string(most) + ")");
    }
    std::map<std::string, std::uint64_t> names = n.received;
    for (const auto& [o, c] : into[n.id]) names.emplace(o, 0);
    for (const auto& [o, c] : names) {
      const std::uint64_t by_pairs = CountOf(into[n.id], o);
      if (CountOf(n.received, o) != by_pairs) {
        out.push_back(name(n.id) + ": received " + o + " " +
                      std::to_string(CountOf(n.received, o)) + ", but the pairs into it sum to " +
                      std::to_string(by_pairs));
      }
    }
    if (n.overheard != overheard[n.id]) {
      out.push_back(name(n.id) + ": overheard " + std::to_string(n.overheard) +
                    ", but the pairs it does not listen to delivered " +
                    std::to_string(overheard[n.id]));
    }
    if (CountOf(n.received, "delivered") != from_leader[n.id] + n.overheard) {
      out.push_back(name(n.id) + ": delivered " + std::to_string(CountOf(n.received, "delivered")) +
                    " != from its leader " + std::to_string(from_leader[n.id]) + " + overheard " +
                    std::to_string(n.overheard));
    }
  }
  return out;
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

channel::LinkProfile LoadScenarioProfile(const Scenario& sc) {
  namespace fs = std::filesystem;
  const fs::path base_dir =
      sc.source_file.empty() ? fs::path() : fs::path(sc.source_file).parent_path();
  return LoadProfileRef(sc.communication.link_profile, ProfileSearchDirs(sc.source_file), base_dir);
}

bool OnSharedMedium(const Scenario& sc) {
  try {
    return LoadScenarioProfile(sc).medium.present;
  } catch (const std::exception&) {
    return false;
  }
}

std::optional<channel::LinkProfile> ResolveScenarioChannel(const Scenario& sc) {
  if (sc.communication.mode == CommunicationSpec::Mode::kContinuous ||
      sc.communication.link_profile == "ideal") {
    return std::nullopt;
  }
  return LoadScenarioProfile(sc);
}

}  // namespace auvsim
