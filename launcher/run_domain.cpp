// The DDS domain a distributed run takes on this machine (an advisory lock file per domain id,
// so that two runs never share one), and the discovery settings that depend on the run's size.
#include "launcher/run_domain.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace auvsim::cli {

namespace {
std::string DomainLockPath(int d) {
  const char* tmp = std::getenv("TMPDIR");
  const std::string dir = (tmp != nullptr && *tmp != '\0') ? tmp : "/tmp";
  return dir + "/auvsim-domain-" + std::to_string(d) + ".lock";
}
// Lock fd of a run (its first domain's) -> every domain it holds, with that domain's lock fd.
using Held = std::vector<std::pair<int, int>>;
std::map<int, Held> g_held;

/// Locks domain `d`'s file; returns its fd, or -1 when another run holds it.
int LockDomain(int d) {
  const std::string path = DomainLockPath(d);
  const int fd = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  if (fd < 0) return -1;
  // The holder removes the file when it releases it: a lock on a file that is no longer the
  // one at the path (removed between our open and flock) does not count.
  struct stat at_path {
  }, held{};
  if (flock(fd, LOCK_EX | LOCK_NB) != 0 || fstat(fd, &held) != 0 ||
      stat(path.c_str(), &at_path) != 0 || held.st_ino != at_path.st_ino ||
      held.st_dev != at_path.st_dev) {
    close(fd);
    return -1;
  }
  return fd;
}

void Unlock(const Held& held) {
  for (const auto& [d, fd] : held) {
    unlink(DomainLockPath(d).c_str());  // while still locked: no one else holds it
    close(fd);
  }
}

/// The lowest port the kernel hands out to sockets bound to port 0 (ip_local_port_range): a
/// run's ports below it are never taken by another process's ephemeral socket.
int EphemeralLow() {
  std::ifstream f("/proc/sys/net/ipv4/ip_local_port_range");
  int low = 0;
  return (f >> low) && low > 0 ? low : 32768;
}
}  // namespace

int DomainSpan(std::size_t participants_per_host) {
  // Participant id k uses ports base + 10 + 2k and the next one; a domain's block is 250.
  const std::size_t top = 12 + 2 * (participants_per_host == 0 ? 0 : participants_per_host - 1);
  return static_cast<int>((top + 249) / 250);
}

int AcquireDomain(int requested, int& lock_fd, int span) {
  const auto try_lock = [&](int d) {
    if (d < 0 || span < 1 || d + span - 1 > 232) return false;
    Held held;
    for (int k = 0; k < span; ++k) {
      const int fd = LockDomain(d + k);
      if (fd < 0) {
        Unlock(held);  // what it had taken is given back
        return false;
      }
      held.emplace_back(d + k, fd);
    }
    lock_fd = held.front().second;
    g_held[lock_fd] = std::move(held);
    return true;
  };
  if (requested >= 0) return try_lock(requested) ? requested : -1;
  // First the domains whose ports all lie below the ephemeral range, then the others.
  const int below = (EphemeralLow() - 7400) / 250 - span;  // last d with every port below
  const int start = static_cast<int>(getpid() % 199);
  for (const bool low_ports : {true, false}) {
    for (int i = 0; i < 199; ++i) {
      const int d = 1 + (start + i) % 199;
      if ((d <= below) == low_ports && try_lock(d)) return d;
    }
  }
  return -1;
}

void ReleaseDomain(int lock_fd) {
  if (lock_fd < 0) return;
  if (const auto it = g_held.find(lock_fd); it != g_held.end()) {
    Unlock(it->second);  // lock_fd among them
    g_held.erase(it);
    return;
  }
  close(lock_fd);
}

}  // namespace auvsim::cli
