// Exit status of every program of the project (the auvsim commands and the run processes):
// 0 ok, 1 the run failed, 2 bad input (command line or configuration), 3 middleware (DDS).
#pragma once

namespace auvsim {

inline constexpr int kExitOk = 0;
inline constexpr int kExitRunFailed = 1;   // the run failed (diverged, a process died, ...)
inline constexpr int kExitBadInput = 2;    // bad command line or configuration
inline constexpr int kExitMiddleware = 3;  // DDS could not be set up

}  // namespace auvsim
