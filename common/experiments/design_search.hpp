// The communication-design search (`auvsim design`): for each modem preset and fleet size,
// formations built from a base scenario with a choice of topology (chain, tree of branching b,
// star), transmit set, TDMA schedule, position encoding and leader estimator, flown in-process
// with several seeds; a design holds at N when every seed holds (metrics.hpp FormationHolds).
// The frontier of a modem is its largest N that holds and the designs that reach it.
// Pure: builds scenarios and profiles, runs one case, aggregates; the command (tools/) adds
// threads, progress and files.
#pragma once

#include <string>
#include <vector>

#include "common/channel/link_profile.hpp"
#include "common/model/scenario.hpp"

namespace auvsim::design {

struct Design {
  int branching = 1;      // children per vehicle; 0: a star (every follower behind the leader)
  bool listened = false;  // mac.transmitters: listened (else all)
  bool formation_tdma = false;  // mac.schedule: formation (else vehicle order, the preset's guard)
  bool compact = false;         // an encoding block (else the preset's packet_bytes)
  LeaderInputPolicy estimator = LeaderInputPolicy::kPredict;

  /// "chain", "star" or "tree<b>".
  [[nodiscard]] std::string Topology() const;
  /// e.g. "star+listened+formation+compact+alpha_beta" ("all", "order", "fixed" otherwise).
  [[nodiscard]] std::string Name() const;
};

/// Every combination of the axes (topologies as branchings, 0 = star), in a fixed order.
std::vector<Design> Designs(const std::vector<int>& branchings, const std::vector<bool>& listened,
                            const std::vector<bool>& formation, const std::vector<bool>& compact,
                            const std::vector<LeaderInputPolicy>& estimators);

/// The formation of N vehicles of design d: the scale layout (scale_scenario.hpp) behind the
/// base scenario's leader, with its vehicle, duration, step, metrics and leader trajectory,
/// seed base.seed + seed_offset, every follower on d's estimator.
Scenario MakeDesignScenario(const Scenario& base, int vehicles, const Design& d, int seed_offset);

/// The modem preset resolved to d: transmit set, schedule and, if compact, an encoding whose
/// box holds the formation over the run with a 20 m margin, 0.1 m and 10 ms resolution.
channel::LinkProfile MakeDesignProfile(const channel::LinkProfile& modem, const Scenario& sc,
                                       const Design& d);

struct CaseResult {
  bool holds = false;
  double worst_pair_max_m = 0.0;
  double update_interval_s = 0.0;  // mean over the listened pairs: simulated / delivered
  double airtime_share = 0.0;      // time some node is on the air / simulated (sum over nodes)
  double cycle_s = 0.0;
  int payload_bits = 0;
  std::string error;  // the design cannot run (refused guard, box): counts as not holding
};

/// Runs one (scenario, profile) in-process.
CaseResult RunCase(const Scenario& sc, const channel::LinkProfile& profile);

/// One (modem, design, N) over its seeds.
struct Point {
  std::string modem;
  std::string design;
  int vehicles = 0;
  int seeds = 0;
  int held = 0;                    // seeds that held
  double worst_pair_max_m = 0.0;   // worst over the seeds
  double update_interval_s = 0.0;  // mean over the seeds
  double airtime_share = 0.0;
  double cycle_s = 0.0;
  int payload_bits = 0;
  double cpu_s = 0.0;
  std::string error;
  [[nodiscard]] bool holds() const { return seeds > 0 && held == seeds; }
};

/// One CSV line of a point (the header: PointCsvHeader) and back; the command keeps what is
/// done in this form, so an interrupted search resumes where it stopped.
std::string PointCsvHeader();
std::string PointCsv(const Point& p);
bool ParsePointCsv(const std::string& line, Point* p);

/// Per modem: the largest N at which some design holds, where each design's N counts only if
/// it also held at every smaller N searched; the designs that reach it (sorted by shortest
/// update interval).
struct Frontier {
  std::string modem;
  int largest = 0;  // 0: none holds at the smallest size
  std::vector<Point> designs;
};
std::vector<Frontier> ComputeFrontier(const std::vector<Point>& points,
                                      const std::vector<std::string>& modems);

std::string FrontierMarkdown(const std::vector<Frontier>& f);

}  // namespace auvsim::design
