#include "launcher/process_group.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <stdexcept>

namespace auvsim::cli {

double MonotonicNow() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

void SleepSeconds(double s) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(s);
  ts.tv_nsec = static_cast<long>((s - static_cast<double>(ts.tv_sec)) * 1e9);
  while (nanosleep(&ts, &ts) == -1 && errno == EINTR) {
  }
}

ProcStats ReadProcStats(pid_t pid) {
  ProcStats st;
  char path[64];
  std::snprintf(path, sizeof path, "/proc/%d/status", static_cast<int>(pid));
  if (FILE* f = std::fopen(path, "r")) {
    char line[256];
    while (std::fgets(line, sizeof line, f) != nullptr) {
      if (std::strncmp(line, "VmRSS:", 6) == 0) st.rss_kb = std::strtol(line + 6, nullptr, 10);
    }
    std::fclose(f);
    st.ok = true;
  }
  std::snprintf(path, sizeof path, "/proc/%d/stat", static_cast<int>(pid));
  if (FILE* f = std::fopen(path, "r")) {
    char buf[1024];
    const std::size_t n = std::fread(buf, 1, sizeof buf - 1, f);
    buf[n] = '\0';
    std::fclose(f);
    // Fields after the command name (which may hold spaces) start after the last ')'.
    if (const char* p = std::strrchr(buf, ')')) {
      unsigned long utime = 0, stime = 0;
      // state ppid pgrp session tty tpgid flags minflt cminflt majflt cmajflt utime stime
      if (std::sscanf(p + 2, "%*c %*d %*d %*d %*d %*d %*u %*u %*u %*u %*u %lu %lu", &utime,
                      &stime) == 2) {
        st.cpu_s = static_cast<double>(utime + stime) / static_cast<double>(sysconf(_SC_CLK_TCK));
      }
    }
  }
  return st;
}

std::string ProcExeName(pid_t pid) {
  std::error_code ec;
  return std::filesystem::read_symlink("/proc/" + std::to_string(pid) + "/exe", ec)
      .filename()
      .string();
}

double Child::RssGrowthKbPerSimHour() const {
  if (rss_samples.size() < 4) return 0.0;
  const double t_mid = 0.5 * (rss_samples.front().first + rss_samples.back().first);
  double n = 0.0, st = 0.0, sr = 0.0, stt = 0.0, str = 0.0;
  for (const auto& [t, kb] : rss_samples) {
    if (t < t_mid) continue;
    const double r = static_cast<double>(kb);
    n += 1.0;
    st += t;
    sr += r;
    stt += t * t;
    str += t * r;
  }
  const double span = rss_samples.back().first - t_mid;
  const double den = n * stt - st * st;
  if (n < 3.0 || span < 60.0 || den <= 0.0) return 0.0;
  return (n * str - st * sr) / den * 3600.0;
}

std::string Child::Describe() const {
  if (running) return "running";
  if (signal)
    return "killed by signal " + std::to_string(*signal) + " (" + strsignal(*signal) + ")";
  if (exit_code) return "exited with status " + std::to_string(*exit_code);
  return "not started";
}

bool Child::Failed() const {
  if (running) return false;
  if (signal) return !(expected_exit && (*signal == SIGTERM || *signal == SIGINT));
  return exit_code && *exit_code != 0;
}

ProcessGroup::~ProcessGroup() {
  for (Child& c : children_) {
    if (c.running) kill(c.pid, SIGKILL);
  }
  for (Child& c : children_) {
    if (c.running) waitpid(c.pid, nullptr, 0);
  }
}

namespace {
pid_t StartProcess(const ChildSpec& spec) {
  std::vector<char*> argv;
  for (const std::string& a : spec.argv) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(std::string("fork failed: ") + std::strerror(errno));
  if (pid == 0) {
    // The child: die with the launcher, log to its file, then become the program.
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(126);
    if (!spec.log_path.empty()) {
      const int fd = open(spec.log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      if (fd >= 0) {
        if (!spec.stdout_inherit) dup2(fd, STDOUT_FILENO);
        dup2(fd, STDERR_FILENO);
        close(fd);
      }
    }
    const int devnull = open("/dev/null", O_RDONLY);
    if (devnull >= 0) dup2(devnull, STDIN_FILENO);
    signal(SIGINT, SIG_IGN);       // Ctrl-C reaches the launcher, which stops children in order
    execvp(argv[0], argv.data());  // a host's command prefix (`ip`, `ssh`) from $PATH
    _exit(127);
  }
  return pid;
}
}  // namespace

std::size_t ProcessGroup::Spawn(const ChildSpec& spec) {
  Child c;
  c.spec = spec;
  c.pid = StartProcess(spec);
  c.running = true;
  children_.push_back(c);
  return children_.size() - 1;
}

void ProcessGroup::Respawn(std::size_t index) {
  Child& c = children_.at(index);
  c.pid = StartProcess(c.spec);
  c.running = true;
  c.exit_code.reset();
  c.signal.reset();
  c.expected_exit = false;
  c.rss_samples.clear();  // a new process: its growth is measured afresh
  ++c.restarts;
}

std::vector<std::size_t> ProcessGroup::Poll() {
  std::vector<std::size_t> ended;
  for (std::size_t i = 0; i < children_.size(); ++i) {
    Child& c = children_[i];
    if (!c.running) continue;
    int status = 0;
    const pid_t r = waitpid(c.pid, &status, WNOHANG);
    if (r == c.pid) {
      c.running = false;
      if (WIFEXITED(status)) c.exit_code = WEXITSTATUS(status);
      if (WIFSIGNALED(status)) c.signal = WTERMSIG(status);
      ended.push_back(i);
    }
  }
  return ended;
}

void ProcessGroup::Signal(std::size_t index, int sig) {
  Child& c = children_.at(index);
  if (!c.running) return;
  if (sig == SIGTERM || sig == SIGINT || sig == SIGKILL) c.expected_exit = true;
  kill(c.pid, sig);
}

bool ProcessGroup::AnyRunning() const {
  for (const Child& c : children_) {
    if (c.running) return true;
  }
  return false;
}

namespace {

constexpr char kShmDir[] = "/dev/shm/";

/// True if a process holds the lock file (Fast DDS keeps an flock on a segment's or port's
/// lock file while its owner lives); false if it is free or gone.
bool LockHeld(const std::string& path) {
  const int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool held = flock(fd, LOCK_EX | LOCK_NB) != 0;
  close(fd);  // releases the lock if we took it
  return held;
}

std::size_t RemoveFiles(const std::vector<std::string>& paths) {
  std::size_t n = 0;
  for (const std::string& p : paths) {
    if (unlink(p.c_str()) == 0) ++n;
  }
  return n;
}

}  // namespace

void ProcessGroup::NoteShmSegments() {
  for (const Child& c : children_) {
    if (!c.running) continue;
    std::error_code ec;
    const std::string fd_dir = "/proc/" + std::to_string(c.pid) + "/fd";
    for (const auto& fd : std::filesystem::directory_iterator(fd_dir, ec)) {
      std::error_code ec2;
      const std::string target = std::filesystem::read_symlink(fd.path(), ec2).string();
      if (ec2 || target.rfind(std::string(kShmDir) + "fastrtps_", 0) != 0) continue;
      if (target.find("fastrtps_port") != std::string::npos) continue;  // ports: by domain
      if (target.size() > 3 && target.compare(target.size() - 3, 3, "_el") == 0) {
        shm_segment_locks_.insert(target);
      }
    }
  }
}

std::size_t ProcessGroup::CleanShm(int domain, int span, std::time_t since) {
  std::size_t removed = 0;
  // Segments of this run's children that died before they were noted: made since the run
  // began, their owner's lock free.
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(kShmDir, ec)) {
    const std::string path = e.path().string();
    const std::string name = e.path().filename().string();
    if (name.rfind("fastrtps_", 0) != 0 || name.rfind("fastrtps_port", 0) == 0) continue;
    if (name.size() < 3 || name.compare(name.size() - 3, 3, "_el") != 0) continue;
    struct stat st {};
    if (stat(path.c_str(), &st) == 0 && st.st_mtime >= since) shm_segment_locks_.insert(path);
  }
  for (const std::string& lock : shm_segment_locks_) {
    if (LockHeld(lock)) continue;
    removed += RemoveFiles({lock, lock.substr(0, lock.size() - 3)});
  }
  shm_segment_locks_.clear();
  // The ports of domain d are 7400 + 250 d + [0, 250) (RTPS well-known ports), each a segment
  // fastrtps_port<P>, its lock (_el or _sl) and its semaphore sem.fastrtps_port<P>_mutex; a run
  // of more than 120 participants on a host uses the next domains' blocks too.
  const int first = 7400 + 250 * domain;
  for (int port = first; port < first + 250 * std::max(span, 1); ++port) {
    const std::string base = std::string(kShmDir) + "fastrtps_port" + std::to_string(port);
    std::error_code ec2;
    if (!std::filesystem::exists(base, ec2)) continue;
    if (LockHeld(base + "_el") || LockHeld(base + "_sl")) continue;
    removed +=
        RemoveFiles({base, base + "_el", base + "_sl",
                     std::string(kShmDir) + "sem.fastrtps_port" + std::to_string(port) + "_mutex"});
  }
  return removed;
}

}  // namespace auvsim::cli
