// `auvsim design`: see design_command.hpp and common/experiments/design_search.hpp.
#include "tools/design_command.hpp"

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>

#include "common/channel/formation_medium.hpp"
#include "common/channel/link_profile.hpp"
#include "common/channel/link_schedule.hpp"
#include "common/config/config.hpp"
#include "common/experiments/design_search.hpp"
#include "common/model/leader_input.hpp"
#include "launcher/programs.hpp"
#include "tools/run_store.hpp"
#include "tools/sweep_command.hpp"
#include "tools/sweep_tasks.hpp"
#include "tools/task_runner.hpp"

namespace auvsim::cli {
namespace {

namespace fs = std::filesystem;
using design::Design;
using design::Point;

std::atomic<bool> g_interrupted{false};
extern "C" void OnInterrupt(int /*signal*/) { g_interrupted.store(true); }

std::vector<std::string> Split(const std::string& text) {
  std::vector<std::string> out;
  std::size_t begin = 0;
  for (std::size_t i = 0; i <= text.size(); ++i) {
    if (i != text.size() && text[i] != ',') continue;
    if (i > begin) out.push_back(text.substr(begin, i - begin));
    begin = i + 1;
  }
  return out;
}

[[noreturn]] void Bad(const std::string& option, const std::string& what) {
  throw std::invalid_argument(option + ": " + what);
}

int ToInt(const std::string& s, const std::string& option) {
  try {
    std::size_t used = 0;
    const int v = std::stoi(s, &used);
    if (used == s.size()) return v;
  } catch (const std::exception&) {
  }
  Bad(option, "'" + s + "' is not an integer");
}

/// "2-24" (every size), "2,4,8", or both ("2-6,12").
std::vector<int> ParseSizes(const std::string& text) {
  std::set<int> out;
  for (const std::string& item : Split(text)) {
    const auto dash = item.find('-');
    const int a = ToInt(item.substr(0, dash), "--vehicles");
    const int b = dash == std::string::npos ? a : ToInt(item.substr(dash + 1), "--vehicles");
    if (a < 2 || b < a || b > 200) Bad("--vehicles", "sizes must be in 2..200, got '" + item + "'");
    for (int n = a; n <= b; ++n) out.insert(n);
  }
  if (out.empty()) Bad("--vehicles", "no fleet size given");
  return {out.begin(), out.end()};
}

std::vector<bool> ParseBoth(const std::string& text, const std::string& option,
                            const std::string& off, const std::string& on) {
  std::vector<bool> out;
  for (const std::string& s : Split(text)) {
    if (s != off && s != on) Bad(option, "'" + s + "': expected " + off + " or " + on);
    out.push_back(s == on);
  }
  if (out.empty()) Bad(option, "nothing given");
  return out;
}

std::vector<Design> ParseDesigns(const DesignOptions& o) {
  std::vector<int> branchings;
  for (const std::string& t : Split(o.topologies)) {
    if (t == "chain") {
      branchings.push_back(1);
    } else if (t == "star") {
      branchings.push_back(0);
    } else if (t.rfind("tree", 0) == 0 && t.size() > 4) {
      const int b = ToInt(t.substr(4), "--topologies");
      if (b < 2) Bad("--topologies", "a tree needs a branching >= 2, got '" + t + "'");
      branchings.push_back(b);
    } else {
      Bad("--topologies", "'" + t + "': expected chain, star or tree<b>");
    }
  }
  std::vector<LeaderInputPolicy> estimators;
  for (const std::string& e : Split(o.estimators)) {
    const auto p = ParseLeaderInputPolicy(e);
    if (!p) Bad("--estimators", "'" + e + "': expected " + LeaderInputPolicyList());
    estimators.push_back(*p);
  }
  if (branchings.empty() || estimators.empty()) Bad("--topologies/--estimators", "empty");
  return design::Designs(branchings, ParseBoth(o.transmitters, "--transmitters", "all", "listened"),
                         ParseBoth(o.schedules, "--schedules", "order", "formation"),
                         ParseBoth(o.encodings, "--encodings", "fixed", "compact"), estimators);
}

struct Search {
  Scenario base;
  std::vector<std::string> modem_names;
  std::vector<channel::LinkProfile> modems;
  std::vector<Design> designs;
  std::vector<int> sizes;
  int seeds = 3;
};

Point RunPoint(const Search& s, std::size_t m, const Design& d, int n) {
  return tasks::RunDesignPoint(s.base, s.modem_names[m], s.modems[m], d, n, s.seeds);
}

std::vector<Point> LoadDone(const fs::path& csv) {
  std::vector<Point> out;
  std::ifstream in(csv);
  std::string line;
  while (std::getline(in, line)) {
    Point p;
    if (design::ParsePointCsv(line, &p)) out.push_back(p);
  }
  return out;
}

}  // namespace

void AddDesignCommand(CLI::App& app, DesignOptions& o) {
  CLI::App* c = app.add_subcommand(
      "design",
      "Search the communication design (topology, transmit set, TDMA schedule, encoding, "
      "estimator) for the largest fleet that holds on each modem (in-process)");
  c->add_option("scenario", o.scenario, "Base scenario: vehicle, mission, duration, metrics")
      ->required();
  c->add_option("--vehicles", o.vehicles, "Fleet sizes, e.g. 2-24 or 2,4,8 (default 2-24)");
  c->add_option("--modem", o.modems, "Shared-medium profiles, comma-separated")->required();
  c->add_option("--topologies", o.topologies,
                "chain, star, tree<b> (default chain,tree2,tree3,star)");
  c->add_option("--transmitters", o.transmitters, "all, listened (default both)");
  c->add_option("--schedules", o.schedules, "order, formation (TDMA; default both)");
  c->add_option("--encodings", o.encodings, "fixed, compact (default both)");
  c->add_option("--estimators", o.estimators,
                "Leader estimators: hold, predict, alpha_beta, turn_rate (default "
                "predict,alpha_beta)");
  c->add_option("--seeds", o.seeds, "Seeds per point; a point holds when every seed does")
      ->check(CLI::Range(1, 100));
  c->add_option("--jobs", o.jobs, "Worker threads (default 2)")->check(CLI::Range(1, 64));
  AddClusterOptions(*c, o.runner);
  c->add_option("--out", o.out,
                "Output directory (default runs/design_<scenario>); kept "
                "points there are not run again");
  c->add_flag("!--no-plot", o.plot, "Do not draw frontier.png");
  c->add_flag("-q,--quiet", o.quiet, "No progress line");
}

namespace {

struct Progress {
  std::mutex mutex;
  double total = 0.0;  // vehicle-seconds of every point that may run
  double done = 0.0;   // of the points run, kept, or no longer needed
  double ran = 0.0;    // of the points run here
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  bool quiet = false;
  void Add(double work, bool run, const std::string& what) {
    done += work;
    if (run) ran += work;
    if (quiet) return;
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double eta = ran > 0.0 ? wall / ran * std::max(0.0, total - done) : 0.0;
    std::fprintf(stderr, "\rdesign: %5.1f %% of the bound, %.0f s, ETA <= %.0f s  %-60.60s",
                 100.0 * done / std::max(total, 1.0), wall, eta, what.c_str());
  }
};

double Work(const Search& s, int n) { return static_cast<double>(n) * s.seeds; }

/// One (modem, design): the sizes in order until one does not hold.
void WalkUnit(const Search& s, std::size_t m, const Design& d,
              const std::map<std::string, Point>& done, std::ofstream& csv, Progress& progress,
              std::vector<Point>& out) {
  const std::string prefix = s.modem_names[m] + "," + d.Name() + ",";
  for (std::size_t k = 0; k < s.sizes.size(); ++k) {
    if (g_interrupted.load()) return;
    const int n = s.sizes[k];
    const auto it = done.find(prefix + std::to_string(n));
    const bool kept = it != done.end();
    const Point p = kept ? it->second : RunPoint(s, m, d, n);
    const std::lock_guard<std::mutex> lock(progress.mutex);
    if (!kept) {
      csv << design::PointCsv(p) << '\n';
      csv.flush();
    }
    out.push_back(p);
    progress.Add(Work(s, n), !kept, p.modem + " " + p.design + " N=" + std::to_string(n));
    if (!p.holds()) {  // the larger sizes are not needed
      for (std::size_t j = k + 1; j < s.sizes.size(); ++j)
        progress.Add(Work(s, s.sizes[j]), false, "");
      return;
    }
  }
}

std::string Stem(const Point& p) {
  std::string s = p.modem + "_" + std::to_string(p.vehicles) + "_" + p.design;
  std::replace(s.begin(), s.end(), '+', '_');
  return s;
}

/// Each frontier design as a scenario and its profile, next to each other (runs as is).
void WriteFrontierScenarios(const Search& s, const std::vector<design::Frontier>& fs,
                            const fs::path& dir) {
  fs::create_directories(dir);
  for (std::size_t m = 0; m < fs.size(); ++m) {
    for (const Point& p : fs[m].designs) {
      for (const Design& d : s.designs) {
        if (d.Name() != p.design) continue;
        Scenario sc = design::MakeDesignScenario(s.base, p.vehicles, d, 0);
        const channel::LinkProfile prof = design::MakeDesignProfile(s.modems[m], sc, d);
        const std::string stem = Stem(p);
        sc.name = stem;
        sc.communication.link_profile = stem + ".profile.yaml";
        std::ofstream(dir / (stem + ".profile.yaml")) << channel::LinkProfileToYaml(prof);
        std::ofstream(dir / (stem + ".yaml")) << DumpScenario(sc);
      }
    }
  }
}

nlohmann::json FrontierJson(const std::vector<design::Frontier>& fs, double cpu_s, double wall_s) {
  nlohmann::json j;
  j["criterion"] =
      "every seed holds: not diverged, worst pair error max after the transient < "
      "metrics.hold_limit_m; a design's size counts if it held at every smaller size";
  j["cpu_s"] = cpu_s;
  j["wall_s"] = wall_s;
  for (const design::Frontier& f : fs) {
    nlohmann::json jf{
        {"modem", f.modem}, {"largest", f.largest}, {"designs", nlohmann::json::array()}};
    for (const Point& p : f.designs) {
      jf["designs"].push_back({{"design", p.design},
                               {"vehicles", p.vehicles},
                               {"update_interval_s", p.update_interval_s},
                               {"worst_pair_max_m", p.worst_pair_max_m},
                               {"airtime_share", p.airtime_share},
                               {"cycle_s", p.cycle_s},
                               {"payload_bits", p.payload_bits}});
    }
    j["modems"].push_back(jf);
  }
  return j;
}

void WriteResults(const Search& s, const fs::path& dir, double wall_s, bool plot, bool quiet) {
  const std::vector<Point> points = LoadDone(dir / "points.csv");
  const std::vector<design::Frontier> fs = design::ComputeFrontier(points, s.modem_names);
  double cpu = 0.0;
  for (const Point& p : points) cpu += p.cpu_s;
  std::ofstream(dir / "frontier.json") << FrontierJson(fs, cpu, wall_s).dump(2) << '\n';
  std::ofstream csv(dir / "frontier.csv");
  csv << design::PointCsvHeader() << '\n';
  for (const design::Frontier& f : fs) {
    for (const Point& p : f.designs) csv << design::PointCsv(p) << '\n';
  }
  const std::string table = design::FrontierMarkdown(fs);
  std::ofstream(dir / "frontier.md") << table;
  WriteFrontierScenarios(s, fs, dir / "frontier");
  std::printf("%s", table.c_str());
  std::printf("%zu points, CPU %.1f s (every point kept in %s), wall %.1f s this time\n",
              points.size(), cpu, (dir / "points.csv").c_str(), wall_s);
  if (plot && RunPythonTool("auvsim_py/plot_design.py", {dir.string()}, quiet) != 0) {
    std::cerr << "auvsim design: plotting failed (plot_design.py)\n";
  }
}

Search LoadSearch(const DesignOptions& o) {
  Search s;
  s.base = LoadScenario(o.scenario);
  s.sizes = ParseSizes(o.vehicles);
  s.designs = ParseDesigns(o);
  s.seeds = o.seeds;
  s.modem_names = Split(o.modems);
  if (s.modem_names.empty()) Bad("--modem", "no profile given");
  const auto dirs = ProfileSearchDirs(o.scenario);
  for (const std::string& ref : s.modem_names) {
    s.modems.push_back(LoadProfileRef(ref, dirs));
    if (!s.modems.back().medium.present) Bad("--modem", "profile '" + ref + "' has no medium");
  }
  for (std::string& n : s.modem_names) n = fs::path(n).stem().string();
  return s;
}

/// The cluster: the walks in rounds, each round the next size of every walk still going (a
/// walk stops at its first failure, as in WalkUnit). Throws ClusterError.
void RunOnCluster(const DesignOptions& o, const Search& s, const fs::path& dir,
                  const std::map<std::string, Point>& done, std::ofstream& csv,
                  Progress& progress) {
  struct Walk {
    std::size_t m = 0;
    const Design* d = nullptr;
    std::size_t k = 0;  // the next size
    bool going = true;
  };
  std::vector<Walk> walks;
  for (std::size_t u = 0; u < s.designs.size() * s.modems.size(); ++u) {
    walks.push_back({u / s.designs.size(), &s.designs[u % s.designs.size()]});
  }
  // A point of a walk, run or kept: the walk goes on or stops there.
  const auto take = [&](Walk& w, const Point& p, bool ran) {
    progress.Add(Work(s, p.vehicles), ran,
                 p.modem + " " + p.design + " N=" + std::to_string(p.vehicles));
    ++w.k;
    if (p.holds()) return;
    w.going = false;
    for (std::size_t j = w.k; j < s.sizes.size(); ++j) progress.Add(Work(s, s.sizes[j]), false, "");
  };
  tasks::TaskSet set;
  set.kind = tasks::Kind::kDesign;
  set.common = tasks::DesignCommon(s.base, s.seeds, s.modem_names, s.modems);
  RunnerOptions r = o.runner;
  r.jobs = o.jobs;
  r.quiet = true;  // the search's own progress line (Progress)
  for (;;) {
    std::vector<Walk*> round;
    set.runs.clear();
    for (Walk& w : walks) {
      while (w.going && w.k < s.sizes.size()) {
        const auto it =
            done.find(s.modem_names[w.m] + "," + w.d->Name() + "," + std::to_string(s.sizes[w.k]));
        if (it == done.end()) break;
        take(w, it->second, false);
      }
      if (!w.going || w.k >= s.sizes.size()) continue;
      round.push_back(&w);
      set.runs.push_back(tasks::DesignRun(s.modem_names[w.m], *w.d, s.sizes[w.k]));
    }
    if (round.empty() || g_interrupted.load()) return;
    std::vector<std::size_t> indices(round.size());
    for (std::size_t i = 0; i < indices.size(); ++i) indices[i] = i;
    RunTasks(
        set, indices, r, {},
        [&](std::size_t i, const tasks::json& record) {
          const Point p = tasks::DesignResult(record);
          const std::lock_guard<std::mutex> lock(progress.mutex);
          csv << record["point"].get<std::string>() << '\n';
          csv.flush();
          take(*round[i], p, true);
        },
        dir, indices.size(), 0);
  }
}

/// DIR/search.json: the build, the scenario and seeds, and each modem's profile the points of
/// DIR/points.csv are of. Another search's directory is refused (StoreError); a new modem is
/// added. A directory of points without it (an earlier version) is taken as it is.
void CheckSearchDirectory(const Search& s, const fs::path& dir) {
  nlohmann::json mine = {
      {"version", VersionString()},
      {"scenario_seeds", HashText(tasks::DesignCommon(s.base, s.seeds, {}, {}).dump())},
      {"modems", nlohmann::json::object()}};
  for (std::size_t m = 0; m < s.modems.size(); ++m) {
    mine["modems"][s.modem_names[m]] = HashText(channel::LinkProfileToYaml(s.modems[m]));
  }
  const fs::path path = dir / "search.json";
  std::ifstream in(path);
  if (in) {
    const nlohmann::json file = nlohmann::json::parse(in, nullptr, false);
    std::string why;
    if (file.is_discarded() || !file.is_object()) {
      why = "it is not a search's description";
    } else if (file.value("version", "") != mine["version"]) {
      why = "its points were made by '" + file.value("version", "") + "', this is '" +
            VersionString() + "'";
    } else if (file.value("scenario_seeds", "") != mine["scenario_seeds"]) {
      why = "its points are of another base scenario or another --seeds";
    } else {
      const nlohmann::json kept = file.contains("modems") && file["modems"].is_object()
                                      ? file["modems"]
                                      : nlohmann::json::object();
      for (auto& [name, hash] : mine["modems"].items()) {
        if (kept.contains(name) && kept[name] != hash) {
          why = "its modem '" + name + "' is another profile";
        }
      }
      for (auto& [name, hash] : kept.items()) mine["modems"][name] = hash;
    }
    if (!why.empty()) {
      throw StoreError(path.string() + ": " + why + "; use another --out");
    }
  }
  std::ofstream(path) << mine.dump(2) << '\n';
}

}  // namespace

int RunDesignCommand(const DesignOptions& o) {
  Search s;
  try {
    s = LoadSearch(o);
  } catch (const std::exception& e) {  // ConfigError, ProfileError, invalid_argument
    std::cerr << "auvsim design: " << e.what() << '\n';
    return kExitBadInput;
  }
  const fs::path dir =
      o.out.empty() ? fs::path("runs") / ("design_" + s.base.name) : fs::path(o.out);
  fs::create_directories(dir);
  try {
    if (!o.runner.cluster.empty()) CheckSchedulerAddress(o.runner.cluster);
    CheckSearchDirectory(s, dir);
  } catch (const std::exception& e) {  // ClusterError, StoreError
    std::cerr << "auvsim design: " << e.what() << '\n';
    return kExitBadInput;
  }
  const fs::path csv_path = dir / "points.csv";
  std::map<std::string, Point> done;
  for (const Point& p : LoadDone(csv_path)) {
    done[p.modem + "," + p.design + "," + std::to_string(p.vehicles)] = p;
  }
  const bool fresh = !fs::exists(csv_path);
  std::ofstream csv(csv_path, std::ios::app);
  if (fresh) csv << design::PointCsvHeader() << '\n';
  Progress progress;
  progress.quiet = o.quiet;
  for (int n : s.sizes)
    progress.total += Work(s, n) * static_cast<double>(s.designs.size() * s.modems.size());
  std::vector<std::vector<Point>> out(s.designs.size() * s.modems.size());
  g_interrupted.store(false);
  std::signal(SIGINT, OnInterrupt);
  std::signal(SIGTERM, OnInterrupt);
  int cluster_status = kExitOk;
  if (o.runner.cluster.empty()) {
    ParallelFor(out.size(), o.jobs, [&](std::size_t u) {
      WalkUnit(s, u / s.designs.size(), s.designs[u % s.designs.size()], done, csv, progress,
               out[u]);
    });
  } else {
    try {
      RunOnCluster(o, s, dir, done, csv, progress);
    } catch (const std::exception& e) {  // ClusterError; a record that cannot be read
      const auto* cluster = dynamic_cast<const ClusterError*>(&e);
      std::cerr << "\nauvsim design: cluster: " << e.what()
                << "\nauvsim design: what is done is in " << csv_path.string()
                << " (run the same command again to go on)\n";
      cluster_status = cluster != nullptr && cluster->bad_input() ? kExitBadInput : kExitRunFailed;
    }
  }
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  csv.close();
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - progress.t0).count();
  if (!o.quiet) std::fprintf(stderr, "\n");
  if (cluster_status != kExitOk) return cluster_status;
  WriteResults(s, dir, wall, o.plot, o.quiet);
  if (g_interrupted.load()) {
    std::cerr << "auvsim design: interrupted; what is done is in " << csv_path.string()
              << " (run the same command again to go on)\n";
    return kExitRunFailed;
  }
  return kExitOk;
}

}  // namespace auvsim::cli
