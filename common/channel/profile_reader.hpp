// The strict YAML reading shared by the profile loaders (link_profile.cpp, medium_profile.cpp):
// a map's fields in file order with their lines, and a Reader that collects every problem
// (file, key path, line) instead of stopping at the first. Internal to common/channel. Key
// paths, number text and key suggestions are common/yaml_reader.hpp's (the scenario reader's).
#pragma once

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "common/channel/link_profile.hpp"
#include "common/yaml_reader.hpp"

namespace auvsim::channel::detail {

template <class E, std::size_t N>
inline std::string_view NameOf(const std::array<std::pair<std::string_view, E>, N>& names,
                               E value) {
  for (const auto& [name, v] : names) {
    if (v == value) return name;
  }
  return "?";
}

template <class E, std::size_t N>
inline std::string NameList(const std::array<std::pair<std::string_view, E>, N>& names) {
  std::string out;
  for (const auto& [name, v] : names) {
    if (!out.empty()) out += ", ";
    out += name;
  }
  return out;
}

using yaml::Index;
using yaml::Join;

/// Shortest text that reads back to the same double (the numbers of a profile are finite).
inline std::string FormatDouble(double x) { return yaml::Num(x); }

inline int LineOf(const YAML::Node& node) {
  if (!node.IsDefined()) return 0;
  const YAML::Mark mark = node.Mark();
  return mark.line >= 0 ? mark.line + 1 : 0;
}

inline std::string Describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Map:
      return "a map";
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Null:
      return "nothing";
    case YAML::NodeType::Scalar:
      return node.Tag() == "!" ? "the string \"" + node.Scalar() + "\"" : "'" + node.Scalar() + "'";
    case YAML::NodeType::Undefined:
      break;
  }
  return "nothing";
}

/// A map's entries in file order, so each key's own node (and line) stays at hand.
struct Field {
  std::string key;
  YAML::Node key_node;
  YAML::Node value;
};

struct MapView {
  YAML::Node node;
  std::vector<Field> fields;

  [[nodiscard]] const Field* Find(std::string_view key) const {
    for (const auto& f : fields) {
      if (f.key == key) return &f;
    }
    return nullptr;
  }
};

enum class Bound { kAny, kNonNegative, kPositive, kUnitClosed, kUnitOpen };

/// Reads values out of a YAML tree and collects every problem instead of stopping at the first.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  void Add(int line, const std::string& path, std::string message) {
    issues_.push_back(ProfileIssue{file_, path, line, std::move(message)});
  }
  void Add(const YAML::Node& at, const std::string& path, std::string message) {
    Add(LineOf(at), path, std::move(message));
  }
  [[nodiscard]] const std::vector<ProfileIssue>& issues() const { return issues_; }
  [[nodiscard]] const std::string& file() const { return file_; }

  std::optional<MapView> Map(const YAML::Node& node, const std::string& path) {
    if (!node.IsMap()) {
      Add(node, path, "expected a map of keys, got " + Describe(node));
      return std::nullopt;
    }
    MapView view{node, {}};
    for (auto it = node.begin(); it != node.end(); ++it) {
      const YAML::Node key = it->first;
      if (!key.IsScalar()) {
        Add(key, path, "keys must be plain names, got " + Describe(key));
        continue;
      }
      if (view.Find(key.Scalar()) != nullptr) {
        Add(key, Join(path, key.Scalar()), "duplicate key '" + key.Scalar() + "'");
        continue;
      }
      view.fields.push_back(Field{key.Scalar(), key, it->second});
    }
    return view;
  }

  /// Unknown keys, each with the nearest allowed one (if a close one exists) and the list.
  void AllowOnly(const MapView& m, const std::string& path,
                 std::initializer_list<std::string_view> allowed) {
    std::string list;
    for (const auto a : allowed) {
      if (!list.empty()) list += ", ";
      list += a;
    }
    for (const auto& f : m.fields) {
      if (std::find(allowed.begin(), allowed.end(), f.key) != allowed.end()) continue;
      std::string_view best;
      std::size_t best_d = 3;
      for (const auto a : allowed) {
        const std::size_t d = yaml::EditDistance(f.key, a);
        if (d < best_d) {
          best_d = d;
          best = a;
        }
      }
      const std::string hint = best.empty() ? "" : "did you mean '" + std::string(best) + "'? ";
      Add(f.key_node, Join(path, f.key),
          "unknown key '" + f.key + "' (" + hint + "allowed: " + list + ")");
    }
  }

  /// Issues for keys that exist but do not apply, e.g. to the chosen model.
  void NotApplicable(const MapView& m, const std::string& path,
                     std::initializer_list<std::string_view> keys, const std::string& why) {
    for (const auto k : keys) {
      if (const Field* f = m.Find(k)) {
        Add(f->key_node, Join(path, k), "key '" + f->key + "' does not apply to " + why);
      }
    }
  }

  bool Require(const MapView& m, std::string_view key, const std::string& path,
               const std::string& why) {
    if (m.Find(key) != nullptr) return true;
    Add(m.node, Join(path, key), "missing key '" + std::string(key) + "'" + why);
    return false;
  }

  bool Number(const MapView& m, std::string_view key, const std::string& path, double& out,
              Bound bound = Bound::kAny) {
    const Field* f = m.Find(key);
    if (f == nullptr) return false;
    return NumberAt(f->value, Join(path, key), out, bound);
  }

  /// Reads the number `v` whose full key path is `p`.
  bool NumberAt(const YAML::Node& v, const std::string& p, double& out, Bound bound) {
    double x = 0.0;
    bool ok = v.IsScalar() && v.Tag() != "!";
    if (ok) {
      try {
        x = v.as<double>();
      } catch (const YAML::Exception&) {
        ok = false;
      }
    }
    if (!ok) {
      Add(v, p, "expected a number, got " + Describe(v));
      return false;
    }
    if (!std::isfinite(x)) {
      Add(v, p, "must be a finite number, got " + v.Scalar());
      return false;
    }
    const char* rule = nullptr;
    switch (bound) {
      case Bound::kAny:
        break;
      case Bound::kNonNegative:
        if (x < 0.0) rule = "must be >= 0";
        break;
      case Bound::kPositive:
        if (x <= 0.0) rule = "must be > 0";
        break;
      case Bound::kUnitClosed:
        if (x < 0.0 || x > 1.0) rule = "must be in [0, 1]";
        break;
      case Bound::kUnitOpen:
        if (x < 0.0 || x >= 1.0) rule = "must be in [0, 1)";
        break;
    }
    if (rule != nullptr) {
      Add(v, p, std::string(rule) + ", got " + FormatDouble(x));
      return false;
    }
    out = x;
    return true;
  }

  bool Integer(const MapView& m, std::string_view key, const std::string& path, int& out,
               int min_value) {
    const Field* f = m.Find(key);
    if (f == nullptr) return false;
    const std::string p = Join(path, key);
    const YAML::Node& v = f->value;
    int x = 0;
    bool ok = v.IsScalar() && v.Tag() != "!";
    if (ok) {
      const std::string& s = v.Scalar();
      const auto res = std::from_chars(s.data(), s.data() + s.size(), x);
      ok = res.ec == std::errc() && res.ptr == s.data() + s.size();
    }
    if (!ok) {
      Add(v, p, "expected an integer, got " + Describe(v));
      return false;
    }
    if (x < min_value) {
      Add(v, p, "must be >= " + std::to_string(min_value) + ", got " + std::to_string(x));
      return false;
    }
    out = x;
    return true;
  }

  bool Bool(const MapView& m, std::string_view key, const std::string& path, bool& out) {
    const Field* f = m.Find(key);
    if (f == nullptr) return false;
    const YAML::Node& v = f->value;
    bool ok = v.IsScalar() && v.Tag() != "!";
    bool x = false;
    if (ok) {
      try {
        x = v.as<bool>();
      } catch (const YAML::Exception&) {
        ok = false;
      }
    }
    if (!ok) {
      Add(v, Join(path, key), "expected true or false, got " + Describe(v));
      return false;
    }
    out = x;
    return true;
  }

  bool String(const MapView& m, std::string_view key, const std::string& path, std::string& out) {
    const Field* f = m.Find(key);
    if (f == nullptr) return false;
    if (!f->value.IsScalar()) {
      Add(f->value, Join(path, key), "expected a text, got " + Describe(f->value));
      return false;
    }
    out = f->value.Scalar();
    return true;
  }

  template <class E, std::size_t N>
  bool Enum(const MapView& m, std::string_view key, const std::string& path, E& out,
            const std::array<std::pair<std::string_view, E>, N>& names, std::string_view what) {
    std::string s;
    if (!String(m, key, path, s)) return false;
    for (const auto& [name, value] : names) {
      if (name == s) {
        out = value;
        return true;
      }
    }
    Add(m.Find(key)->value, Join(path, key),
        "unknown " + std::string(what) + " '" + s + "' (expected one of: " + NameList(names) + ")");
    return false;
  }

 private:
  std::string file_;
  std::vector<ProfileIssue> issues_;
};

/// Writes a profile's keys with yaml-cpp's emitter, in the units of the file (milliseconds for
/// `_ms` keys), each number in the shortest text that reads back to the same double.
struct ProfileWriter {
  YAML::Emitter& out;

  void Num(const char* key, double v) { out << YAML::Key << key << YAML::Value << FormatDouble(v); }
  void Ms(const char* key, double seconds) { Num(key, seconds * 1000.0); }
  void Flag(const char* key, bool v) { out << YAML::Key << key << YAML::Value << v; }
  void Name(const char* key, std::string_view v) {
    out << YAML::Key << key << YAML::Value << std::string(v);
  }
  template <class I>
  void Int(const char* key, I v) {
    out << YAML::Key << key << YAML::Value << v;
  }
  void Begin(const char* key) { out << YAML::Key << key << YAML::Value << YAML::BeginMap; }
  void End() { out << YAML::EndMap; }
};

/// The `medium:` and `mac:` blocks of a profile root (medium_profile.cpp), with the checks that
/// tie them to the modem and physics blocks.
void ParseMediumBlocks(Reader& r, const MapView& root, const std::string& path, LinkProfile& p);

/// Emits the two blocks, as keys of the profile map being written, so that ParseMediumBlocks
/// reads them back (nothing without a medium).
void EmitMediumBlocks(ProfileWriter& w, const LinkProfile& p);

}  // namespace auvsim::channel::detail
