#include "common/channel/link_schedule.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <system_error>

#include "common/base/yaml_reader.hpp"

namespace auvsim {

namespace fs = std::filesystem;

std::vector<LinkKey> ScenarioLinks(const Scenario& scenario) {
  std::vector<LinkKey> links;
  for (const auto& v : scenario.vehicles) {
    if (v.leader) links.push_back({*v.leader, v.id});
  }
  return links;
}

std::string LinkName(const LinkKey& link) {
  return std::to_string(link.src) + "-" + std::to_string(link.dst);
}

namespace {

std::optional<int> ParseId(std::string_view s) {
  int v = 0;
  const auto res = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || res.ec != std::errc() || res.ptr != s.data() + s.size() || v < 0) {
    return std::nullopt;
  }
  return v;
}

std::string Known(const std::vector<LinkKey>& links) {
  std::string s;
  for (const auto& l : links) {
    if (!s.empty()) s += ' ';
    s += LinkName(l);
  }
  return s.empty() ? "none" : s;
}

}  // namespace

LinkSelection SelectLinks(std::string_view selector, const std::vector<LinkKey>& links) {
  LinkSelection sel;
  const std::string text(selector);
  if (text == "all" || text == "*") {
    for (std::size_t i = 0; i < links.size(); ++i) sel.links.push_back(i);
    if (links.empty()) sel.error = "the formation has no links";
    return sel;
  }
  constexpr std::string_view kVehicle = "vehicle:";
  if (selector.substr(0, kVehicle.size()) == kVehicle) {
    const auto id = ParseId(selector.substr(kVehicle.size()));
    if (!id) {
      sel.error = "bad selector '" + text + "': expected vehicle:N with N a vehicle id";
      return sel;
    }
    for (std::size_t i = 0; i < links.size(); ++i) {
      if (links[i].src == *id || links[i].dst == *id) sel.links.push_back(i);
    }
    if (sel.links.empty()) {
      sel.error = "no link into or out of vehicle " + std::to_string(*id) +
                  " (links: " + Known(links) + ")";
    }
    return sel;
  }
  const auto dash = selector.find('-');
  const auto src =
      dash == std::string_view::npos ? std::nullopt : ParseId(selector.substr(0, dash));
  const auto dst =
      dash == std::string_view::npos ? std::nullopt : ParseId(selector.substr(dash + 1));
  if (!src || !dst) {
    sel.error =
        "bad selector '" + text + "': expected all, S-D (one directed link, e.g. 1-2) or vehicle:N";
    return sel;
  }
  for (std::size_t i = 0; i < links.size(); ++i) {
    if (links[i].src == *src && links[i].dst == *dst) sel.links.push_back(i);
  }
  if (sel.links.empty()) {
    sel.error = "no link " + text + " in the formation (links: " + Known(links) + ")";
  }
  return sel;
}

std::vector<fs::path> ProfileSearchDirs(const std::string& scenario_file,
                                        const std::vector<fs::path>& extra) {
  std::vector<fs::path> dirs;
  if (const char* env = std::getenv("AUVSIM_PROFILES_DIR"); env != nullptr && *env != '\0') {
    dirs.emplace_back(env);
  }
  dirs.insert(dirs.end(), extra.begin(), extra.end());
  if (!scenario_file.empty())
    dirs.push_back(fs::path(scenario_file).parent_path() / ".." / "profiles");
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) dirs.push_back(exe.parent_path() / ".." / "share" / "auvsim" / "profiles");
  return dirs;
}

channel::LinkProfile LoadProfileRef(const std::string& ref, const std::vector<fs::path>& dirs,
                                    const fs::path& base_dir) {
  if (ref == "ideal") return channel::IdealProfile();
  std::error_code ec;
  const fs::path as_path(ref);
  const bool is_path = ref.find('/') != std::string::npos || as_path.extension() == ".yaml" ||
                       as_path.extension() == ".yml";
  if (is_path) {
    fs::path p = as_path;
    if (p.is_relative() && !fs::exists(p, ec) && !base_dir.empty()) p = base_dir / as_path;
    if (!fs::exists(p, ec)) {
      throw channel::ProfileError({channel::ProfileIssue{ref, "", 0, 0, "no such profile file"}});
    }
    return channel::LoadLinkProfile(p);
  }
  std::string looked;
  for (const fs::path& d : dirs) {
    const fs::path p = channel::ResolveProfile(ref, d);
    if (fs::exists(p, ec)) return channel::LoadLinkProfile(p);
    if (!looked.empty()) looked += ", ";
    looked += d.lexically_normal().string();
  }
  throw channel::ProfileError({channel::ProfileIssue{
      ref, "", 0, 0, "no profile named '" + ref + "' (looked in: " + looked + ")"}});
}

namespace {

/// True if inline profile text, which parsed as a profile, has a top-level `name:` key (a text
/// search would also find one in a nested block or inside another value).
bool HasNameKey(const std::string& text) {
  const YAML::Node root = YAML::Load(text);
  return root.IsMap() && root["name"].IsDefined();
}

}  // namespace

channel::LinkProfile ParseProfileArgument(const std::string& text,
                                          const std::vector<fs::path>& dirs,
                                          const std::string& display_name,
                                          const std::string& default_name) {
  const bool is_inline = text.find('\n') != std::string::npos ||
                         text.find(": ") != std::string::npos ||
                         text.find('{') != std::string::npos;
  if (!is_inline) return LoadProfileRef(text, dirs);
  channel::LinkProfile p = channel::ParseLinkProfile(text, display_name);
  // Without a `name:` the parser names it after the display name; call it default_name.
  if (p.name == fs::path(display_name).stem().string() && !HasNameKey(text)) {
    p.name = default_name;
  }
  return p;
}

channel::LinkProfile WithNoiseOffset(const channel::LinkProfile& base,
                                     const std::string& offset_db_text, const std::string& option) {
  const auto fail = [&](const std::string& why) {
    throw channel::ProfileError({channel::ProfileIssue{"", option, 0, 0, why}});
  };
  const char* begin = offset_db_text.c_str();
  char* end = nullptr;
  errno = 0;
  const double x = std::strtod(begin, &end);
  const bool parsed = end != begin && *end == '\0' && errno == 0;
  const double most = channel::kMaxNoiseOffsetDb;
  if (!parsed || !std::isfinite(x) || std::abs(x) > most) {
    fail("'" + offset_db_text + "': expected a number of dB within [-" + yaml::Num(most) + ", " +
         yaml::Num(most) + "]");
  }
  if (!base.medium.present || base.medium.mode != channel::MediumMode::kPhysics) {
    fail("profile '" + base.name + "' has no shared medium in physics mode (" +
         (base.medium.present ? "protocol mode has no noise" : "no medium block") +
         "): give a medium profile with --profile");
  }
  channel::LinkProfile p = base;
  p.medium.noise_offset_db = x;
  // A profile this made before is renamed, not suffixed twice.
  const std::size_t at = base.name.rfind("_noise");
  const bool made_here = at != std::string::npos && base.name.size() >= 2 &&
                         base.name.compare(base.name.size() - 2, 2, "dB") == 0;
  p.name = (made_here ? base.name.substr(0, at) : base.name) + "_noise" + yaml::Num(x) + "dB";
  return p;
}

std::string LinkProfileChange::Describe() const { return LinkName(key) + " -> " + to; }

// ---------------------------------------------------------------------------------------------

LinkScheduler::LinkScheduler(std::vector<LinkKey> links, channel::LinkProfile base)
    : links_(std::move(links)),
      base_(std::make_shared<const channel::LinkProfile>(std::move(base))),
      active_(links_.size(), -1) {}

void LinkScheduler::Add(double start, std::optional<double> duration,
                        const std::vector<std::size_t>& links, const channel::LinkProfile& profile,
                        const std::string& origin) {
  if (duration && !(*duration > 0.0)) {
    throw std::invalid_argument("LinkScheduler: a duration must be > 0");
  }
  auto shared = std::make_shared<const channel::LinkProfile>(profile);
  const double end = duration ? start + *duration : kForever;
  const std::uint64_t order = next_order_++;
  for (const std::size_t l : links) {
    if (l >= links_.size()) throw std::out_of_range("LinkScheduler: no such link");
    entries_.push_back(Entry{l, start, end, order, shared, origin, ""});
  }
}

void LinkScheduler::Clear(double t, const std::vector<std::size_t>& links,
                          const std::string& origin) {
  for (Entry& e : entries_) {
    if (e.start > t || e.end <= t) continue;
    if (std::find(links.begin(), links.end(), e.link) == links.end()) continue;
    e.end = t;
    e.end_origin = origin;
  }
}

void LinkScheduler::AddScenarioSchedule(const Scenario& scenario) {
  for (std::size_t i = 0; i < scenario.link_schedule.size(); ++i) {
    const LinkScheduleEntry& e = scenario.link_schedule[i];
    const std::string origin = "link_schedule[" + std::to_string(i) + "]";
    const LinkSelection sel = SelectLinks(e.links, links_);
    if (!sel.ok()) throw std::invalid_argument(origin + ".links: " + sel.error);
    const channel::LinkProfile p = channel::ParseLinkProfile(e.profile_yaml, origin);
    Add(e.at_s, e.duration_s, sel.links, p, origin);
  }
}

long LinkScheduler::ActiveEntry(std::size_t link, double t) const {
  long best = -1;
  for (std::size_t i = 0; i < entries_.size(); ++i) {
    const Entry& e = entries_[i];
    if (e.link != link || e.start > t || e.end <= t) continue;
    if (best < 0) {
      best = static_cast<long>(i);
      continue;
    }
    const Entry& b = entries_[static_cast<std::size_t>(best)];
    if (e.start > b.start || (e.start == b.start && e.order > b.order)) {
      best = static_cast<long>(i);
    }
  }
  return best;
}

void LinkScheduler::Evaluate(double t, std::vector<LinkProfileChange>& out) {
  for (std::size_t l = 0; l < links_.size(); ++l) {
    const long now = ActiveEntry(l, t);
    const long before = active_[l];
    if (now == before) continue;
    LinkProfileChange c;
    c.t = t;
    c.link = l;
    c.key = links_[l];
    c.from = before < 0 ? base_->name : entries_[static_cast<std::size_t>(before)].profile->name;
    if (now >= 0) {
      const Entry& e = entries_[static_cast<std::size_t>(now)];
      c.to = e.profile->name;
      c.profile = e.profile;
      c.origin = e.origin;
    } else {
      c.to = base_->name;
      c.profile = base_;
      const Entry& b = entries_[static_cast<std::size_t>(before)];
      c.origin = b.end_origin.empty() ? "end of " + b.origin : b.end_origin;
    }
    active_[l] = now;
    out.push_back(std::move(c));
  }
}

std::vector<LinkProfileChange> LinkScheduler::Advance(double t) {
  std::vector<LinkProfileChange> out;
  if (t < last_t_) t = last_t_;  // time never runs backwards here
  // Every boundary in (last_t_, t], in order, so that a short override between two calls is
  // still seen (switched on, then off).
  std::vector<double> times;
  for (const Entry& e : entries_) {
    if (e.start > last_t_ && e.start <= t) times.push_back(e.start);
    if (e.end > last_t_ && e.end <= t) times.push_back(e.end);
  }
  std::sort(times.begin(), times.end());
  times.erase(std::unique(times.begin(), times.end()), times.end());
  for (const double tb : times) Evaluate(tb, out);
  Evaluate(t, out);  // also what was added or cleared with a time already passed
  last_t_ = t;
  return out;
}

double LinkScheduler::NextChange() const {
  double next = kForever;
  for (const Entry& e : entries_) {
    if (e.start > last_t_) next = std::min(next, e.start);
    if (e.end > last_t_) next = std::min(next, e.end);
  }
  return next;
}

const channel::LinkProfile& LinkScheduler::Active(std::size_t link) const {
  const long a = active_.at(link);
  return a < 0 ? *base_ : *entries_[static_cast<std::size_t>(a)].profile;
}

}  // namespace auvsim
