// Counts what a process turned away from the wire, per "topic/reason" (e.g.
// "position_tx/unreachable", "link_command/profile_path"), logs the first few of each kind,
// and writes the counts at exit (--stats-out) for the launcher's summary.json. Thread-safe.
#pragma once

#include <spdlog/logger.h>

#include <cstdint>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>

namespace auvsim::dds {

class Rejections {
 public:
  /// Log lines per kind; later ones are only counted.
  static constexpr std::uint64_t kLogged = 5;

  explicit Rejections(std::shared_ptr<spdlog::logger> log) : log_(std::move(log)) {}

  /// Counts one rejection of `kind` ("topic/reason"); `what` describes the sample.
  void Count(const std::string& kind, const std::string& what) {
    std::uint64_t n = 0;
    {
      std::lock_guard lock(mutex_);
      n = ++counts_[kind];
    }
    if (n <= kLogged && log_) {
      log_->warn("rejected {} ({}){}", kind, what,
                 n == kLogged ? "; further ones only counted" : "");
    }
  }

  [[nodiscard]] std::map<std::string, std::uint64_t> counts() const {
    std::lock_guard lock(mutex_);
    return counts_;
  }

  /// {"rejected_by": {kind: n, ...}}, merged into `extra` (a JSON object, may be empty).
  bool WriteJson(const std::string& path, nlohmann::json extra = nlohmann::json::object()) const {
    if (path.empty()) return true;
    extra["rejected_by"] = counts();
    std::ofstream f(path);
    f << extra.dump() << '\n';
    return static_cast<bool>(f);
  }

 private:
  std::shared_ptr<spdlog::logger> log_;
  mutable std::mutex mutex_;
  std::map<std::string, std::uint64_t> counts_;
};

}  // namespace auvsim::dds
