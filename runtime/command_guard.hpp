// What a link_command may carry, checked by every process that acts on one (link_emulator,
// formation_monitor) before anything is parsed or opened: a profile is either the name of one
// of the run's own profiles or an inline profile of bounded size, never a path; the strings
// are bounded. Then what the command asks for, read against the run's links and profiles
// (PlanLinkCommand): the emulator applies that plan, the monitor records its refusals.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <exception>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "common/base/messages.hpp"
#include "common/channel/link_profile.hpp"
#include "common/channel/link_schedule.hpp"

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

/// A link_command's profile text is inline YAML (else a profile name), as
/// common/channel/link_schedule.hpp ParseProfileArgument tells them apart.
inline bool IsInlineProfile(const std::string& p) {
  return p.find('\n') != std::string::npos || p.find(": ") != std::string::npos ||
         p.find('{') != std::string::npos;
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
  if (!p.empty() && !IsInlineProfile(p) && !IsProfileName(p)) {
    return CommandProblem{"profile_path",
                          "profile is neither one of the run's profile names nor inline YAML "
                          "(files are never opened for a link_command)"};
  }
  return std::nullopt;
}

/// A link_command that passed CheckLinkCommand, read against the run: the links it names and
/// the profile it switches them to, or why it is refused.
struct LinkCommandPlan {
  std::vector<std::size_t> links;               // indices into the run's links (SelectLinks)
  std::optional<channel::LinkProfile> profile;  // nothing: a clear (back to the base profile)
  std::string refusal;                          // one line; empty: the command applies
  [[nodiscard]] bool refused() const { return !refusal.empty(); }
};

/// `c` read against the run's `links`, its profile looked up in `dirs` or parsed inline (an
/// inline profile without `name:` is called link_command_<cmd_seq>). One function for the
/// emulator, which applies the plan, and the monitor, which records a refusal: what the
/// recording says was refused is what the emulator refused. A shared medium may still refuse
/// the profile (the emulator's MediumRelay::Check), which the monitor cannot see.
inline LinkCommandPlan PlanLinkCommand(const LinkCommand& c, const std::vector<LinkKey>& links,
                                       const std::vector<std::filesystem::path>& dirs) {
  LinkCommandPlan plan;
  const auto refuse = [&plan](std::string why) {
    std::replace(why.begin(), why.end(), '\n', ';');  // a profile's issues, one per line
    plan.refusal = std::move(why);
    return plan;
  };
  LinkSelection sel = SelectLinks(c.selector, links);
  if (!sel.ok()) return refuse(sel.error);
  if (!std::isfinite(c.start_t)) return refuse("start_t must be a finite number");
  if (!std::isfinite(c.duration_s) || c.duration_s < 0.0) {
    return refuse("duration_s must be >= 0 (0: until cleared)");
  }
  plan.links = std::move(sel.links);
  if (c.profile_yaml.empty()) return plan;
  const std::string origin = "link_command #" + std::to_string(c.cmd_seq);
  try {
    plan.profile = ParseProfileArgument(c.profile_yaml, dirs, origin,
                                        "link_command_" + std::to_string(c.cmd_seq));
  } catch (const std::exception& e) {  // channel::ProfileError, or whatever the reader threw
    return refuse(std::string("bad profile: ") + e.what());
  }
  return plan;
}

}  // namespace auvsim::dds
