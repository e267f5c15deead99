#include "idl/bridge/convert.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "common/channel/link_model.hpp"
#include "common/channel/medium.hpp"

namespace auvsim::dds {
namespace {

template <std::size_t N, class V>
std::array<double, N> ToArray(const V& v) {
  std::array<double, N> a{};
  for (std::size_t i = 0; i < N; ++i) a[i] = v(static_cast<Eigen::Index>(i));
  return a;
}

template <class V, std::size_t N>
V FromArray(const std::array<double, N>& a) {
  V v;
  for (std::size_t i = 0; i < N; ++i) v(static_cast<Eigen::Index>(i)) = a[i];
  return v;
}

}  // namespace

unsigned short WireId(int id) { return static_cast<unsigned short>(std::clamp(id, 0, 65535)); }

msgs::PositionSample ToMsg(const PositionSample& s, const Vec3& p_true) {
  msgs::PositionSample m;
  m.src(WireId(s.src));
  m.seq(s.seq);
  m.t_tx(s.t_tx);
  m.p_N(ToArray<3>(s.p_N));
  m.p_true_N(ToArray<3>(p_true));
  return m;
}

msgs::PositionSample ToMsg(const PositionSample& s) { return ToMsg(s, s.p_N); }

PositionSample FromMsg(const msgs::PositionSample& m) {
  PositionSample s;
  s.src = m.src();
  s.seq = m.seq();
  s.t_tx = m.t_tx();
  s.p_N = FromArray<Vec3>(m.p_N());
  return s;
}

Vec3 TruePosition(const msgs::PositionSample& m) { return FromArray<Vec3>(m.p_true_N()); }

msgs::PositionDelivery ToMsg(const PositionDelivery& d) {
  msgs::PositionDelivery m;
  m.dst(WireId(d.dst));
  m.src(WireId(d.sample.src));
  m.seq(d.sample.seq);
  m.t_tx(d.sample.t_tx);
  m.t_rx(d.t_rx);
  m.p_N(ToArray<3>(d.sample.p_N));
  return m;
}

PositionDelivery FromMsg(const msgs::PositionDelivery& m) {
  PositionDelivery d;
  d.dst = m.dst();
  d.sample.src = m.src();
  d.sample.seq = m.seq();
  d.sample.t_tx = m.t_tx();
  d.sample.p_N = FromArray<Vec3>(m.p_N());
  d.t_rx = m.t_rx();
  return d;
}

msgs::VehicleTruth ToMsg(const VehicleTruth& v) {
  msgs::VehicleTruth m;
  m.id(WireId(v.id));
  m.t(v.t);
  m.eta(ToArray<6>(v.eta));
  m.nu(ToArray<6>(v.nu));
  m.tau(ToArray<3>(v.tau));
  m.p_desired(ToArray<3>(v.p_desired));
  m.p_estimate(ToArray<3>(v.p_estimate));
  m.tau_delivered(ToArray<3>(v.tau_delivered));
  m.ticks(v.ticks);
  m.overruns(v.overruns);
  m.worst_tick_s(v.worst_tick_s);
  m.accepted(v.accepted);
  m.stale(v.stale);
  m.rejected(v.rejected);
  m.info_age_s(v.info_age_s);
  m.leader_id(WireId(v.leader_id));
  return m;
}

VehicleTruth FromMsg(const msgs::VehicleTruth& m) {
  VehicleTruth v;
  v.id = m.id();
  v.t = m.t();
  v.eta = FromArray<Vec6>(m.eta());
  v.nu = FromArray<Vec6>(m.nu());
  v.tau = FromArray<Vec3>(m.tau());
  v.p_desired = FromArray<Vec3>(m.p_desired());
  v.p_estimate = FromArray<Vec3>(m.p_estimate());
  v.tau_delivered = FromArray<Vec3>(m.tau_delivered());
  v.ticks = m.ticks();
  v.overruns = m.overruns();
  v.worst_tick_s = m.worst_tick_s();
  v.accepted = m.accepted();
  v.stale = m.stale();
  v.rejected = m.rejected();
  v.info_age_s = m.info_age_s();
  v.leader_id = m.leader_id();
  return v;
}

msgs::LinkCommand ToMsg(const LinkCommand& c) {
  msgs::LinkCommand m;
  m.cmd_seq(c.cmd_seq);
  m.selector(c.selector);
  m.profile_yaml(c.profile_yaml);
  m.start_t(c.start_t);
  m.duration_s(c.duration_s);
  m.issuer(c.issuer);
  return m;
}

LinkCommand FromMsg(const msgs::LinkCommand& m) {
  LinkCommand c;
  c.cmd_seq = m.cmd_seq();
  c.selector = m.selector();
  c.profile_yaml = m.profile_yaml();
  c.start_t = m.start_t();
  c.duration_s = m.duration_s();
  c.issuer = m.issuer();
  return c;
}

msgs::LinkStats ToMsg(const LinkStatsSample& s) {
  msgs::LinkStats m;
  m.src(WireId(s.src));
  m.dst(WireId(s.dst));
  m.sent(s.sent);
  m.delivered(s.delivered);
  m.dropped(s.dropped);
  m.in_flight(s.in_flight);
  m.unintended_gaps(s.unintended_gaps);
  std::vector<msgs::DropCount> reasons;
  reasons.reserve(s.dropped_by_reason.size());
  for (const auto& [reason, count] : s.dropped_by_reason) {
    if (reasons.size() >= 16) break;  // the IDL bound
    msgs::DropCount d;
    d.reason(reason);
    d.count(count);
    reasons.push_back(std::move(d));
  }
  m.dropped_by_reason(std::move(reasons));
  m.delay_mean(s.delay_mean);
  m.delay_p50(s.delay_p50);
  m.delay_p99(s.delay_p99);
  m.delay_max(s.delay_max);
  m.profile(s.profile);
  m.t(s.t);
  return m;
}

LinkStatsSample FromMsg(const msgs::LinkStats& m) {
  LinkStatsSample s;
  s.src = m.src();
  s.dst = m.dst();
  s.sent = m.sent();
  s.delivered = m.delivered();
  s.dropped = m.dropped();
  s.in_flight = m.in_flight();
  s.unintended_gaps = m.unintended_gaps();
  for (const auto& d : m.dropped_by_reason()) s.dropped_by_reason[d.reason()] += d.count();
  s.delay_mean = m.delay_mean();
  s.delay_p50 = m.delay_p50();
  s.delay_p99 = m.delay_p99();
  s.delay_max = m.delay_max();
  s.profile = m.profile();
  s.t = m.t();
  return s;
}

namespace {

/// Event-log reason codes: 1 + a DropReason's index (the pipe), then the shared medium's
/// reasons (channel::Outcome names but "delivered", and "overheard") in this order.
constexpr std::array<std::string_view, 7> kMediumReasons = {
    "noise", "collision", "half_duplex", "out_of_range", "not_detected", "link_loss", "overheard"};

std::uint8_t ReasonCode(const std::string& reason) {
  if (reason.empty()) return 0;
  for (std::size_t i = 0; i < channel::kAllDropReasons.size(); ++i) {
    if (channel::DropReasonName(channel::kAllDropReasons[i]) == reason) {
      return static_cast<std::uint8_t>(i + 1);
    }
  }
  for (std::size_t i = 0; i < kMediumReasons.size(); ++i) {
    if (kMediumReasons[i] == reason) {
      return static_cast<std::uint8_t>(channel::kAllDropReasons.size() + i + 1);
    }
  }
  return 255;
}

std::string ReasonName(std::size_t code) {
  const std::size_t pipe = channel::kAllDropReasons.size();
  if (code >= 1 && code <= pipe) {
    return std::string(channel::DropReasonName(channel::kAllDropReasons[code - 1]));
  }
  if (code > pipe && code <= pipe + kMediumReasons.size()) {
    return std::string(kMediumReasons[code - pipe - 1]);
  }
  return {};
}

}  // namespace

msgs::LinkEvent ToMsg(const LinkEvent& e) {
  msgs::LinkEvent m;
  m.src(WireId(e.src));
  m.dst(WireId(e.dst));
  m.seq(e.seq);
  m.t_tx(e.t_tx);
  m.t_in(e.t_in);
  m.fate(static_cast<std::uint8_t>(e.fate));
  m.reason(ReasonCode(e.reason));
  m.t_rx(e.t_rx);
  m.t_out(e.t_out);
  return m;
}

LinkEvent FromMsg(const msgs::LinkEvent& m) {
  LinkEvent e;
  e.src = m.src();
  e.dst = m.dst();
  e.seq = m.seq();
  e.t_tx = m.t_tx();
  e.t_in = m.t_in();
  e.fate = m.fate() <= 2 ? static_cast<LinkEvent::Fate>(m.fate()) : LinkEvent::Fate::kDropped;
  const std::size_t code = m.reason();
  e.reason = ReasonName(code);
  if (e.reason.empty() && (code != 0 || e.fate == LinkEvent::Fate::kDropped)) e.reason = "other";
  e.t_rx = m.t_rx();
  e.t_out = m.t_out();
  return e;
}

msgs::RunControl ToMsg(const RunControl& r) {
  msgs::RunControl m;
  m.cmd_seq(r.cmd_seq);
  m.stop(r.stop);
  m.reason(r.reason);
  return m;
}

namespace {

/// The sender counters of a medium node, in the IDL's order.
constexpr std::array<const char*, 8> kSenderNames = {"offered",   "replaced",          "mac_busy",
                                                     "no_fit",    "deferred",          "waited",
                                                     "emissions", "aborted_receptions"};

std::vector<std::uint64_t> ByOutcome(const std::map<std::string, std::uint64_t>& counts) {
  std::vector<std::uint64_t> out(channel::kOutcomeCount, 0);
  for (std::size_t k = 0; k < out.size(); ++k) {
    const auto it =
        counts.find(std::string(channel::OutcomeName(static_cast<channel::Outcome>(k))));
    if (it != counts.end()) out[k] = it->second;
  }
  return out;
}

std::map<std::string, std::uint64_t> Named(const std::vector<std::string>& names,
                                           const std::vector<std::uint64_t>& counts) {
  std::map<std::string, std::uint64_t> out;
  for (std::size_t k = 0; k < names.size() && k < counts.size(); ++k) out[names[k]] += counts[k];
  return out;
}

std::uint64_t Get(const std::map<std::string, std::uint64_t>& m, const char* key) {
  const auto it = m.find(key);
  return it == m.end() ? 0 : it->second;
}

}  // namespace

msgs::MediumStats ToMsg(const MediumStatsSample& s) {
  const MediumRecord& r = s.medium;
  msgs::MediumStats m;
  m.profile(r.profile);
  m.mac(r.mac);
  m.mode(r.mode);
  m.airtime_s(r.airtime_s);
  m.cycle_s(r.cycle_s);
  std::vector<std::string> names;
  for (std::size_t k = 0; k < channel::kOutcomeCount; ++k) {
    names.emplace_back(channel::OutcomeName(static_cast<channel::Outcome>(k)));
  }
  m.outcome_names(names);
  std::vector<msgs::MediumNodeCounts> nodes;
  for (const MediumNodeRecord& n : r.nodes) {
    msgs::MediumNodeCounts c;
    c.id(WireId(n.id));
    c.offered(Get(n.sender, "offered"));
    c.replaced(Get(n.sender, "replaced"));
    c.mac_busy(Get(n.sender, "mac_busy"));
    c.no_fit(Get(n.sender, "no_fit"));
    c.deferred(Get(n.sender, "deferred"));
    c.waited(Get(n.sender, "waited"));
    c.emissions(Get(n.sender, "emissions"));
    c.aborted_receptions(Get(n.sender, "aborted_receptions"));
    c.airtime_s(n.airtime_s);
    c.received(ByOutcome(n.received));
    c.overheard(n.overheard);
    nodes.push_back(std::move(c));
  }
  m.nodes(std::move(nodes));
  std::vector<msgs::MediumPairCounts> pairs;
  pairs.reserve(r.pairs.size());
  for (const MediumPairRecord& p : r.pairs) {
    msgs::MediumPairCounts c;
    c.src(WireId(p.src));
    c.dst(WireId(p.dst));
    c.listened(p.listened);
    c.outcomes(ByOutcome(p.outcomes));
    pairs.push_back(std::move(c));
  }
  m.pairs(std::move(pairs));
  m.t(s.t);
  return m;
}

MediumStatsSample FromMsg(const msgs::MediumStats& m) {
  MediumStatsSample s;
  MediumRecord& r = s.medium;
  r.present = true;
  r.profile = m.profile();
  r.mac = m.mac();
  r.mode = m.mode();
  r.airtime_s = m.airtime_s();
  r.cycle_s = m.cycle_s();
  for (const msgs::MediumNodeCounts& c : m.nodes()) {
    MediumNodeRecord n;
    n.id = c.id();
    const std::array<std::uint64_t, kSenderNames.size()> sender = {
        c.offered(),  c.replaced(), c.mac_busy(),  c.no_fit(),
        c.deferred(), c.waited(),   c.emissions(), c.aborted_receptions()};
    for (std::size_t k = 0; k < sender.size(); ++k) n.sender[kSenderNames[k]] = sender[k];
    n.airtime_s = c.airtime_s();
    n.received = Named(m.outcome_names(), c.received());
    n.overheard = c.overheard();
    r.nodes.push_back(std::move(n));
  }
  for (const msgs::MediumPairCounts& c : m.pairs()) {
    r.pairs.push_back(
        MediumPairRecord{c.src(), c.dst(), c.listened(), Named(m.outcome_names(), c.outcomes())});
  }
  s.t = m.t();
  return s;
}

RunControl FromMsg(const msgs::RunControl& m) {
  RunControl r;
  r.cmd_seq = m.cmd_seq();
  r.stop = m.stop();
  r.reason = m.reason();
  return r;
}

}  // namespace auvsim::dds
