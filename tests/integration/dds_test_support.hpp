// Shared helpers of the DDS integration tests: a private domain per test process, the
// shared-memory-only profile, polling with a deadline.
#pragma once

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "idl/bridge/participant.hpp"

extern char** environ;

namespace auvsim::test {

/// A domain id private to this process (tests run concurrently in separate processes).
/// 20..199: well below 232, where Fast DDS's port numbers run out.
inline int PrivateDomain() { return 20 + static_cast<int>(getpid() % 180); }

/// Points Fast DDS at the shared-memory-only profile (before any participant exists).
inline void UseShmOnlyProfile() {
  const std::string path = std::string(AUVSIM_SOURCE_DIR) + "/deploy/fastdds/shm_only.xml";
  setenv("FASTRTPS_DEFAULT_PROFILES_FILE", path.c_str(), 1);
}

inline dds::ParticipantOptions TestParticipant(const std::string& name) {
  dds::ParticipantOptions o;
  o.domain = PrivateDomain();
  o.name = name;
  o.transport = dds::Transport::kSharedMemory;  // and the profile is shm-only as well
  return o;
}

/// Polls `done` every 5 ms until it holds or `timeout` passes. Returns its last value.
inline bool WaitFor(const std::function<bool()>& done, std::chrono::duration<double> timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) return done();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

/// The /dev/shm files a process has mapped or open.
inline std::set<std::string> ShmFilesOf(const std::string& proc) {
  std::set<std::string> files;
  std::ifstream maps("/proc/" + proc + "/maps");
  for (std::string line; std::getline(maps, line);) {
    const auto at = line.find("/dev/shm/");
    if (at == std::string::npos) continue;
    std::string path = line.substr(at);
    if (const auto del = path.find(" (deleted)"); del != std::string::npos) path.resize(del);
    files.insert(path);
  }
  std::error_code ec;
  for (const auto& fd : std::filesystem::directory_iterator("/proc/" + proc + "/fd", ec)) {
    const auto target = std::filesystem::read_symlink(fd.path(), ec);
    if (!ec && target.string().rfind("/dev/shm/", 0) == 0) files.insert(target.string());
  }
  return files;
}

/// True for the per-port files of Fast DDS's shared-memory transport (shared by every
/// participant of a domain), false for a participant's own segment.
inline bool IsShmPortFile(const std::string& path) {
  return path.find("fastrtps_port") != std::string::npos;
}

/// The shared-memory segments a process owns (it holds their "_el" lock file open; it also
/// maps other participants' segments to read from them): each segment and its lock file.
inline std::set<std::string> OwnedShmSegmentsOf(const std::string& proc) {
  std::set<std::string> owned;
  std::error_code ec;
  for (const auto& fd : std::filesystem::directory_iterator("/proc/" + proc + "/fd", ec)) {
    const std::string target = std::filesystem::read_symlink(fd.path(), ec).string();
    if (ec || target.rfind("/dev/shm/", 0) != 0 || IsShmPortFile(target)) continue;
    if (target.size() > 3 && target.compare(target.size() - 3, 3, "_el") == 0) {
      owned.insert(target);
      owned.insert(target.substr(0, target.size() - 3));
    }
  }
  return owned;
}

/// Removes the shared-memory port files (and their semaphores) of `domain`, which a killed
/// participant leaves behind. Only for a private test domain, once no participant of it is
/// left: the ports of domain d are 7400 + 250 d + [0, 250).
inline void RemoveDomainShmPortFiles(int domain) {
  const int first = 7400 + 250 * domain;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/dev/shm", ec)) {
    const std::string name = e.path().filename().string();
    const auto at = name.find("fastrtps_port");
    if (at == std::string::npos) continue;
    const int port = std::atoi(name.c_str() + at + 13);
    if (port >= first && port < first + 250) std::filesystem::remove(e.path(), ec);
  }
}

/// A child process started by the test (killed in the destructor if still running).
class Child {
 public:
  explicit Child(const std::vector<std::string>& args) {
    std::vector<char*> argv;
    argv.reserve(args.size() + 1);
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    if (posix_spawn(&pid_, argv[0], nullptr, nullptr, argv.data(), environ) != 0) pid_ = -1;
  }
  ~Child() {
    if (pid_ > 0 && !exited_) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  [[nodiscard]] pid_t pid() const { return pid_; }
  [[nodiscard]] bool running() {
    if (exited_) return false;
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      exited_ = true;
      status_ = status;
    }
    return !exited_;
  }
  /// Waits for the exit; returns the wait status, or -1 on timeout.
  int Wait(std::chrono::duration<double> timeout) {
    WaitFor([&] { return !running(); }, timeout);
    return exited_ ? status_ : -1;
  }

 private:
  pid_t pid_ = -1;
  bool exited_ = false;
  int status_ = 0;
};

}  // namespace auvsim::test
