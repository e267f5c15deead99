#include "common/base/config_issue.hpp"

#include <string>
#include <utility>
#include <vector>

namespace auvsim {

std::string ToString(const ConfigIssue& issue) {
  std::string s = issue.file;
  if (issue.line > 0) {
    s += ":" + std::to_string(issue.line);
    if (issue.column > 0) s += ":" + std::to_string(issue.column);
  }
  if (!s.empty()) s += ": ";
  if (!issue.key_path.empty()) s += issue.key_path + ": ";
  return s + issue.message;
}

namespace {
std::string JoinIssues(const std::vector<ConfigIssue>& issues) {
  std::string s;
  for (const auto& i : issues) {
    if (!s.empty()) s += "\n";
    s += ToString(i);
  }
  return s;
}
}  // namespace

ConfigError::ConfigError(std::vector<ConfigIssue> issues_in)
    : std::runtime_error(JoinIssues(issues_in)), issues_(std::move(issues_in)) {}

}  // namespace auvsim
