// `auvsim sweep SCENARIO --medium P1,P2 [--vehicles N,...] [--slot-s S,...]`: the paper's
// formation on shared acoustic media (common/experiments/medium_sweep.hpp), hold and predict side
// by side; writes sweep_medium.csv and sweep_medium_table.txt (a Markdown table) and prints the
// table. The runs are tasks as the sweep's (tools/task_runner.hpp): local or --cluster, --resume.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "common/channel/link_schedule.hpp"
#include "common/config/config.hpp"
#include "common/experiments/medium_sweep.hpp"
#include "common/experiments/run_output.hpp"
#include "common/experiments/sweep.hpp"
#include "launcher/programs.hpp"
#include "tools/sweep_command.hpp"
#include "tools/sweep_tasks.hpp"
#include "tools/task_runner.hpp"

namespace auvsim::cli {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> SplitList(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

template <class T>
std::vector<T> Numbers(const std::string& text, const std::string& option, T min_value) {
  std::vector<T> out;
  for (const std::string& s : SplitList(text)) {
    std::size_t used = 0;
    double x = 0.0;
    try {
      x = std::stod(s, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != s.size() || !(x >= static_cast<double>(min_value))) {
      throw sweep::SweepError(option, "expected numbers >= " + std::to_string(min_value) +
                                          " separated by commas, got '" + s + "'");
    }
    out.push_back(static_cast<T>(x));
  }
  return out;
}

medium_sweep::Spec MakeMediumSpec(const SweepOptions& o) {
  medium_sweep::Spec spec;
  spec.profiles = SplitList(o.medium);
  if (spec.profiles.empty()) throw sweep::SweepError("--medium", "no profile given");
  spec.vehicles = Numbers<int>(o.vehicles, "--vehicles", 2);
  spec.slot_s = Numbers<double>(o.slot_s, "--slot-s", 1e-6);
  spec.policies = sweep::ParsePolicies(o.policy);
  if (o.seeds < 1) throw sweep::SweepError("--seeds", "must be >= 1");
  spec.seeds = o.seeds;
  spec.duration_s = o.duration_s;
  return spec;
}

void Write(const fs::path& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
  f.close();
  if (!f) throw std::runtime_error("cannot write " + path.string());
}

}  // namespace

int RunMediumSweepCommand(const SweepOptions& o) {
  Scenario base;
  medium_sweep::Spec spec;
  std::vector<medium_sweep::Case> cases;
  std::vector<channel::LinkProfile> profiles;
  try {
    base = LoadScenario(o.scenario);
    spec = MakeMediumSpec(o);
    const auto dirs = ProfileSearchDirs(o.scenario);
    for (const std::string& ref : spec.profiles) {
      profiles.push_back(LoadProfileRef(ref, dirs));
      if (!profiles.back().medium.present) {
        throw sweep::SweepError("--medium", "profile '" + ref + "' has no medium block");
      }
    }
    cases = medium_sweep::BuildCases(spec, base, profiles);
  } catch (const std::exception& e) {  // ConfigError, ProfileError, SweepError
    std::cerr << "auvsim sweep: " << e.what() << '\n';
    return kExitBadInput;
  }
  std::string dir = o.out;
  if (dir.empty()) {
    Scenario named = base;
    named.name = "sweep-medium-" + base.name;
    dir = DefaultRunDirectory(named);
  }
  const tasks::TaskSet set = tasks::MediumTasks(base, spec, profiles, cases);
  std::vector<medium_sweep::Result> results(cases.size());
  std::vector<std::string> errors(cases.size());
  double wall = 0.0;
  {
    std::unique_ptr<RunStore> store;
    const int rc = OpenRunStore("auvsim sweep", o, dir, set, store);
    if (rc >= 0) return rc;
    if (!o.quiet) {
      std::fprintf(stderr, "medium sweep: %zu runs %s\n", cases.size(), RunnerText(o).c_str());
    }
    try {
      wall = RunPending(set, *store, Runner(o, "medium sweep"), [&](std::size_t i) {
        return tasks::MediumRecord(base, cases[i], spec.duration_s);
      });
      for (std::size_t i = 0; i < cases.size(); ++i) {
        results[i] = tasks::MediumResult(store->Record(i), cases[i], &errors[i]);
      }
    } catch (const std::exception& e) {  // ClusterError, StoreError, TaskError (a record)
      return ReportRunError("auvsim sweep", e, *store);
    }
  }
  for (std::size_t i = 0; i < errors.size(); ++i) {
    if (errors[i].empty()) continue;
    std::cerr << "auvsim sweep: " << cases[i].profile_name << ", " << cases[i].vehicles
              << " vehicles: " << errors[i] << '\n';
    return kExitBadInput;
  }
  const std::string table = medium_sweep::MarkdownTable(results);
  try {
    fs::create_directories(dir);
    Write(fs::path(dir) / "sweep_medium.csv", medium_sweep::Csv(results));
    Write(fs::path(dir) / "sweep_medium_table.txt", table);
  } catch (const std::exception& e) {
    std::cerr << "auvsim sweep: " << e.what() << '\n';
    return kExitRunFailed;
  }
  std::printf("sweep directory: %s\n%zu runs in %.1f s wall\n%s", dir.c_str(), results.size(), wall,
              table.c_str());
  return kExitOk;
}

}  // namespace auvsim::cli
