#include "common/model/formation.hpp"

#include <algorithm>
#include <set>
#include <stdexcept>
#include <string>

namespace auvsim {
namespace {

std::string VehiclePath(const std::vector<std::size_t>& file_index, std::size_t i) {
  const std::size_t index = i < file_index.size() ? file_index[i] : i;
  return "vehicles[" + std::to_string(index) + "]";
}

/// The issues found so far, each naming the file and a vehicle's path in it.
struct FormationIssues {
  const std::vector<VehicleSpec>& vehicles;
  const std::vector<std::size_t>& file_index;
  const std::string& file;
  std::vector<ConfigIssue> issues;

  void Add(std::string path, std::string message) {
    issues.push_back(ConfigIssue{file, std::move(path), 0, 0, std::move(message)});
  }
  [[nodiscard]] std::string Path(std::size_t i) const { return VehiclePath(file_index, i); }
};

/// Ids: in range and unique. Returns id -> index of the first vehicle with that id.
std::map<int, std::size_t> CheckIds(FormationIssues& f) {
  std::map<int, std::size_t> index_of;
  for (std::size_t i = 0; i < f.vehicles.size(); ++i) {
    const int id = f.vehicles[i].id;
    if (id < 1 || id > kMaxVehicleId) {
      f.Add(f.Path(i) + ".id",
            "id must be in 1.." + std::to_string(kMaxVehicleId) + ", got " + std::to_string(id));
      continue;
    }
    const auto [it, inserted] = index_of.emplace(id, i);
    if (!inserted) {
      f.Add(f.Path(i) + ".id",
            "duplicate id " + std::to_string(id) + " (already used by " + f.Path(it->second) + ")");
    }
  }
  return index_of;
}

/// Exactly one global leader.
void CheckOneGlobalLeader(FormationIssues& f) {
  std::vector<std::size_t> roots;
  for (std::size_t i = 0; i < f.vehicles.size(); ++i) {
    if (!f.vehicles[i].leader) roots.push_back(i);
  }
  if (roots.empty()) {
    f.Add("vehicles", "no global leader: exactly one vehicle must have no `leader`");
  }
  for (std::size_t r = 1; r < roots.size(); ++r) {
    f.Add(f.Path(roots[r]), "more than one global leader: vehicle " +
                                std::to_string(f.vehicles[roots[r]].id) +
                                " has no `leader`, and neither has " + f.Path(roots[0]) +
                                " (exactly one vehicle may omit `leader`)");
  }
}

/// Leader references: another vehicle's id. Returns, per vehicle, whether it has a valid one.
std::vector<bool> CheckLeaderReferences(FormationIssues& f,
                                        const std::map<int, std::size_t>& index_of) {
  std::vector<bool> leader_ok(f.vehicles.size(), false);
  for (std::size_t i = 0; i < f.vehicles.size(); ++i) {
    if (!f.vehicles[i].leader) continue;
    const int leader = *f.vehicles[i].leader;
    const std::string path = f.Path(i) + ".leader";
    if (leader == f.vehicles[i].id) {
      f.Add(path, "vehicle " + std::to_string(leader) + " cannot be its own leader");
    } else if (index_of.count(leader) == 0) {
      f.Add(path, "unknown leader id " + std::to_string(leader) + " (no vehicle has this id)");
    } else {
      leader_ok[i] = true;
    }
  }
  return leader_ok;
}

/// Cycles: follow each chain of valid references; a chain that comes back to a vehicle
/// already on it is a cycle. Each cycle is reported once, at its first vehicle in the file.
void CheckCycles(FormationIssues& f, const std::map<int, std::size_t>& index_of,
                 const std::vector<bool>& leader_ok) {
  const std::vector<VehicleSpec>& vehicles = f.vehicles;
  std::set<std::size_t> reported;
  for (std::size_t start = 0; start < vehicles.size(); ++start) {
    std::vector<std::size_t> chain;
    std::size_t cur = start;
    while (leader_ok[cur] && std::find(chain.begin(), chain.end(), cur) == chain.end() &&
           chain.size() <= vehicles.size()) {
      chain.push_back(cur);
      cur = index_of.at(*vehicles[cur].leader);
    }
    if (!leader_ok[cur]) continue;  // reached the global leader or a broken reference
    const auto loop_begin = std::find(chain.begin(), chain.end(), cur);
    if (loop_begin == chain.end()) continue;
    const std::vector<std::size_t> loop(loop_begin, chain.end());
    const std::size_t first = *std::min_element(loop.begin(), loop.end());
    if (first != start || reported.count(first) != 0) continue;
    reported.insert(first);
    // Print the cycle starting at its first vehicle in the file.
    std::string text = std::to_string(vehicles[first].id);
    std::size_t k = index_of.at(*vehicles[first].leader);
    for (std::size_t guard = 0; guard <= vehicles.size(); ++guard) {
      text += " -> " + std::to_string(vehicles[k].id);
      if (k == first) break;
      k = index_of.at(*vehicles[k].leader);
    }
    f.Add(f.Path(first) + ".leader",
          "leader chain forms a cycle: " + text + " (it never reaches the global leader)");
  }
}

}  // namespace

std::vector<ConfigIssue> ValidateFormation(const std::vector<VehicleSpec>& vehicles,
                                           const std::vector<std::size_t>& file_index,
                                           const std::string& file) {
  FormationIssues f{vehicles, file_index, file, {}};
  if (vehicles.empty()) {
    f.Add("vehicles", "at least one vehicle is required");
    return f.issues;
  }
  const std::map<int, std::size_t> index_of = CheckIds(f);
  CheckOneGlobalLeader(f);
  const std::vector<bool> leader_ok = CheckLeaderReferences(f, index_of);
  CheckCycles(f, index_of, leader_ok);
  return f.issues;
}

std::vector<ConfigIssue> ValidateFormation(const Scenario& scenario) {
  return ValidateFormation(scenario.vehicles, {}, scenario.source_file);
}

Formation::Formation(const Scenario& scenario) {
  auto issues = ValidateFormation(scenario);
  if (!issues.empty()) throw ConfigError(std::move(issues));

  for (const auto& v : scenario.vehicles) {
    ids_.push_back(v.id);
    Node node;
    node.leader = v.leader.value_or(0);
    node.offset_m = v.offset_m;
    nodes_.emplace(v.id, node);
    if (!v.leader) global_leader_ = v.id;
  }
  for (const auto& v : scenario.vehicles) {
    if (v.leader) nodes_.at(*v.leader).followers.push_back(v.id);
  }
  // Depth and D from the leader down (the tree is acyclic and connected once validated).
  std::vector<int> frontier{global_leader_};
  while (!frontier.empty()) {
    std::vector<int> next;
    for (const int id : frontier) {
      const Node& parent = nodes_.at(id);
      for (const int f : parent.followers) {
        Node& child = nodes_.at(f);
        child.depth = parent.depth + 1;
        child.D = parent.D + child.offset_m;
        next.push_back(f);
      }
    }
    frontier = std::move(next);
  }
}

const Formation::Node& Formation::At(int id) const {
  const auto it = nodes_.find(id);
  if (it == nodes_.end()) {
    throw std::out_of_range("Formation: unknown vehicle id " + std::to_string(id));
  }
  return it->second;
}

std::vector<int> Formation::TopologicalOrder() const {
  std::vector<int> order = ids_;
  std::stable_sort(order.begin(), order.end(),
                   [this](int a, int b) { return At(a).depth < At(b).depth; });
  return order;
}

Vec3 Formation::OffsetToGlobalLeader(int id) const { return At(id).D; }

int Formation::LeaderOf(int id) const { return At(id).leader; }

std::vector<int> Formation::FollowersOf(int id) const { return At(id).followers; }

int Formation::Depth(int id) const { return At(id).depth; }

}  // namespace auvsim
