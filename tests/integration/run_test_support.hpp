// Shared helpers of the tests that drive the `auvsim` front end as a child process.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "common/config/config.hpp"
#include "common/engine/engine.hpp"
#include "common/experiments/metrics.hpp"

namespace auvsim::test {

/// The option of a time-scaled run judged on its numbers: it needs its deadlines, and
/// DDS-Security costs up to twice the CPU (docs/benchmarks.md "DDS-Security's cost"), so it goes
/// without; run_security_test covers security (and that it computes the same metrics).
inline constexpr char kTimeScaledInsecure[] = "--insecure";

/// A run directory under the temp dir, unique to this test process, removed if it exists.
inline std::filesystem::path FreshRunDir(const std::string& name) {
  const std::filesystem::path d =
      std::filesystem::temp_directory_path() / ("auvsim_" + name + "_" + std::to_string(getpid()));
  std::filesystem::remove_all(d);
  return d;
}

/// Starts `auvsim ARGS...` in the background, stdout and stderr to `out_file`; returns its pid.
inline pid_t StartAuvsim(const std::vector<std::string>& args, const std::string& out_file) {
  const pid_t pid = fork();
  if (pid == 0) {
    if (std::freopen(out_file.c_str(), "w", stdout) == nullptr) _exit(126);
    dup2(fileno(stdout), STDERR_FILENO);
    std::vector<char*> argv;
    static const std::string exe = AUVSIM_BIN_DIR "/auvsim";
    argv.push_back(const_cast<char*>(exe.c_str()));
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

/// Waits for a child; its exit status, or 128 + the signal that ended it.
inline int WaitExit(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

/// `auvsim scenario scale AGENTS` at 10 Hz exchange and 2 Hz truth for `duration_s`, written to
/// DIR.yaml (its output to DIR.gen); returns the exit status.
inline int WriteScaleScenario(const std::filesystem::path& dir, int agents, int duration_s) {
  return WaitExit(
      StartAuvsim({"scenario", "scale", std::to_string(agents), "--exchange-hz", "10", "--truth-hz",
                   "2", "--duration", std::to_string(duration_s), "--out", dir.string() + ".yaml"},
                  dir.string() + ".gen"));
}

/// Removes what a run test made under `dir`'s name: the run directory, DIR.yaml, DIR.out and
/// DIR.gen.
inline void RemoveRunFiles(const std::filesystem::path& dir) {
  std::filesystem::remove_all(dir);
  for (const char* ext : {".yaml", ".out", ".gen"}) std::filesystem::remove(dir.string() + ext);
}

/// The pids whose parent is `parent` (from /proc/<pid>/stat).
inline std::vector<pid_t> ChildrenOf(pid_t parent) {
  std::vector<pid_t> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/proc", ec)) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream f(e.path() / "stat");
    std::string stat((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    const auto close = stat.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream rest(stat.substr(close + 2));
    char state = 0;
    pid_t ppid = 0;
    rest >> state >> ppid;
    if (ppid == parent) out.push_back(static_cast<pid_t>(std::stol(name)));
  }
  return out;
}

/// The whole content of a file (empty if it cannot be read).
inline std::string Slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

/// Pair RMS per follower as a run's summary.json reports it, in vehicle order.
inline std::vector<double> PairRms(const nlohmann::json& summary) {
  std::vector<double> out;
  for (const auto& v : summary["vehicles"]) {
    if (v.contains("pair_error")) out.push_back(v["pair_error"]["rms_m"].get<double>());
  }
  return out;
}

/// The in-process reference of a distributed run of `scenario` for `duration` s: the engine,
/// sampled at the scenario's rate through ideal links, its metrics over the transient the
/// launcher uses (the scenario's, or 30 % of a run too short for it).
inline std::vector<double> ReferencePairRms(const std::string& scenario, double duration) {
  auvsim::Scenario sc = auvsim::LoadScenario(scenario);
  sc.duration_s = duration;
  sc.communication.mode = auvsim::CommunicationSpec::Mode::kSampled;
  if (sc.metrics.transient_s >= duration) sc.metrics.transient_s = 0.3 * duration;
  const auvsim::RunRecord rec = auvsim::Engine(sc).Run();
  const auvsim::RunMetrics m = auvsim::ComputeMetrics(sc, rec);
  std::vector<double> out;
  for (const auto& v : m.vehicles) {
    if (v.leader) out.push_back(v.tracking.rms);
  }
  return out;
}

/// Runs `auvsim run SCENARIO --profile PROFILE` for `duration_s` sim seconds at time scale 5
/// (kTimeScaledInsecure) with the per-sample event log, into `dir`; its output goes to
/// DIR.out (removed after a pass). Asserts that it exits 0 (call it in ASSERT_NO_FATAL_FAILURE).
inline void RunWithEventLog(const std::filesystem::path& dir, const std::string& scenario,
                            const std::string& profile, double duration_s) {
  const std::string out = dir.string() + ".out";
  const pid_t pid = StartAuvsim(
      {"run", scenario, "--profile", profile, "--time-scale", "5", "--duration",
       std::to_string(duration_s), "--event-log", "-q", "--out", dir.string(), kTimeScaledInsecure},
      out);
  const int rc = WaitExit(pid);
  ASSERT_EQ(rc, 0) << Slurp(out);
  std::filesystem::remove(out);
}

}  // namespace auvsim::test
