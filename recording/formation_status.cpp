#include "recording/formation_status.hpp"

#include <algorithm>
#include <cmath>

namespace auvsim {
namespace {
constexpr std::size_t kHistory = 256;  // samples per vehicle kept for matching
}

double MissRate(std::uint64_t ticks, std::uint64_t overruns) {
  const std::uint64_t all = ticks + overruns;
  return all == 0 ? 0.0 : static_cast<double>(overruns) / static_cast<double>(all);
}

FormationTracker::FormationTracker(const Scenario& scenario, double monitor_hz)
    : scenario_(scenario), period_(1.0 / monitor_hz) {}

std::uint64_t FormationTracker::Add(const VehicleTruth& v) {
  Track& tr = tracks_[v.id];
  std::uint64_t missing = 0;
  if (tr.latest && v.t > tr.latest->t) {
    const double steps = std::round((v.t - tr.latest->t) / period_);
    if (steps > 1.0) missing = static_cast<std::uint64_t>(steps) - 1;
    if (missing > 0) {
      TruthGapSummary& g = gaps_[v.id];
      if (g.gaps == 0) g.first_t = v.t;
      ++g.gaps;
      g.missing += missing;
      g.longest_s = std::max(g.longest_s, v.t - tr.latest->t);
    }
  }
  truth_gaps_ += missing;
  if (!tr.latest || v.t >= tr.latest->t) tr.latest = v;
  tr.history.emplace_back(v.t, v.eta.head<3>());
  if (tr.history.size() > kHistory) tr.history.pop_front();
  return missing;
}

void FormationTracker::Add(const LinkStatsSample& s) {
  auto& slot = links_[{s.src, s.dst}];
  if (s.t >= slot.t || slot.sent == 0) slot = s;
}

std::optional<Vec3> FormationTracker::PositionAt(int id, double t) const {
  const auto it = tracks_.find(id);
  if (it == tracks_.end()) return std::nullopt;
  const std::pair<double, Vec3>* best = nullptr;
  for (const auto& h : it->second.history) {
    if (best == nullptr || std::abs(h.first - t) < std::abs(best->first - t)) best = &h;
  }
  if (best == nullptr || std::abs(best->first - t) > period_) return std::nullopt;
  return best->second;
}

FormationStatus FormationTracker::Status() const {
  FormationStatus st;
  st.truth_gaps = truth_gaps_;
  for (const auto& [id, tr] : tracks_) {
    if (!tr.latest) continue;
    const VehicleTruth& v = *tr.latest;
    st.t = std::max(st.t, v.t);
    st.overruns += v.overruns;
    st.ticks += v.ticks;
    if (const double r = MissRate(v.ticks, v.overruns); r > st.slowest_miss_rate) {
      st.slowest_miss_rate = r;
      st.slowest_id = id;
    }
    const VehicleSpec* spec = scenario_.Find(id);
    if (spec == nullptr) continue;
    if (!spec->leader) {
      st.leader_err = (v.eta.head<3>() - v.p_desired).norm();
      continue;
    }
    const auto p_l = PositionAt(*spec->leader, v.t);
    if (!p_l) continue;
    const double e = (v.eta.head<3>() - *p_l - spec->offset_m).norm();
    if (!st.worst_pair || e > *st.worst_pair) {
      st.worst_pair = e;
      st.worst_pair_id = id;
    }
  }
  if (st.ticks + st.overruns > 0) st.miss_rate = MissRate(st.ticks, st.overruns);
  std::uint64_t sent = 0, delivered = 0;
  for (const auto& [key, l] : links_) {
    sent += l.sent;
    delivered += l.delivered;
    st.unintended_gaps += l.unintended_gaps;
  }
  if (sent > 0) st.delivery = static_cast<double>(delivered) / static_cast<double>(sent);
  return st;
}

}  // namespace auvsim
