// Child processes of the launcher: spawn with logs redirected, poll for exits, signal, and
// describe how each ended. POSIX only, no DDS.
#pragma once

#include <sys/types.h>

#include <ctime>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace auvsim::cli {

struct ChildSpec {
  std::string name;               // e.g. "auv_agent[3]"
  std::vector<std::string> argv;  // argv[0]: the executable (a path, or a name on $PATH)
  std::string log_path;           // stdout+stderr go here; empty: inherit the launcher's
  bool stdout_inherit = false;    // stdout to the terminal (the monitor's status line)
  // Several hosts: the host it runs on, and where in argv the program itself is (after the
  // host's command prefix, e.g. `ip netns exec h1` or `ssh user@host`); 0: no prefix.
  std::string host = {};
  std::size_t program_arg = 0;
};

/// Resource use of a process, from /proc.
struct ProcStats {
  long rss_kb = 0;     // resident set (VmRSS)
  double cpu_s = 0.0;  // user + system CPU time so far
  bool ok = false;
};
ProcStats ReadProcStats(pid_t pid);
/// The file name of the executable process `pid` runs (/proc/PID/exe), or empty.
std::string ProcExeName(pid_t pid);

struct Child {
  ChildSpec spec;
  // Sampled by the launcher while it runs.
  long rss_first_kb = 0;  // first sample after start-up
  long rss_last_kb = 0;
  long rss_max_kb = 0;
  double cpu_s = 0.0;
  double rss_first_t = 0.0, rss_last_t = 0.0;        // sim times of the first and last samples
  std::vector<std::pair<double, long>> rss_samples;  // (sim time, RSS kB), every 2 s
  // Why /proc says nothing about the program (its pid is the host's command, e.g. ssh, that
  // did not exec it); empty: the figures above are the program's.
  std::string resources_unavailable;

  /// RSS growth in kB per hour of sim time: the least-squares slope over the second half of
  /// the samples (the first half holds the warm-up: allocator pools, DDS history caches,
  /// SQLite's page cache filling up to its bound). 0 when that half spans less than 60 s.
  [[nodiscard]] double RssGrowthKbPerSimHour() const;
  pid_t pid = -1;
  bool running = false;
  int restarts = 0;
  std::optional<int> exit_code;  // exited normally
  std::optional<int> signal;     // killed by a signal
  bool expected_exit = false;    // the launcher asked it to stop, or it finished its run

  /// "exited with status 0", "killed by signal 9 (Killed)".
  [[nodiscard]] std::string Describe() const;
  [[nodiscard]] bool Failed() const;  // non-zero exit, or a signal it was not sent
};

class ProcessGroup {
 public:
  ProcessGroup() = default;
  ~ProcessGroup();  // kills whatever still runs (SIGKILL) and reaps it
  ProcessGroup(const ProcessGroup&) = delete;
  ProcessGroup& operator=(const ProcessGroup&) = delete;

  /// Starts a child; it gets SIGTERM if the launcher dies (PR_SET_PDEATHSIG). Throws
  /// std::runtime_error if fork/exec fails (exec failure is reported by the child's exit 127).
  std::size_t Spawn(const ChildSpec& spec);
  /// Starts child `index` again with the same command line.
  void Respawn(std::size_t index);

  /// Reaps exited children without blocking; returns the indices that ended now.
  std::vector<std::size_t> Poll();
  void Signal(std::size_t index, int sig);
  /// Sends `sig` to every running child for which `pred(child)` is true.
  template <typename Pred>
  void SignalIf(int sig, Pred pred) {
    for (std::size_t i = 0; i < children_.size(); ++i) {
      if (children_[i].running && pred(children_[i])) Signal(i, sig);
    }
  }
  /// Waits until every child selected by `pred` has ended or `timeout_s` passes; returns true
  /// if all ended.
  template <typename Pred>
  bool WaitFor(Pred pred, double timeout_s);

  [[nodiscard]] std::vector<Child>& children() { return children_; }
  [[nodiscard]] bool AnyRunning() const;

  /// Notes the Fast DDS shared-memory segments every running child owns (call while they run:
  /// a killed child's files can only be told apart by what it held open).
  void NoteShmSegments();
  /// Once no child runs: removes what killed children left in /dev/shm, i.e. the noted
  /// segments, the segments made since `since` (UNIX time; a child that crashed before it
  /// was noted) and the ports of DDS domains domain..domain+span-1, whose owners' locks are
  /// free (the `fastdds shm clean` rule, limited to this run's files). Returns the files
  /// removed.
  std::size_t CleanShm(int domain, int span, std::time_t since);

 private:
  std::vector<Child> children_;
  std::set<std::string> shm_segment_locks_;  // /dev/shm/fastrtps_<id>_el of the children
};

double MonotonicNow();
void SleepSeconds(double s);

template <typename Pred>
bool ProcessGroup::WaitFor(Pred pred, double timeout_s) {
  const double deadline = MonotonicNow() + timeout_s;
  for (;;) {
    Poll();
    bool any = false;
    for (const Child& c : children_) any = any || (c.running && pred(c));
    if (!any) return true;
    if (MonotonicNow() >= deadline) return false;
    SleepSeconds(0.02);
  }
}

}  // namespace auvsim::cli
