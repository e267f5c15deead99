#include "launcher/programs.hpp"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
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

int ExecSibling(const std::string& name, int argc, char** argv) {
  std::string path = ExecutableDir() + "/" + name;
  std::vector<char*> args(argv, argv + argc);
  args.push_back(nullptr);
  args[0] = path.data();
  std::cout.flush();
  std::cerr.flush();
  execv(path.c_str(), args.data());
  std::cerr << "auvsim: cannot run " << path << ": " << std::strerror(errno) << '\n';
  return kExitMiddleware;
}

int RunProgram(const std::vector<std::string>& args, const std::string& output, bool quiet) {
  std::vector<std::string> argv_s = args;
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
    if (!output.empty()) {
      const int fd = open(output.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0600);
      if (fd >= 0) {
        dup2(fd, STDOUT_FILENO);
        dup2(fd, STDERR_FILENO);
      }
    } else if (quiet) {
      const int null_fd = open("/dev/null", O_WRONLY);
      if (null_fd >= 0) dup2(null_fd, STDOUT_FILENO);
    }
    const int null_in = open("/dev/null", O_RDONLY);
    if (null_in >= 0) dup2(null_in, STDIN_FILENO);
    if (argv_s[0].find('/') != std::string::npos) {
      execv(argv[0], argv.data());
    } else {
      execvp(argv[0], argv.data());
    }
    const std::string msg = "auvsim: cannot run " + argv_s[0] + "\n";
    (void)!write(STDERR_FILENO, msg.data(), msg.size());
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
  std::cerr << "auvsim: " << argv_s[0] << " was killed by signal "
            << (WIFSIGNALED(status) ? WTERMSIG(status) : 0) << '\n';
  return -1;
}

int RunPythonTool(const std::string& script, const std::vector<std::string>& args, bool quiet) {
  const std::string path = FindShared(script);
  if (path.empty()) {
    std::cerr << "auvsim: " << script << " not found next to the executable (share/auvsim/)\n";
    return -1;
  }
  const bool debian = access("/usr/bin/python3", X_OK) == 0;
  std::vector<std::string> argv = {debian ? "/usr/bin/python3" : "python3", path};
  argv.insert(argv.end(), args.begin(), args.end());
  return RunProgram(argv, {}, quiet);
}

bool MakePlots(const std::string& run_dir, bool quiet) {
  const int rc = RunPythonTool("auvsim_py/plot_run.py", {run_dir}, quiet);
  if (rc != 0) {
    std::cerr << "auvsim: plotting failed (plot_run.py " << run_dir << ": status " << rc << ")\n";
    return false;
  }
  return true;
}

void PrintViewAddress(const std::string& address, int port, const std::string& run_dir,
                      const std::string& what) {
  const bool v6 = address.find(':') != std::string::npos;
  const std::string host = v6 ? "[" + address + "]" : address;
  if (port == 0) {
    std::printf("%s on %s, a free port: its address will be in %s/view.json\n", what.c_str(),
                host.c_str(), run_dir.c_str());
  } else {
    std::printf(
        "%s: http://%s:%d/ ; Foxglove WebSocket ws://%s:%d (subprotocol foxglove.websocket.v1), "
        "read-only\n",
        what.c_str(), host.c_str(), port, host.c_str(), port);
  }
  if (address != "127.0.0.1" && address != "::1") {
    std::printf("note: the view listens on %s: every machine that reaches it can watch this run\n",
                host.c_str());
  }
  std::fflush(stdout);
}

}  // namespace auvsim::cli
