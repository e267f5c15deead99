#include "tools/cli_common.hpp"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iostream>

namespace auvsim::cli {

namespace fs = std::filesystem;

std::string ExecutableDir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(".") : exe.parent_path().string();
}

std::string FindShared(const std::string& relative) {
  const fs::path candidates[] = {fs::path(ExecutableDir()) / ".." / "share" / "auvsim" / relative,
                                 fs::path(ExecutableDir()) / relative};
  for (const fs::path& p : candidates) {
    std::error_code ec;
    if (fs::exists(p, ec)) return fs::weakly_canonical(p, ec).string();
  }
  return {};
}

int RunPythonTool(const std::string& script, const std::vector<std::string>& args, bool quiet) {
  const std::string path = FindShared(script);
  if (path.empty()) {
    std::cerr << "auvsim: " << script << " not found next to the executable (share/auvsim/)\n";
    return -1;
  }
  const bool debian = access("/usr/bin/python3", X_OK) == 0;
  std::vector<std::string> argv_s = {debian ? "/usr/bin/python3" : "python3", path};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::cout.flush();
  const pid_t pid = fork();
  if (pid < 0) {
    std::cerr << "auvsim: fork failed: " << std::strerror(errno) << '\n';
    return -1;
  }
  if (pid == 0) {
    if (quiet) {
      const int null_fd = open("/dev/null", O_WRONLY);
      if (null_fd >= 0) dup2(null_fd, STDOUT_FILENO);
    }
    if (debian) {
      execv(argv[0], argv.data());
    } else {
      execvp(argv[0], argv.data());
    }
    const char msg[] = "auvsim: cannot run python3\n";
    (void)!write(STDERR_FILENO, msg, sizeof msg - 1);
    _exit(127);
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) {
      std::cerr << "auvsim: waitpid failed: " << std::strerror(errno) << '\n';
      return -1;
    }
  }
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  std::cerr << "auvsim: " << script << " was killed by signal "
            << (WIFSIGNALED(status) ? WTERMSIG(status) : 0) << '\n';
  return -1;
}

bool MakePlots(const std::string& run_dir, bool quiet) {
  const int rc = RunPythonTool("plot_run.py", {run_dir}, quiet);
  if (rc != 0) {
    std::cerr << "auvsim: plotting failed (plot_run.py " << run_dir << ": status " << rc << ")\n";
    return false;
  }
  return true;
}

}  // namespace auvsim::cli
