#include "launcher/run_truth.hpp"

#include <fstream>
#include <vector>

#include "recording/recording.hpp"

namespace auvsim::cli {

nlohmann::json TruthAccounting(const std::map<int, TruthCount>& counts) {
  long long published = 0, recorded = 0, lost = 0;
  nlohmann::json by_vehicle = nlohmann::json::object();
  nlohmann::json without = nlohmann::json::array();
  for (const auto& [id, c] : counts) {
    recorded += c.recorded;
    if (c.published < 0) {
      without.push_back(id);
      continue;
    }
    published += c.published;
    const long long missing = c.published > c.recorded ? c.published - c.recorded : 0;
    lost += missing;
    if (missing > 0) by_vehicle[std::to_string(id)] = missing;
  }
  return {{"published", published},
          {"recorded", recorded},
          {"lost", lost},
          {"lost_by_vehicle", by_vehicle},
          {"without_stats", without}};
}

std::map<int, TruthCount> CountTruth(const std::string& run_dir, const std::vector<int>& ids) {
  std::map<int, TruthCount> counts;
  for (const int id : ids) {
    TruthCount& c = counts[id];
    std::ifstream f(run_dir + "/logs/agent_" + std::to_string(id) + "_stats.json");
    try {
      nlohmann::json j;
      if (f) f >> j;
      if (j.is_object() && j.contains("truth_published")) {
        c.published = j["truth_published"].get<long long>();
      }
    } catch (const std::exception&) {
      c.published = -1;
    }
  }
  try {
    for (const auto& v : ReadRecording(run_dir + "/recording.sqlite").truth) {
      if (const auto it = counts.find(v.id); it != counts.end()) ++it->second.recorded;
    }
  } catch (const std::exception&) {
    // No recording (the monitor never started): nothing recorded.
  }
  return counts;
}

}  // namespace auvsim::cli
