// Start-up handshake with the launcher (no DDS): a process creates its ready file once its
// DDS entities exist (agents: once they have matched their peers), and waits for the epoch
// file the launcher writes when every process is ready.
#pragma once

#include <atomic>
#include <chrono>
#include <fstream>
#include <string>
#include <thread>

namespace auvsim {

inline void TouchReadyFile(const std::string& path) {
  if (!path.empty()) std::ofstream(path) << "ready\n";
}

/// Where the launcher asks a stuck agent to join again: its ready file's path + ".rejoin",
/// holding the participant id to join with (docs/design.md "DDS-Security").
inline std::string RejoinRequestPath(const std::string& ready_file) {
  return ready_file + ".rejoin";
}

/// Waits for `path` to hold a number (the epoch, UNIX s). False on stop or after timeout_s.
/// Polls every 20 ms: the launcher sets the epoch 0.5 s ahead, and hundreds of processes
/// polling faster cost the machine a core while discovery is still going on.
inline bool WaitForEpochFile(const std::string& path, const std::atomic<bool>& stop,
                             double timeout_s, double& epoch) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!stop.load() && std::chrono::steady_clock::now() < deadline) {
    std::ifstream f(path);
    if (f >> epoch) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

}  // namespace auvsim
