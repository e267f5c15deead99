// What the launcher's three files share (internal to launcher/): the signal that asks the run to
// stop, the wall clock of the epoch, atomic writes and which children are agents.
#pragma once

#include <atomic>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <string>
#include <vector>

#include "common/model/scenario.hpp"
#include "launcher/process_group.hpp"

namespace auvsim::cli::launcher_detail {

/// The signal (SIGINT, SIGTERM) that asked the run to stop; 0 while none has.
inline std::atomic<int>& StopSignal() {
  static std::atomic<int> signal{0};
  return signal;
}
inline void OnSignal(int sig) { StopSignal().store(sig); }

/// Seconds since the Unix epoch (the shared epoch is wall-clock time).
inline double UnixNow() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

/// Writes `text` to `path` through a temporary file and a rename: a reader sees all or nothing.
inline bool WriteAtomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp);
    f << text;
    if (!f) return false;
  }
  return std::rename(tmp.c_str(), path.c_str()) == 0;
}

inline std::vector<int> VehicleIds(const Scenario& sc) {
  std::vector<int> ids;
  for (const VehicleSpec& v : sc.vehicles) ids.push_back(v.id);
  return ids;
}

inline bool IsAgent(const Child& c) { return c.spec.name.rfind("auv_agent", 0) == 0; }
inline bool Any(const Child& /*c*/) { return true; }

}  // namespace auvsim::cli::launcher_detail
