// The leader-follower tree of a scenario: who follows whom, and the offsets along the chain.
// Pure: no YAML; validation problems are reported as ConfigIssues (lines 0; LoadScenario
// fills in the lines it knows).
#pragma once

#include <cstddef>
#include <map>
#include <vector>

#include "common/base/config_issue.hpp"
#include "common/base/types.hpp"
#include "common/model/scenario.hpp"

namespace auvsim {

/// Largest vehicle id accepted: ids are 16-bit in the messages (idl/, `unsigned short`).
inline constexpr int kMaxVehicleId = 65535;

/// Checks the formation: at least one vehicle, exactly one global leader (no `leader`), ids
/// unique and in 1..kMaxVehicleId, every leader id known, no vehicle its own leader, no cycles.
/// Key paths are `vehicles[i]...` with i the index in scenario.vehicles; file is source_file.
std::vector<ConfigIssue> ValidateFormation(const Scenario& scenario);

/// As above for a list of vehicles; `file_index[i]` (if given) is the index written in the key
/// path of vehicles[i] (for a subset of a file's vehicles).
std::vector<ConfigIssue> ValidateFormation(const std::vector<VehicleSpec>& vehicles,
                                           const std::vector<std::size_t>& file_index,
                                           const std::string& file);

/// The validated tree. Queries with an unknown id throw std::out_of_range.
class Formation {
 public:
  /// Throws ConfigError (with the ValidateFormation issues) if the formation is invalid.
  explicit Formation(const Scenario& scenario);

  [[nodiscard]] int GlobalLeader() const { return global_leader_; }
  /// Every id, in scenario order.
  [[nodiscard]] const std::vector<int>& Ids() const { return ids_; }
  [[nodiscard]] bool Contains(int id) const { return nodes_.count(id) != 0; }

  /// Leaders before followers: by depth, then in scenario order.
  [[nodiscard]] std::vector<int> TopologicalOrder() const;
  /// D_i: the sum of the offsets d along the chain from the global leader to `id` (NED, m);
  /// zero for the global leader.
  [[nodiscard]] Vec3 OffsetToGlobalLeader(int id) const;
  /// The leader of `id`; 0 for the global leader.
  [[nodiscard]] int LeaderOf(int id) const;
  /// The direct followers of `id`, in scenario order.
  [[nodiscard]] std::vector<int> FollowersOf(int id) const;
  /// Number of links between `id` and the global leader (0 for the global leader).
  [[nodiscard]] int Depth(int id) const;

 private:
  struct Node {
    int leader = 0;  // 0: none
    Vec3 offset_m = Vec3::Zero();
    Vec3 D = Vec3::Zero();  // offset to the global leader
    int depth = 0;
    std::vector<int> followers;
  };
  const Node& At(int id) const;

  int global_leader_ = 0;
  std::vector<int> ids_;
  std::map<int, Node> nodes_;
};

}  // namespace auvsim
