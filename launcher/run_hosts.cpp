// The hosts file, on the project's strict YAML reader (common/base/yaml_reader.hpp).
#include "launcher/run_hosts.hpp"

#include <arpa/inet.h>

#include <algorithm>
#include <cctype>
#include <map>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "common/base/yaml_reader.hpp"
#include "common/config/config.hpp"

namespace auvsim::cli {
namespace {

using yaml::Ctx;
using yaml::MapView;
using yaml::ReadBool;

bool ValidName(const std::string& s) {
  return !s.empty() && s.size() <= 64 && std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == '-' || c == '.';
  });
}

/// Where each process was first placed: process name -> (host, key path).
using Placement = std::map<std::string, std::pair<std::string, std::string>>;

/// Notes that `host` runs `process` (its key at `path`), or reports it already placed.
void Place(Ctx& ctx, Placement& placed, const std::string& process, const std::string& host,
           const std::string& path) {
  const auto [it, fresh] = placed.emplace(process, std::make_pair(host, path));
  if (fresh) return;
  ctx.AddAt(path, process + " is already on host '" + it->second.first + "' (" + it->second.second +
                      ", line " + std::to_string(yaml::LineOf(ctx.MarkOf(it->second.second))) +
                      "): every process runs on exactly one host");
}

void ReadCommand(MapView& m, RunHost& h) {
  const auto node =
      yaml::ListField(m, "command", "words (e.g. [ip, netns, exec, h1] or [ssh, user@host])");
  if (!node) return;
  const std::string path = m.Path("command");
  for (std::size_t i = 0; i < node->size(); ++i) {
    std::string w;
    if (!yaml::ReadString(m.ctx(), (*node)[i], yaml::Index(path, i), &w)) continue;
    if (w.empty()) m.ctx().Add((*node)[i].Mark(), yaml::Index(path, i), "an empty word");
    h.command.push_back(w);
  }
}

void ReadVehicles(MapView& m, RunHost& h, Placement& placed, const std::vector<int>& ids) {
  const auto node = yaml::ListField(m, "vehicles", "vehicle ids");
  if (!node) return;
  const std::string path = m.Path("vehicles");
  for (std::size_t i = 0; i < node->size(); ++i) {
    const std::string item = yaml::Index(path, i);
    m.ctx().marks.emplace(item, (*node)[i].Mark());
    int id = 0;
    if (!yaml::ReadInt(m.ctx(), (*node)[i], item, &id)) continue;
    if (std::find(ids.begin(), ids.end(), id) == ids.end()) {
      m.ctx().AddAt(item, "the scenario has no vehicle " + std::to_string(id));
      continue;
    }
    h.vehicles.push_back(id);
    Place(m.ctx(), placed, "vehicle " + std::to_string(id), h.name, item);
  }
}

std::optional<RunHost> ReadHost(Ctx& ctx, const YAML::Node& node, const std::string& path,
                                Placement& placed, const std::vector<int>& ids) {
  MapView m(ctx, node, path,
            {"name", "address", "command", "link_emulator", "formation_monitor", "vehicles"});
  if (!m.valid()) return std::nullopt;
  RunHost h;
  if (yaml::Field<std::string>(m, "name", &h.name, true) && !ValidName(h.name)) {
    ctx.AddAt(m.Path("name"), "'" + h.name + "': letters, digits, '_', '-' and '.' only");
  }
  if (yaml::Field<std::string>(m, "address", &h.address, true)) {
    in_addr a{};
    if (inet_pton(AF_INET, h.address.c_str(), &a) != 1) {
      ctx.AddAt(m.Path("address"), "'" + h.address + "' is not an IPv4 address (a.b.c.d)");
    }
  }
  ReadCommand(m, h);
  for (const auto& [key, flag] : {std::pair{"link_emulator", &h.link_emulator},
                                  std::pair{"formation_monitor", &h.formation_monitor}}) {
    if (const auto v = m.Get(key); v && ReadBool(ctx, *v, m.Path(key), flag) && *flag) {
      Place(ctx, placed, key, h.name, m.Path(key));
    }
  }
  ReadVehicles(m, h, placed, ids);
  m.Finish();
  return h;
}

/// Names and addresses unique; every vehicle, the emulator and the monitor on some host.
void CheckCover(Ctx& ctx, const std::vector<RunHost>& hosts, const Placement& placed,
                const std::vector<int>& ids) {
  std::map<std::string, std::size_t> names, addresses;
  for (std::size_t i = 0; i < hosts.size(); ++i) {
    const std::string path = yaml::Index("hosts", i);
    for (auto [seen, value, key] : {std::tuple{&names, hosts[i].name, "name"},
                                    std::tuple{&addresses, hosts[i].address, "address"}}) {
      if (value.empty()) continue;
      const auto [it, fresh] = seen->emplace(value, i);
      if (!fresh) {
        ctx.AddAt(yaml::Join(path, key), std::string(key) + " '" + value + "' is also hosts[" +
                                             std::to_string(it->second) + "]'s");
      }
    }
  }
  std::vector<std::string> missing;
  for (const char* p : {"link_emulator", "formation_monitor"}) {
    if (placed.count(p) == 0) missing.emplace_back(p);
  }
  for (const int id : ids) {
    if (placed.count("vehicle " + std::to_string(id)) == 0) {
      missing.push_back("vehicle " + std::to_string(id));
    }
  }
  if (missing.empty()) return;
  std::string list;
  for (const std::string& s : missing) list += (list.empty() ? "" : ", ") + s;
  ctx.AddAt("hosts", "on no host: " + list + " (every process of the run needs exactly one)");
}

}  // namespace

std::vector<RunHost> LoadHosts(const std::string& path, const std::vector<int>& vehicle_ids) {
  std::vector<ConfigIssue> issues;
  Ctx ctx{path, &issues, {}};
  std::vector<RunHost> hosts;
  if (const auto root = yaml::LoadFile(ctx, path)) {
    MapView m(ctx, *root, "", {"hosts"});
    if (m.valid()) {
      if (const auto list = yaml::ListField(m, "hosts", "hosts", true, true)) {
        Placement placed;
        for (std::size_t i = 0; i < list->size(); ++i) {
          const std::string item = yaml::Index("hosts", i);
          ctx.marks.emplace(item, (*list)[i].Mark());
          if (auto h = ReadHost(ctx, (*list)[i], item, placed, vehicle_ids)) hosts.push_back(*h);
        }
        if (issues.empty()) CheckCover(ctx, hosts, placed, vehicle_ids);
      }
      m.Finish();
    }
  }
  if (!issues.empty()) throw ConfigError(std::move(issues));
  return hosts;
}

}  // namespace auvsim::cli
