#include "common/experiments/design_search.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "common/channel/encoding.hpp"
#include "common/channel/formation_medium.hpp"
#include "common/engine/engine.hpp"
#include "common/experiments/metrics.hpp"
#include "common/experiments/scale_scenario.hpp"
#include "common/model/formation.hpp"
#include "common/model/leader_input.hpp"

namespace auvsim::design {
namespace {

constexpr double kBoxMarginM = 20.0;

double Floor10(double x) { return 10.0 * std::floor(x / 10.0); }
double Ceil10(double x) { return 10.0 * std::ceil(x / 10.0); }

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

}  // namespace

std::string Design::Topology() const {
  if (branching == 0) return "star";
  if (branching == 1) return "chain";
  return "tree" + std::to_string(branching);
}

std::string Design::Name() const {
  return Topology() + (listened ? "+listened" : "+all") +
         (formation_tdma ? "+formation" : "+order") + (compact ? "+compact" : "+fixed") + "+" +
         LeaderInputPolicyName(estimator);
}

std::vector<Design> Designs(const std::vector<int>& branchings, const std::vector<bool>& listened,
                            const std::vector<bool>& formation, const std::vector<bool>& compact,
                            const std::vector<LeaderInputPolicy>& estimators) {
  std::vector<Design> out;
  for (const int b : branchings) {
    for (const bool l : listened) {
      for (const bool f : formation) {
        for (const bool c : compact) {
          for (const LeaderInputPolicy e : estimators) out.push_back(Design{b, l, f, c, e});
        }
      }
    }
  }
  return out;
}

Scenario MakeDesignScenario(const Scenario& base, int vehicles, const Design& d, int seed_offset) {
  ScaleSpec spec;
  spec.vehicles = vehicles;
  spec.branching = d.branching == 0 ? std::max(1, vehicles - 1) : d.branching;
  spec.duration_s = base.duration_s;
  spec.exchange_hz = base.communication.rate_hz;
  Scenario sc = MakeScaleScenario(spec, base.vehicle);
  sc.name = "design_" + std::to_string(vehicles) + "_" + d.Topology();
  sc.vehicle_file = base.vehicle_file;
  sc.step_s = base.step_s;
  sc.seed = base.seed + static_cast<std::uint64_t>(seed_offset);
  sc.metrics = base.metrics;
  sc.metrics.settle_threshold_m = std::max(base.metrics.settle_threshold_m, 1.0);
  // The layout is behind the leader's start (the scale scenarios start it 5 m above the path).
  const Vec3 shift = MakeTrajectory(base.leader_trajectory)->Eval(0.0).p -
                     MakeTrajectory(sc.leader_trajectory)->Eval(0.0).p;
  sc.leader_trajectory = base.leader_trajectory;
  for (VehicleSpec& v : sc.vehicles) {
    v.initial.position_m += shift;
    if (v.leader) v.leader_input = d.estimator;
  }
  return sc;
}

channel::LinkProfile MakeDesignProfile(const channel::LinkProfile& modem, const Scenario& sc,
                                       const Design& d) {
  channel::LinkProfile p = modem;
  p.name = modem.name + "_" + d.Name();
  p.mac.transmitters = d.listened ? channel::Transmitters::kListened : channel::Transmitters::kAll;
  if (d.formation_tdma && p.mac.type == channel::MacType::kTdma) {
    p.mac.schedule = channel::TdmaSchedule::kFormation;
    p.mac.slots.clear();
  }
  if (!d.compact) return p;
  channel::EncodingSpec& e = p.encoding;
  e.present = true;
  const Formation f(sc);
  const auto path = MakeTrajectory(sc.leader_trajectory);
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  const auto grow = [&](const Vec3& x) {
    lo = lo.cwiseMin(x);
    hi = hi.cwiseMax(x);
  };
  for (const VehicleSpec& v : sc.vehicles) grow(v.initial.position_m);
  for (double t = 0.0; t <= sc.duration_s + 1e-9; t += 1.0) {
    for (const VehicleSpec& v : sc.vehicles) grow(path->Eval(t).p + f.OffsetToGlobalLeader(v.id));
  }
  e.north_min_m = Floor10(lo.x() - kBoxMarginM);
  e.north_max_m = Ceil10(hi.x() + kBoxMarginM);
  e.east_min_m = Floor10(lo.y() - kBoxMarginM);
  e.east_max_m = Ceil10(hi.y() + kBoxMarginM);
  e.down_min_m = std::min(0.0, Floor10(lo.z() - kBoxMarginM));
  e.down_max_m = Ceil10(hi.z() + kBoxMarginM);
  e.position_resolution_m = 0.1;
  e.time_resolution_s = 0.01;
  e.time_max_s = std::ceil(sc.duration_s);
  int ids = 1;
  for (const VehicleSpec& v : sc.vehicles) ids = std::max(ids, v.id);
  e.id_max = (1 << channel::FieldBits(0.0, ids, 1.0)) - 1;
  p.modem.packet_bits = channel::EncodedBits(e).bytes() * 8;
  return p;
}

CaseResult RunCase(const Scenario& sc, const channel::LinkProfile& profile) {
  CaseResult r;
  try {
    EngineOptions eo;
    eo.profile = profile;
    eo.record = true;
    Engine engine(sc, eo);
    const RunRecord rec = engine.Run();
    const RunMetrics m = ComputeMetrics(sc, rec);
    r.holds = m.converged;
    r.worst_pair_max_m = m.worst_pair_max;
    const double simulated = rec.t.empty() ? 0.0 : rec.t.back();
    double interval = 0.0;
    for (const LinkRecord& l : rec.links) {
      const double n = static_cast<double>(l.counters.delivered);
      interval += n > 0.0 ? simulated / n : simulated;
    }
    if (!rec.links.empty()) r.update_interval_s = interval / static_cast<double>(rec.links.size());
    double air = 0.0;
    for (const MediumNodeRecord& n : rec.medium.nodes) air += n.airtime_s;
    r.airtime_share = simulated > 0.0 ? air / simulated : 0.0;
    r.cycle_s = rec.medium.cycle_s;
    r.payload_bits = rec.medium.payload_bits;
  } catch (const std::exception& e) {
    r.error = e.what();
    r.holds = false;
  }
  return r;
}

std::string PointCsvHeader() {
  return "modem,design,vehicles,seeds,held,worst_pair_max_m,update_interval_s,airtime_share,"
         "cycle_s,payload_bits,cpu_s,error";
}

std::string PointCsv(const Point& p) {
  std::ostringstream o;
  o.precision(6);
  std::string err = p.error.substr(0, p.error.find('\n'));
  std::replace(err.begin(), err.end(), ',', ';');
  o << p.modem << ',' << p.design << ',' << p.vehicles << ',' << p.seeds << ',' << p.held << ','
    << p.worst_pair_max_m << ',' << p.update_interval_s << ',' << p.airtime_share << ','
    << p.cycle_s << ',' << p.payload_bits << ',' << p.cpu_s << ',' << err;
  return o.str();
}

bool ParsePointCsv(const std::string& line, Point* p) {
  const std::vector<std::string> c = SplitCsv(line);
  if (c.size() != 12 || c[0] == "modem") return false;
  try {
    p->modem = c[0];
    p->design = c[1];
    p->vehicles = std::stoi(c[2]);
    p->seeds = std::stoi(c[3]);
    p->held = std::stoi(c[4]);
    p->worst_pair_max_m = std::stod(c[5]);
    p->update_interval_s = std::stod(c[6]);
    p->airtime_share = std::stod(c[7]);
    p->cycle_s = std::stod(c[8]);
    p->payload_bits = std::stoi(c[9]);
    p->cpu_s = std::stod(c[10]);
    p->error = c[11];
  } catch (const std::exception&) {
    return false;
  }
  return true;
}

std::vector<Frontier> ComputeFrontier(const std::vector<Point>& points,
                                      const std::vector<std::string>& modems) {
  std::vector<Frontier> out;
  for (const std::string& modem : modems) {
    std::map<std::string, std::vector<Point>> by_design;
    for (const Point& p : points) {
      if (p.modem == modem) by_design[p.design].push_back(p);
    }
    Frontier f;
    f.modem = modem;
    std::vector<Point> reach;  // each design's last point of its unbroken run of holds
    for (auto& [name, ps] : by_design) {
      std::sort(ps.begin(), ps.end(),
                [](const Point& a, const Point& b) { return a.vehicles < b.vehicles; });
      const Point* last = nullptr;
      for (const Point& p : ps) {
        if (!p.holds()) break;
        last = &p;
      }
      if (last != nullptr) reach.push_back(*last);
    }
    for (const Point& p : reach) f.largest = std::max(f.largest, p.vehicles);
    for (const Point& p : reach) {
      if (p.vehicles == f.largest) f.designs.push_back(p);
    }
    std::sort(f.designs.begin(), f.designs.end(), [](const Point& a, const Point& b) {
      return a.update_interval_s < b.update_interval_s;
    });
    out.push_back(std::move(f));
  }
  return out;
}

std::string FrontierMarkdown(const std::vector<Frontier>& fs) {
  std::ostringstream o;
  o.precision(3);
  o << "| modem | largest fleet that holds | design | update interval (s) | worst pair max (m) | "
       "airtime share | cycle (s) | payload (bit) |\n|---|---|---|---|---|---|---|---|\n";
  for (const Frontier& f : fs) {
    if (f.designs.empty()) {
      o << "| " << f.modem << " | none | | | | | | |\n";
      continue;
    }
    for (const Point& p : f.designs) {
      o << "| " << f.modem << " | " << f.largest << " | " << p.design << " | "
        << p.update_interval_s << " | " << p.worst_pair_max_m << " | " << p.airtime_share << " | "
        << p.cycle_s << " | " << p.payload_bits << " |\n";
    }
  }
  return o.str();
}

}  // namespace auvsim::design
