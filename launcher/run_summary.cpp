#include "launcher/run_summary.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdint>
#include <fstream>

namespace auvsim::cli {

nlohmann::json ReadStats(const std::string& dir, const Child& c) {
  std::string file = c.spec.name + "_stats.json";
  if (c.spec.name.rfind("auv_agent[", 0) == 0) {
    file = "agent_" + c.spec.name.substr(10, c.spec.name.size() - 11) + "_stats.json";
  }
  std::ifstream f(dir + "/logs/" + file);
  nlohmann::json j = nlohmann::json::object();
  try {
    if (f) f >> j;
  } catch (const std::exception&) {
    j = nlohmann::json::object();
  }
  return j.is_object() ? j : nlohmann::json::object();
}

void AddRejections(const std::string& dir, const std::vector<Child>& children,
                   nlohmann::json& summary) {
  nlohmann::json per_process = nlohmann::json::object();
  nlohmann::json total = nlohmann::json::object();
  for (const Child& c : children) {
    const nlohmann::json st = ReadStats(dir, c);
    if (const auto it = st.find("rejected_by"); it != st.end() && it->is_object()) {
      per_process[c.spec.name] = *it;
      for (const auto& [kind, n] : it->items()) {
        total[kind] = total.value(kind, std::uint64_t{0}) + n.get<std::uint64_t>();
      }
    }
    if (const auto it = st.find("diverged_at"); it != st.end() && it->is_number()) {
      summary["diverged"] = true;
      if (summary.value("failure", nlohmann::json()).is_null()) {
        summary["failure"] =
            c.spec.name + fmt::format(" diverged at t = {:.3f} s and stopped", it->get<double>());
      }
    }
  }
  summary["rejections"] = {{"total", total}, {"by_process", per_process}};
}

namespace {
/// How many agents summary.json names as the slowest.
constexpr std::size_t kSlowestShown = 5;
}  // namespace

double AddSaturation(const std::string& dir, const std::vector<Child>& children,
                     double max_miss_rate, nlohmann::json& summary) {
  struct Agent {
    std::string name;
    std::uint64_t ticks = 0, overruns = 0;
    double rate = 0.0, tick_p99_s = 0.0, wake_late_p99_s = 0.0;
  };
  std::vector<Agent> agents;
  std::uint64_t ticks = 0, overruns = 0;
  for (const Child& c : children) {
    if (c.spec.name.rfind("auv_agent[", 0) != 0) continue;
    const nlohmann::json st = ReadStats(dir, c);
    Agent a{c.spec.name, st.value("ticks", std::uint64_t{0}),
            st.value("overruns", std::uint64_t{0})};
    const std::uint64_t all = a.ticks + a.overruns;
    a.rate = all == 0 ? 0.0 : static_cast<double>(a.overruns) / static_cast<double>(all);
    a.tick_p99_s = st.value("tick_p99_s", 0.0);
    a.wake_late_p99_s = st.value("wake_late_p99_s", 0.0);
    ticks += a.ticks;
    overruns += a.overruns;
    agents.push_back(a);
  }
  std::sort(agents.begin(), agents.end(), [](const Agent& x, const Agent& y) {
    return x.rate != y.rate ? x.rate > y.rate : x.name < y.name;
  });
  nlohmann::json slowest = nlohmann::json::array();
  for (std::size_t i = 0; i < agents.size() && i < kSlowestShown; ++i) {
    const Agent& a = agents[i];
    if (a.overruns == 0) break;
    slowest.push_back({{"name", a.name},
                       {"miss_rate", a.rate},
                       {"overruns", a.overruns},
                       {"ticks", a.ticks},
                       {"tick_p99_s", a.tick_p99_s},
                       {"wake_late_p99_s", a.wake_late_p99_s}});
  }
  const double rate = ticks + overruns == 0
                          ? 0.0
                          : static_cast<double>(overruns) / static_cast<double>(ticks + overruns);
  summary["saturation"] = {
      {"miss_rate", rate},
      {"overruns", overruns},
      {"deadlines", ticks + overruns},
      {"agents_reporting", agents.size()},
      {"slowest", slowest},
      {"max_miss_rate", max_miss_rate < 0.0 ? nlohmann::json() : nlohmann::json(max_miss_rate)},
      {"exceeded", max_miss_rate >= 0.0 && rate > max_miss_rate}};
  return rate;
}

nlohmann::json ProcessesJson(const std::vector<Child>& children) {
  nlohmann::json procs = nlohmann::json::array();
  for (const Child& c : children) {
    nlohmann::json p = {{"name", c.spec.name},
                        {"status", c.Describe()},
                        {"failed", c.Failed()},
                        {"restarts", c.restarts}};
    if (!c.spec.host.empty()) p["host"] = c.spec.host;
    if (!c.resources_unavailable.empty() && c.rss_max_kb == 0) {
      // What /proc says of that pid is the host's command (ssh), not the program: no figures.
      p["cpu_s"] = nullptr;
      p["rss_kb"] = nullptr;
      p["resources"] = "unavailable: " + c.resources_unavailable;
    } else {
      p["cpu_s"] = c.cpu_s;
      p["rss_kb"] = {{"first", c.rss_first_kb},
                     {"last", c.rss_last_kb},
                     {"max", c.rss_max_kb},
                     {"first_t", c.rss_first_t},
                     {"last_t", c.rss_last_t},
                     {"growth_kb_per_sim_hour", c.RssGrowthKbPerSimHour()},
                     {"growth_method", "least-squares slope over the second half of the run"}};
    }
    procs.push_back(p);
  }
  return procs;
}

}  // namespace auvsim::cli
