// The stop signal of every run process: SIGINT and SIGTERM set one flag that the process's
// loops poll (the launcher stops its children with SIGINT, then SIGTERM). Async-signal-safe:
// the handler only stores to a lock-free atomic.
#pragma once

#include <atomic>
#include <csignal>

namespace auvsim {

/// The flag that the stop signals set.
inline std::atomic<bool>& StopFlag() {
  static std::atomic<bool> flag{false};
  static_assert(std::atomic<bool>::is_always_lock_free);
  return flag;
}

namespace detail {
extern "C" inline void OnStopSignal(int /*sig*/) { StopFlag().store(true); }
}  // namespace detail

/// Routes SIGINT and SIGTERM to StopFlag(); returns the flag.
inline std::atomic<bool>& InstallStopSignals() {
  std::atomic<bool>& flag = StopFlag();
  struct sigaction sa {};
  sa.sa_handler = detail::OnStopSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  return flag;
}

}  // namespace auvsim
