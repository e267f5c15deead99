#include "link_emulator/delivery_thread.hpp"

#include <cmath>
#include <utility>

namespace auvsim {

DeliveryThread::DeliveryThread(Relay& relay, const SimClock& clock, Publish publish)
    : relay_(relay), clock_(clock), publish_(std::move(publish)) {}

DeliveryThread::~DeliveryThread() { Stop(); }

void DeliveryThread::Start() {
  if (thread_.joinable()) return;
  {
    std::lock_guard lock(mutex_);
    stop_ = false;
  }
  thread_ = std::thread([this] { Loop(); });
}

void DeliveryThread::Stop() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void DeliveryThread::Notify() {
  {
    std::lock_guard lock(mutex_);
    notified_ = true;
  }
  cv_.notify_one();
}

void DeliveryThread::Loop() {
  std::unique_lock lock(mutex_);
  while (!stop_) {
    notified_ = false;
    const double t_next = relay_.NextDeliveryTime();
    const double now = clock_.Now();
    if (t_next <= now) {
      lock.unlock();
      for (const PositionDelivery& d : relay_.TakeDue(now)) {
        const double late = now - d.t_rx;
        if (late > worst_lateness_.load(std::memory_order_relaxed)) {
          worst_lateness_.store(late, std::memory_order_relaxed);
        }
        publish_(d);
        released_.fetch_add(1, std::memory_order_relaxed);
      }
      lock.lock();
      continue;
    }
    // Sleep until the next due delivery (or indefinitely), unless a sample arrives first.
    const auto woken = [this] { return stop_ || notified_; };
    if (std::isfinite(t_next)) {
      cv_.wait_until(lock, clock_.ToSystemTime(t_next), woken);
    } else {
      cv_.wait(lock, woken);
    }
  }
}

}  // namespace auvsim
