// The one issue and error type of every strict file reader (scenarios, vehicles, link
// profiles, soak schedules and thresholds, hosts): each problem names its file, line, column and
// key path, and one load throws them all together. yaml-cpp stays out of this header.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace auvsim {

/// One problem found in a file.
struct ConfigIssue {
  std::string file;      // the file as the user named it (or the display name given to Parse*)
  std::string key_path;  // e.g. "vehicles[2].offset_m"; empty for whole-document problems
  int line = 0;          // 1-based; 0 when unknown
  int column = 0;        // 1-based; 0 when unknown
  std::string message;
};

/// `file:line:col: key.path: message`. The `line:` and `col:` parts are left out when unknown
/// (0), the `key.path: ` part when the issue concerns the whole document, and the `file:` part
/// when no file is known.
std::string ToString(const ConfigIssue& issue);

/// Every issue found in one load, all at once. what() holds them all, one per line.
class ConfigError : public std::runtime_error {
 public:
  explicit ConfigError(std::vector<ConfigIssue> issues);
  [[nodiscard]] const std::vector<ConfigIssue>& issues() const { return issues_; }

 private:
  std::vector<ConfigIssue> issues_;
};

}  // namespace auvsim
