#include "tools/cli_common.hpp"

#include <unistd.h>

#include <cstdlib>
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

namespace {
std::string Quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') {
      out += "'\\''";
    } else {
      out += c;
    }
  }
  return out + "'";
}
}  // namespace

bool MakePlots(const std::string& run_dir, bool quiet) {
  const std::string script = FindShared("plot_run.py");
  if (script.empty()) {
    std::cerr << "auvsim: plot_run.py not found next to the executable; no plots\n";
    return false;
  }
  // Debian's interpreter carries python3-matplotlib; fall back to whatever python3 is first.
  const char* python = access("/usr/bin/python3", X_OK) == 0 ? "/usr/bin/python3" : "python3";
  const std::string cmd = std::string(python) + " " + Quote(script) + " " + Quote(run_dir) +
                          (quiet ? " > /dev/null" : "");
  const int rc = std::system(cmd.c_str());
  if (rc != 0) {
    std::cerr << "auvsim: plotting failed (" << cmd << ")\n";
    return false;
  }
  return true;
}

}  // namespace auvsim::cli
