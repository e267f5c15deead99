#include "common/experiments/medium_sweep.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <tuple>

#include "common/engine/engine.hpp"
#include "common/experiments/metrics.hpp"
#include "common/experiments/sweep.hpp"

namespace auvsim::medium_sweep {

Scenario WithVehicles(const Scenario& base, int n) {
  Scenario sc = base;
  if (sc.communication.mode == CommunicationSpec::Mode::kContinuous) {
    sc.communication.mode = CommunicationSpec::Mode::kSampled;
    sc.communication.rate_hz = sweep::kContinuousBaselineRateHz;
  }
  sc.link_schedule.clear();
  const auto count = static_cast<std::size_t>(std::max(n, 1));
  if (count <= sc.vehicles.size()) {
    sc.vehicles.resize(count);
    return sc;
  }
  std::vector<Vec3> offsets;  // the followers' horizontal offsets, in order
  for (const VehicleSpec& v : base.vehicles) {
    const Vec3 d(v.offset_m.x(), v.offset_m.y(), 0.0);
    if (v.leader && d.norm() > 0.0) offsets.push_back(d);
  }
  if (offsets.empty()) offsets.emplace_back(0.0, 5.0, 0.0);
  int next_id = 0;
  for (const VehicleSpec& v : sc.vehicles) next_id = std::max(next_id, v.id);
  for (std::size_t k = 0; sc.vehicles.size() < count; ++k) {
    VehicleSpec v = sc.vehicles.back();
    v.leader = v.id;
    v.id = ++next_id;
    v.offset_m = offsets[k % offsets.size()];
    v.initial.position_m += Vec3(0.0, 0.5, 0.0);
    sc.vehicles.push_back(v);
  }
  return sc;
}

channel::LinkProfile WithSlot(const channel::LinkProfile& profile, double slot_s) {
  channel::LinkProfile p = profile;
  if (slot_s <= 0.0) return p;
  const std::string where = profile.name + ": --slot-s";
  if (p.mac.type != channel::MacType::kTdma && p.mac.type != channel::MacType::kSlottedAloha) {
    throw channel::ProfileError({{where, "mac.slot_s", 0, 0, "MAC has no slots"}});
  }
  if (slot_s < channel::MediumAirtimeS(p)) {
    throw channel::ProfileError({{where, "mac.slot_s", 0, 0, "slot shorter than the airtime"}});
  }
  p.mac.slot_s = slot_s;
  p.mac.slots.clear();
  p.mac.cycle_s = 0.0;
  return p;
}

std::vector<Case> BuildCases(const Spec& spec, const Scenario& base,
                             const std::vector<channel::LinkProfile>& profiles) {
  const std::vector<int> vehicles = spec.vehicles.empty()
                                        ? std::vector<int>{static_cast<int>(base.vehicles.size())}
                                        : spec.vehicles;
  const std::vector<double> slots = spec.slot_s.empty() ? std::vector<double>{0.0} : spec.slot_s;
  std::vector<Case> out;
  for (std::size_t i = 0; i < profiles.size(); ++i) {
    const bool slotted = profiles[i].mac.type == channel::MacType::kTdma ||
                         profiles[i].mac.type == channel::MacType::kSlottedAloha;
    for (const double slot : slots) {
      if (slot > 0.0 && !slotted) continue;  // the slot axis applies to slotted MACs only
      const channel::LinkProfile p = WithSlot(profiles[i], slot);
      for (const int n : vehicles) {
        for (const LeaderInputPolicy policy : spec.policies) {
          for (int s = 0; s < spec.seeds; ++s) {
            out.push_back(Case{spec.profiles.at(i), p, n, slot, policy, s});
          }
        }
      }
    }
  }
  return out;
}

Result RunCase(const Scenario& base, const Case& c, double duration_s) {
  Scenario sc = WithVehicles(base, c.vehicles);
  sc.seed = base.seed + static_cast<std::uint64_t>(c.seed_offset);
  if (duration_s > 0.0) sc.duration_s = duration_s;
  for (VehicleSpec& v : sc.vehicles) {
    if (v.leader) v.leader_input = c.policy;
  }
  EngineOptions eo;
  eo.profile = c.profile;
  eo.record = true;  // the metrics need the truth
  Engine engine(sc, eo);
  const RunRecord rec = engine.Run();
  Result r;
  r.c = c;
  r.mac = rec.medium.mac;
  r.airtime_s = rec.medium.airtime_s;
  r.cycle_s = rec.medium.cycle_s;
  const double simulated = rec.t.empty() ? 0.0 : rec.t.back();
  double frames = 0.0;
  double collisions = 0.0;
  double delivered = 0.0;
  double interval_sum = 0.0;
  for (const LinkRecord& l : rec.links) {
    const double n = static_cast<double>(l.counters.delivered);
    const double interval = n > 0.0 ? simulated / n : simulated;
    interval_sum += interval;
    r.update_interval_max_s = std::max(r.update_interval_max_s, interval);
    frames += static_cast<double>(l.counters.sent);
    delivered += n;
    const auto it = l.counters.dropped_by_reason.find("collision");
    if (it != l.counters.dropped_by_reason.end()) collisions += static_cast<double>(it->second);
  }
  if (!rec.links.empty())
    r.update_interval_mean_s = interval_sum / static_cast<double>(rec.links.size());
  r.collision_rate = frames > 0.0 ? collisions / frames : 0.0;
  r.loss_rate = frames > 0.0 ? 1.0 - delivered / frames : 0.0;
  const RunMetrics m = ComputeMetrics(sc, rec);
  r.worst_pair_rms_m = m.worst_pair_rms;
  r.worst_pair_max_m = m.worst_pair_max;
  r.shape_rms_m = m.shape_rms;
  r.diverged = rec.diverged || !std::isfinite(m.worst_pair_max);
  r.converged = FormationHolds(r.diverged, m.worst_pair_max, sc.metrics);
  return r;
}

std::string Csv(const std::vector<Result>& results) {
  std::ostringstream o;
  o << "profile,mac,vehicles,slot_s,policy,seed_offset,airtime_s,cycle_s,update_interval_mean_s,"
       "update_interval_max_s,collision_rate,loss_rate,worst_pair_rms_m,worst_pair_max_m,"
       "shape_rms_m,diverged,converged\n";
  o.precision(6);
  for (const Result& r : results) {
    o << r.c.profile_name << ',' << r.mac << ',' << r.c.vehicles << ',' << r.c.slot_s << ','
      << sweep::PolicyName(r.c.policy) << ',' << r.c.seed_offset << ',' << r.airtime_s << ','
      << r.cycle_s << ',' << r.update_interval_mean_s << ',' << r.update_interval_max_s << ','
      << r.collision_rate << ',' << r.loss_rate << ',' << r.worst_pair_rms_m << ','
      << r.worst_pair_max_m << ',' << r.shape_rms_m << ',' << (r.diverged ? 1 : 0) << ','
      << (r.converged ? 1 : 0) << '\n';
  }
  return o.str();
}

namespace {
struct Mean {
  double n = 0.0, interval = 0.0, collision = 0.0, rms = 0.0, max = 0.0;
  int converged = 0;
  void Add(const Result& r) {
    n += 1.0;
    interval += r.update_interval_mean_s;
    collision += r.collision_rate;
    rms += r.worst_pair_rms_m;
    max = std::max(max, r.worst_pair_max_m);
    converged += r.converged ? 1 : 0;
  }
};
}  // namespace

std::string MarkdownTable(const std::vector<Result>& results) {
  using Key = std::tuple<std::string, int, double>;
  std::vector<Key> order;
  std::map<Key, std::map<LeaderInputPolicy, Mean>> rows;
  std::map<Key, const Result*> first;
  for (const Result& r : results) {
    const Key k{r.c.profile_name, r.c.vehicles, r.c.slot_s};
    if (!rows.count(k)) {
      order.push_back(k);
      first[k] = &r;
    }
    rows[k][r.c.policy].Add(r);
  }
  std::ostringstream o;
  o << "| profile | MAC | vehicles | slot (s) | cycle (s) | update interval (s) | collision rate "
       "| worst pair RMS hold / predict (m) | worst pair max hold / predict (m) | converged "
       "hold / predict |\n|---|---|---|---|---|---|---|---|---|---|\n";
  char buf[512];
  for (const Key& k : order) {
    const Result& f = *first[k];
    auto& byp = rows[k];
    const Mean& h = byp[LeaderInputPolicy::kHold];
    const Mean& p = byp[LeaderInputPolicy::kPredict];
    const Mean& any = h.n > 0.0 ? h : p;
    const auto avg = [](double s, double n) { return n > 0.0 ? s / n : std::nan(""); };
    std::snprintf(buf, sizeof buf,
                  "| %s | %s | %d | %s | %.2f | %.2f | %.3f | %.2f / %.2f | %.2f / %.2f | "
                  "%d/%d / %d/%d |\n",
                  f.c.profile_name.c_str(), f.mac.c_str(), f.c.vehicles,
                  f.c.slot_s > 0.0 ? std::to_string(f.c.slot_s).substr(0, 4).c_str() : "preset",
                  f.cycle_s, avg(any.interval, any.n), avg(any.collision, any.n), avg(h.rms, h.n),
                  avg(p.rms, p.n), h.max, p.max, h.converged, static_cast<int>(h.n), p.converged,
                  static_cast<int>(p.n));
    o << buf;
  }
  return o.str();
}

}  // namespace auvsim::medium_sweep
