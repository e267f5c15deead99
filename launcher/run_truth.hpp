// The truth accounting of a distributed run: what the agents say they published against what
// the recording holds, per vehicle (summary.json `truth`).
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>

namespace auvsim::cli {

/// Truth samples of one vehicle: published (its agent's stats, -1 when it wrote none) and
/// recorded (rows of recording.sqlite's truth table).
struct TruthCount {
  long long published = -1;
  long long recorded = 0;
};

/// summary.json's `truth`: {"published", "recorded", "lost", "lost_by_vehicle": {"<id>": n},
/// "without_stats": [ids]}. `lost` is the published samples missing from the recording, over
/// the vehicles whose agent reported a count (a killed agent writes none).
nlohmann::json TruthAccounting(const std::map<int, TruthCount>& counts);

/// Reads RUN_DIR/logs/agent_<id>_stats.json (truth_published) for each vehicle id and counts
/// the recording's truth rows per vehicle; an unreadable recording counts none.
std::map<int, TruthCount> CountTruth(const std::string& run_dir, const std::vector<int>& ids);

}  // namespace auvsim::cli
