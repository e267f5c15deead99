// Shared pieces of the auvsim front end: exit codes, locating helper files, plotting.
#pragma once

#include <string>

namespace auvsim::cli {

// Exit status of every auvsim command.
inline constexpr int kExitOk = 0;
inline constexpr int kExitRunFailed = 1;   // the run failed (diverged, a process died, ...)
inline constexpr int kExitBadInput = 2;    // bad command line or configuration
inline constexpr int kExitMiddleware = 3;  // DDS could not be set up

/// Directory holding the running executable (build/bin).
std::string ExecutableDir();

/// A data file shipped with the build (copied next to the executables at build time, under
/// share/auvsim/), or empty if not found.
std::string FindShared(const std::string& relative);

/// Runs tools/plot_run.py on a run directory; returns true if the plots were written.
bool MakePlots(const std::string& run_dir, bool quiet = false);

}  // namespace auvsim::cli
