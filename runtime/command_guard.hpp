// What a link_command may carry, checked by every process that acts on one (link_emulator,
// formation_monitor) before anything is parsed or opened: a profile is either the name of one
// of the run's own profiles or an inline profile of bounded size, never a path; the strings
// are bounded.
#pragma once

#include <cstddef>
#include <optional>
#include <string>

#include "common/messages.hpp"

namespace auvsim::dds {

inline constexpr std::size_t kMaxInlineProfileBytes = 16 * 1024;  // the largest shipped: ~2 kB
inline constexpr std::size_t kMaxProfileNameBytes = 64;
inline constexpr std::size_t kMaxSelectorBytes = 64;
inline constexpr std::size_t kMaxIssuerBytes = 128;

struct CommandProblem {
  std::string kind;     // "profile_path", "profile_too_large", "field_too_long", "not_text"
  std::string message;  // for the log
};

/// A profile name: letters, digits, '_' and '-' only (so never a path).
inline bool IsProfileName(const std::string& text) {
  if (text.empty() || text.size() > kMaxProfileNameBytes) return false;
  for (const char c : text) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

/// Text a log line or summary.json may carry: valid UTF-8 without control characters (tab and
/// newline allowed when `multiline`).
inline bool IsText(const std::string& s, bool multiline = false) {
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c < 0x80) {
      if ((c < 0x20 && !(multiline && (c == '\n' || c == '\t' || c == '\r'))) || c == 0x7f) {
        return false;
      }
      ++i;
      continue;
    }
    const std::size_t n = (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xe ? 3 : (c >> 3) == 0x1e ? 4 : 0;
    if (n == 0 || i + n > s.size()) return false;
    for (std::size_t k = 1; k < n; ++k) {
      if ((static_cast<unsigned char>(s[i + k]) >> 6) != 0x2) return false;
    }
    i += n;
  }
  return true;
}

/// Why `c` must be refused before its profile is looked at, or nothing.
inline std::optional<CommandProblem> CheckLinkCommand(const LinkCommand& c) {
  if (c.selector.size() > kMaxSelectorBytes || c.issuer.size() > kMaxIssuerBytes) {
    return CommandProblem{"field_too_long", "selector or issuer longer than " +
                                                std::to_string(kMaxSelectorBytes) + " / " +
                                                std::to_string(kMaxIssuerBytes) + " bytes"};
  }
  if (!IsText(c.selector) || !IsText(c.issuer) || !IsText(c.profile_yaml, true)) {
    return CommandProblem{"not_text", "a field is not UTF-8 text"};
  }
  const std::string& p = c.profile_yaml;
  if (p.size() > kMaxInlineProfileBytes) {
    return CommandProblem{"profile_too_large", "inline profile of " + std::to_string(p.size()) +
                                                   " bytes (at most " +
                                                   std::to_string(kMaxInlineProfileBytes) + ")"};
  }
  // Inline YAML as common/link_schedule.hpp ParseProfileArgument tells it apart.
  const bool is_inline = p.find('\n') != std::string::npos || p.find(": ") != std::string::npos ||
                         p.find('{') != std::string::npos;
  if (!p.empty() && !is_inline && !IsProfileName(p)) {
    return CommandProblem{"profile_path",
                          "profile is neither one of the run's profile names nor inline YAML "
                          "(files are never opened for a link_command)"};
  }
  return std::nullopt;
}

}  // namespace auvsim::dds
