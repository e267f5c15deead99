// `auvsim report RUN_DIR`: runs tools/report.py (found next to the executable, share/auvsim/)
// with Debian's /usr/bin/python3 (which carries numpy and matplotlib) and returns its status.
#include "tools/report_command.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstring>
#include <iostream>
#include <vector>

#include "tools/cli_common.hpp"

namespace auvsim::cli {

void AddReportCommand(CLI::App& app, ReportOptions& o) {
  CLI::App* report = app.add_subcommand(
      "report",
      "Write a self-contained HTML report of a run directory (RUN_DIR/report.html); "
      "works from recording.sqlite alone for a killed run");
  report->add_option("run_dir", o.run_dir, "Run directory")->required();
  report->add_option("--out", o.out, "Output file (default RUN_DIR/report.html)");
}

int RunReport(const ReportOptions& o) {
  const std::string script = FindShared("report.py");
  if (script.empty()) {
    std::cerr << "auvsim report: report.py not found next to the executable (share/auvsim/)\n";
    return kExitRunFailed;
  }
  // Debian's interpreter carries python3-matplotlib; fall back to whatever python3 is first.
  const bool debian = access("/usr/bin/python3", X_OK) == 0;
  const std::string python = debian ? "/usr/bin/python3" : "python3";
  std::vector<std::string> args = {python, script, o.run_dir};
  if (!o.out.empty()) {
    args.push_back("--out");
    args.push_back(o.out);
  }
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::cout.flush();
  const pid_t pid = fork();
  if (pid < 0) {
    std::cerr << "auvsim report: fork failed: " << std::strerror(errno) << '\n';
    return kExitRunFailed;
  }
  if (pid == 0) {
    if (debian) {
      execv(argv[0], argv.data());
    } else {
      execvp(argv[0], argv.data());
    }
    const char msg[] = "auvsim report: cannot run python3\n";
    (void)!write(STDERR_FILENO, msg, sizeof msg - 1);
    _exit(127);
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) {
      std::cerr << "auvsim report: waitpid failed: " << std::strerror(errno) << '\n';
      return kExitRunFailed;
    }
  }
  if (WIFEXITED(status)) {
    const int rc = WEXITSTATUS(status);
    if (rc == kExitOk || rc == kExitBadInput) return rc;
    std::cerr << "auvsim report: " << script << " failed (exit status " << rc << ")\n";
    return kExitRunFailed;
  }
  std::cerr << "auvsim report: " << script << " was killed by signal "
            << (WIFSIGNALED(status) ? WTERMSIG(status) : 0) << '\n';
  return kExitRunFailed;
}

}  // namespace auvsim::cli
