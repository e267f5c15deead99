#include "common/channel/formation_medium.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "common/channel/channel_link.hpp"
#include "common/channel/encoding.hpp"
#include "common/channel/mac.hpp"
#include "common/model/formation.hpp"

namespace auvsim {
namespace {

using channel::ProfileIssue;

std::string Num(double x) {
  std::ostringstream o;
  o << x;
  return o.str();
}

bool Contains(const std::vector<int>& v, int id) {
  return std::find(v.begin(), v.end(), id) != v.end();
}

/// Formation TDMA slots (mac.slots) for the transmitters of `p`.
void FormationSlots(channel::LinkProfile& p, const Scenario& sc, std::vector<ProfileIssue>& out) {
  std::vector<int> order;
  for (const int id : Formation(sc).TopologicalOrder()) {
    if (!Contains(p.mac.silent, id)) order.push_back(id);
  }
  const double range = LargestExpectedRangeM(sc, order) + p.mac.guard_margin_m;
  const double guard = range / p.sound_speed_mps;
  if (guard > p.mac.max_guard_s) {
    out.push_back(ProfileIssue{
        p.mac.file, "mac.max_guard_s", p.mac.line, 0,
        "the formation schedule needs a guard of " + Num(guard) + " s (largest expected range " +
            Num(range) + " m incl. the " + Num(p.mac.guard_margin_m) + " m margin, at " +
            Num(p.sound_speed_mps) + " m/s), above max_guard_s " + Num(p.mac.max_guard_s) +
            " s: the formation is too wide for this schedule"});
    return;
  }
  const double slot = channel::MediumAirtimeS(p) + guard;
  for (const int id : order) p.mac.slots.push_back(channel::TdmaSlot{id, std::nullopt, slot, 0});
}

void CheckEncoding(const channel::EncodingSpec& e, const std::string& file, const Scenario& sc,
                   std::vector<ProfileIssue>& out) {
  const auto issue = [&](const std::string& key, const std::string& what) {
    out.push_back(ProfileIssue{file, "encoding." + key, e.line, 0, what});
  };
  for (const VehicleSpec& v : sc.vehicles) {
    if (v.id > e.id_max) {
      issue("id_max",
            "vehicle " + std::to_string(v.id) + " does not fit id_max " + std::to_string(e.id_max));
      break;
    }
  }
  if (sc.duration_s > e.time_max_s) {
    issue("time_max_s",
          "the run lasts " + Num(sc.duration_s) + " s, beyond time_max_s " + Num(e.time_max_s));
  }
  // Every vehicle's start and its place along the leader's desired path, once a second.
  const Formation f(sc);
  const auto path = MakeTrajectory(sc.leader_trajectory);
  const double lo[3] = {e.north_min_m, e.east_min_m, e.down_min_m};
  const double hi[3] = {e.north_max_m, e.east_max_m, e.down_max_m};
  const char* axis[3] = {"north", "east", "down"};
  const auto check = [&](const Vec3& p, const std::string& what) {
    for (int k = 0; k < 3; ++k) {
      if (p(k) >= lo[k] && p(k) <= hi[k]) continue;
      const bool below = p(k) < lo[k];
      issue(std::string(axis[k]) + (below ? "_min_m" : "_max_m"),
            "the box [" + Num(lo[k]) + ", " + Num(hi[k]) + "] m does not contain " + what + " (" +
                axis[k] + " " + Num(p(k)) + " m)");
      return false;
    }
    return true;
  };
  for (const VehicleSpec& v : sc.vehicles) {
    if (!check(v.initial.position_m, "the start of vehicle " + std::to_string(v.id))) return;
  }
  for (double t = 0.0; t <= sc.duration_s + 1e-9; t += 1.0) {
    const Vec3 leader = path->Eval(t).p;
    for (const VehicleSpec& v : sc.vehicles) {
      if (!check(leader + f.OffsetToGlobalLeader(v.id),
                 "the place of vehicle " + std::to_string(v.id) + " at t = " + Num(t) + " s")) {
        return;
      }
    }
  }
}

}  // namespace

std::vector<int> ListenedVehicles(const Scenario& sc) {
  std::vector<int> out;
  for (const VehicleSpec& v : sc.vehicles) {
    for (const VehicleSpec& w : sc.vehicles) {
      if (w.leader && *w.leader == v.id) {
        out.push_back(v.id);
        break;
      }
    }
  }
  return out;
}

double LargestExpectedRangeM(const Scenario& sc, const std::vector<int>& transmitters) {
  const Formation f(sc);
  double range = 0.0;
  for (const int i : transmitters) {
    const VehicleSpec* a = sc.Find(i);
    if (a == nullptr) continue;
    for (const VehicleSpec& b : sc.vehicles) {
      if (b.id == i) continue;
      const double places = (f.OffsetToGlobalLeader(i) - f.OffsetToGlobalLeader(b.id)).norm();
      const double starts = (a->initial.position_m - b.initial.position_m).norm();
      range = std::max({range, places, starts});
    }
  }
  return range;
}

channel::LinkProfile ResolveFormationMedium(const channel::LinkProfile& profile,
                                            const Scenario& sc) {
  channel::LinkProfile p = profile;
  if (!p.medium.present) return p;
  std::vector<ProfileIssue> issues;
  p.mac.silent.clear();
  if (p.mac.transmitters == channel::Transmitters::kListened) {
    const std::vector<int> listened = ListenedVehicles(sc);
    for (const VehicleSpec& v : sc.vehicles) {
      if (!Contains(listened, v.id)) p.mac.silent.push_back(v.id);
    }
    for (std::size_t i = 0; i < p.mac.slots.size(); ++i) {
      if (!Contains(p.mac.silent, p.mac.slots[i].owner)) continue;
      issues.push_back(ProfileIssue{
          p.mac.file, "mac.slots[" + std::to_string(i) + "].owner", p.mac.slots[i].line, 0,
          "vehicle " + std::to_string(p.mac.slots[i].owner) +
              " is silent (transmitters: listened; no follower listens to it) but has a slot"});
    }
  }
  if (p.mac.type == channel::MacType::kTdma &&
      p.mac.schedule == channel::TdmaSchedule::kFormation && p.mac.slots.empty()) {
    FormationSlots(p, sc, issues);
  }
  if (p.encoding.present) CheckEncoding(p.encoding, p.mac.file, sc, issues);
  if (!issues.empty()) throw channel::ProfileError(std::move(issues));
  return p;
}

std::string DescribeCycle(const channel::LinkProfile& resolved, const Scenario& sc) {
  if (!resolved.medium.present || resolved.mac.type != channel::MacType::kTdma) return "";
  std::vector<int> ids;
  for (const VehicleSpec& v : sc.vehicles) ids.push_back(v.id);
  const channel::MacSchedule mac(resolved, ids, sc.seed);
  std::ostringstream o;
  o.precision(4);
  o << "TDMA cycle " << mac.cycle_s() << " s, airtime " << channel::MediumAirtimeS(resolved)
    << " s, " << mac.slots().size() << " slots:";
  for (const auto& s : mac.slots()) {
    o << ' ' << ids[s.node] << " [" << s.start << ", " << s.start + s.length << ')';
  }
  if (!resolved.mac.silent.empty()) o << "; silent: " << resolved.mac.silent.size();
  return o.str();
}

void CompleteMediumRecord(const Scenario& sc, MediumRecord& record) {
  if (!record.present || !record.transmitters.empty()) return;
  channel::LinkProfile p;
  try {
    p = ResolveFormationMedium(LoadScenarioProfile(sc), sc);
  } catch (const std::exception&) {
    return;
  }
  if (!p.medium.present || p.name != record.profile) return;
  record.transmitters = channel::TransmittersName(p.mac.transmitters);
  record.silent = static_cast<int>(p.mac.silent.size());
  record.schedule = DescribeCycle(p, sc);
  record.payload_bits = p.modem.packet_bits;
  record.encoded = p.encoding.present;
  for (MediumNodeRecord& n : record.nodes) n.transmits = !Contains(p.mac.silent, n.id);
}

}  // namespace auvsim
