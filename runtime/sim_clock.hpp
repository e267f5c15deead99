// The one clock of a distributed run (docs/design.md "Time"):
//   sim time t = (CLOCK_REALTIME - epoch) * time_scale.
// Header-only, no DDS. Every process builds one from --epoch and --time-scale.
#pragma once

#include <time.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <stdexcept>

namespace auvsim {

class SimClock {
 public:
  /// epoch_unix_s: the UNIX time (s) at which sim time is 0. time_scale > 0: sim s per real s.
  SimClock(double epoch_unix_s, double time_scale) { Reset(epoch_unix_s, time_scale); }
  SimClock(const SimClock& other) { Reset(other.epoch(), other.time_scale()); }
  SimClock& operator=(const SimClock& other) {
    Reset(other.epoch(), other.time_scale());
    return *this;
  }

  /// Sets a new epoch (the launcher's, once every process has discovered its peers). Safe
  /// while other threads read the clock: each field is atomic, and readers of a process
  /// only start relying on the time once the epoch is set.
  void Reset(double epoch_unix_s, double time_scale) {
    if (!(time_scale > 0.0) || !std::isfinite(time_scale) || !std::isfinite(epoch_unix_s)) {
      throw std::invalid_argument("SimClock: epoch must be finite and time_scale > 0");
    }
    epoch_whole_.store(std::floor(epoch_unix_s));
    epoch_frac_.store(epoch_unix_s - std::floor(epoch_unix_s));
    time_scale_.store(time_scale);
  }

  [[nodiscard]] double epoch() const { return epoch_whole_.load() + epoch_frac_.load(); }
  [[nodiscard]] double time_scale() const { return time_scale_.load(); }

  /// Current sim time (s). Negative before the epoch.
  [[nodiscard]] double Now() const {
    timespec ts{};
    clock_gettime(CLOCK_REALTIME, &ts);
    return ((static_cast<double>(ts.tv_sec) - epoch_whole_.load()) +
            (static_cast<double>(ts.tv_nsec) * 1e-9 - epoch_frac_.load())) *
           time_scale_.load();
  }

  /// Real (UNIX) time at which sim time t_sim occurs, as a timespec.
  [[nodiscard]] timespec ToRealtime(double t_sim) const {
    const double real = t_sim / time_scale_.load() + epoch_frac_.load();  // s after epoch_whole_
    double whole = std::floor(real);
    double frac = real - whole;
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(epoch_whole_.load() + whole);
    ts.tv_nsec = static_cast<long>(frac * 1e9);
    if (ts.tv_nsec >= 1000000000L) {
      ts.tv_sec += 1;
      ts.tv_nsec -= 1000000000L;
    }
    return ts;
  }

  /// The same instant as a std::chrono::system_clock time point (for condition variables).
  [[nodiscard]] std::chrono::system_clock::time_point ToSystemTime(double t_sim) const {
    const timespec ts = ToRealtime(t_sim);
    return std::chrono::system_clock::time_point(
        std::chrono::duration_cast<std::chrono::system_clock::duration>(
            std::chrono::seconds(ts.tv_sec) + std::chrono::nanoseconds(ts.tv_nsec)));
  }

  /// Sleeps until sim time t_sim (absolute deadline, CLOCK_REALTIME, restarted after EINTR).
  void SleepUntil(double t_sim) const {
    const timespec ts = ToRealtime(t_sim);
    while (clock_nanosleep(CLOCK_REALTIME, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
  }

  /// Sleeps until sim time t_sim, waking at least every max_chunk_real_s (real s) to check
  /// `stop`. Returns false if stop was requested before the deadline.
  bool SleepUntil(double t_sim, const std::atomic<bool>& stop,
                  double max_chunk_real_s = 0.1) const {
    while (!stop.load(std::memory_order_relaxed)) {
      const double remaining_real = (t_sim - Now()) / time_scale_.load();
      if (remaining_real <= 0.0) return true;
      if (remaining_real <= max_chunk_real_s) {
        SleepUntil(t_sim);
        return !stop.load(std::memory_order_relaxed);
      }
      SleepUntil(Now() + max_chunk_real_s * time_scale_.load());
    }
    return false;
  }

 private:
  std::atomic<double> epoch_whole_{0.0};  // integral UNIX seconds of the epoch (precision)
  std::atomic<double> epoch_frac_{0.0};   // its fractional part
  std::atomic<double> time_scale_{1.0};
};

}  // namespace auvsim
