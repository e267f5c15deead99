// The scheduler that releases held samples on time: a dedicated thread sleeps (condition
// variable against CLOCK_REALTIME) until the sim time of the next due delivery, converted to
// real time by the SimClock, and is woken early when a new sample arrives (Notify), since it
// may be due sooner. Deliveries are handed to `publish` outside every lock.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>

#include "common/base/messages.hpp"
#include "link_emulator/relay.hpp"
#include "runtime/sim_clock.hpp"

namespace auvsim {

class DeliveryThread {
 public:
  using Publish = std::function<void(const PositionDelivery&)>;

  DeliveryThread(Relay& relay, const SimClock& clock, Publish publish);
  ~DeliveryThread();  // Stop()
  DeliveryThread(const DeliveryThread&) = delete;
  DeliveryThread& operator=(const DeliveryThread&) = delete;

  void Start();
  /// Stops and joins the thread; deliveries still held stay in flight (counted so).
  void Stop();
  /// A sample was handed to the relay: re-evaluate the next due time.
  void Notify();

  /// Worst lateness of a release behind its t_rx (sim s), and the number of releases.
  [[nodiscard]] double worst_lateness() const { return worst_lateness_.load(); }
  [[nodiscard]] std::uint64_t released() const { return released_.load(); }

 private:
  void Loop();

  Relay& relay_;
  const SimClock& clock_;
  Publish publish_;
  std::mutex mutex_;
  std::condition_variable cv_;
  bool notified_ = false;
  bool stop_ = false;
  std::thread thread_;
  std::atomic<double> worst_lateness_{0.0};
  std::atomic<std::uint64_t> released_{0};
};

}  // namespace auvsim
