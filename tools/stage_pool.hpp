// A ParallelFor (common/engine/engine.hpp) on two threads: the caller takes the first half of the
// vehicles, one persistent worker the second, and Run returns when both halves are done (one
// hand-over and one join per call, through atomic wait/notify: no thread is started per call).
// Header-only, outside common/ (the core starts no thread; architecture_test).
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <thread>

#include "common/engine/engine.hpp"

namespace auvsim::cli {

class StagePool {
 public:
  StagePool() : worker_([this] { Work(); }) {}
  ~StagePool() {
    stop_.store(true);
    posted_.fetch_add(1);
    posted_.notify_one();
    worker_.join();
  }
  StagePool(const StagePool&) = delete;
  StagePool& operator=(const StagePool&) = delete;

  /// body(0, n / 2) here and body(n / 2, n) on the worker, then returns.
  void Run(std::size_t n, const VehicleRange& body) {
    const std::size_t half = n / 2;
    body_ = &body;
    begin_ = half;
    end_ = n;
    const std::uint64_t job = posted_.fetch_add(1) + 1;
    posted_.notify_one();
    body(0, half);
    for (std::uint64_t d = done_.load(); d != job; d = done_.load()) done_.wait(d);
  }

  /// This pool as an EngineOptions::parallel_for (the pool must outlive the engine).
  ParallelFor AsParallelFor() {
    return [this](std::size_t n, const VehicleRange& body) { Run(n, body); };
  }

 private:
  void Work() {
    std::uint64_t seen = 0;
    for (;;) {
      posted_.wait(seen);
      seen = posted_.load();
      if (stop_.load()) return;
      (*body_)(begin_, end_);
      done_.store(seen);
      done_.notify_one();
    }
  }

  // Written by Run before posted_ is incremented, read by the worker after it sees the change.
  const VehicleRange* body_ = nullptr;
  std::size_t begin_ = 0;
  std::size_t end_ = 0;
  std::atomic<std::uint64_t> posted_{0};
  std::atomic<std::uint64_t> done_{0};
  std::atomic<bool> stop_{false};
  std::thread worker_;  // last: starts after every other member is initialised
};

}  // namespace auvsim::cli
