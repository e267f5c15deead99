// What the launcher and the front end share: exit codes, locating the executables and data
// files of the build, running other programs and the Python tools, printing where the live
// view is served.
#pragma once

#include <string>
#include <vector>

#include "runtime/exit_status.hpp"

namespace auvsim::cli {

// Exit status of every auvsim command (runtime/exit_status.hpp).
using auvsim::kExitBadInput;
using auvsim::kExitMiddleware;
using auvsim::kExitOk;
using auvsim::kExitRunFailed;

/// Directory holding the running executable (build/bin).
std::string ExecutableDir();

/// A data file shipped with the build (copied next to the executables at build time, under
/// share/auvsim/), or empty if not found.
std::string FindShared(const std::string& relative);

/// The executable next to `auvsim` that runs the commands talking DDS (`auvsim link`).
inline constexpr const char* kDdsExecutable = "auvsim-dds";

/// Replaces this process by the executable `name` in ExecutableDir() with this process's
/// arguments (argv[1..]): its exit status is the command's. Returns only if it could not be
/// started (kExitMiddleware, with a message).
int ExecSibling(const std::string& name, int argc, char** argv);

/// Runs `args` (args[0] a path, or a name looked up on the PATH) with stdin from /dev/null and
/// waits for it. stdout and stderr are appended to `output` (created 0600) unless it is empty;
/// otherwise stdout goes to /dev/null when `quiet`. Returns the exit status, or -1 (with a
/// message) if it could not be started or was killed.
int RunProgram(const std::vector<std::string>& args, const std::string& output = {},
               bool quiet = false);

/// Runs a Python tool shipped in share/auvsim/ (`script`, e.g. "auvsim_py/make_report.py") with
/// `args`, by Debian's /usr/bin/python3 (which carries numpy, matplotlib, yaml and jinja2) or else
/// the first python3 on the PATH; its stdout goes to /dev/null when `quiet`. Returns the tool's
/// exit status, or -1 (with a message) if it could not be found, started or was killed.
int RunPythonTool(const std::string& script, const std::vector<std::string>& args,
                  bool quiet = false);

/// Runs python/auvsim_py/plot_run.py on a run directory; returns true if the plots were written.
bool MakePlots(const std::string& run_dir, bool quiet = false);

/// Prints where a view listens (port 0: "a free port, see RUN_DIR/view.json"), and a note when
/// the address is not this machine's loopback: others can then watch the run.
void PrintViewAddress(const std::string& address, int port, const std::string& run_dir,
                      const std::string& what = "live view");

}  // namespace auvsim::cli
