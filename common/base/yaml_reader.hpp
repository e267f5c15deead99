// The one strict YAML reader of the project's files (scenarios, vehicles, link profiles, soak
// schedules and thresholds, hosts), and the number format its writers use.
//
// A file is read through a Ctx (its name, the shared issue list, where each key path is) and
// MapView (a mapping whose every key must be asked for: unknown keys are reported with a
// suggestion, duplicates with the line of the first). Typed readers report their own problems
// and return false; nothing throws while reading, so one load reports every problem at once,
// each with file, line, column and key path (ConfigIssue). The caller throws ConfigError.
//
// One wording per kind of problem: "expected a mapping, got ...", "missing required key 'k'",
// "unknown key 'k' (did you mean 'j'?); accepted here: a, b", "duplicate key (first given on
// line N)", "key 'k' does not apply to ...", "unknown value 'v'; expected one of: a, b", and
// bounds as "must be > 0, got -5" (the checks below).
#pragma once

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "common/base/config_issue.hpp"
#include "common/base/types.hpp"

namespace auvsim::yaml {

inline std::string Num(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  std::array<char, 64> buf{};
  const auto res = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  return std::string(buf.data(), res.ptr);
}

template <class V>
inline std::string NumList(const V& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (i > 0) s += ", ";
    s += Num(v(i));
  }
  return s + "]";
}

/// Items separated by ", ".
template <class Range>
inline std::string CommaList(const Range& items) {
  std::string out;
  for (const auto& item : items) {
    if (!out.empty()) out += ", ";
    out += item;
  }
  return out;
}

inline std::size_t EditDistance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0U : 1U)});
      diag = up;
    }
  }
  return row[b.size()];
}

// ---------------------------------------------------------------------------------------------
// Issue collection. One Ctx per file; several files may share one issue list.

inline int LineOf(const YAML::Mark& m) { return m.line >= 0 ? m.line + 1 : 0; }
inline int ColumnOf(const YAML::Mark& m) { return m.line >= 0 && m.column >= 0 ? m.column + 1 : 0; }

struct Ctx {
  std::string file;
  std::vector<ConfigIssue>* issues;
  std::map<std::string, YAML::Mark> marks;  // key path -> where its key (or item) is

  void Add(const YAML::Mark& m, const std::string& path, std::string message) const {
    issues->push_back(ConfigIssue{file, path, LineOf(m), ColumnOf(m), std::move(message)});
  }
  /// Where `path` (or the nearest enclosing key that was in the file) is.
  [[nodiscard]] YAML::Mark MarkOf(std::string path) const {
    while (true) {
      const auto it = marks.find(path);
      if (it != marks.end()) return it->second;
      const auto cut = path.find_last_of(".[");
      if (cut == std::string::npos) break;
      path.resize(cut);
    }
    const auto root = marks.find("");
    return root != marks.end() ? root->second : YAML::Mark::null_mark();
  }
  void AddAt(const std::string& path, std::string message) const {
    Add(MarkOf(path), path, std::move(message));
  }
};

inline std::string Join(const std::string& path, std::string_view key) {
  return path.empty() ? std::string(key) : path + "." + std::string(key);
}
inline std::string Index(const std::string& path, std::size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

inline std::string KindOf(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Null:
      return "nothing (null)";
    case YAML::NodeType::Scalar:
      return "the scalar '" + n.Scalar() + "'";
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a mapping";
    case YAML::NodeType::Undefined:
      break;
  }
  return "nothing";
}

/// A mapping being read: every key must be asked for (Get/Require) or it is reported as
/// unknown by Finish().
class MapView {
 public:
  MapView(Ctx& ctx, const YAML::Node& node, std::string path, std::vector<std::string> known)
      : ctx_(ctx), path_(std::move(path)), known_(std::move(known)), mark_(node.Mark()) {
    ctx_.marks.emplace(path_, mark_);
    if (!node.IsMap()) {
      ctx_.Add(mark_, path_, "expected a mapping, got " + KindOf(node));
      return;
    }
    valid_ = true;
    for (auto it = node.begin(); it != node.end(); ++it) {
      const YAML::Node key = it->first;
      if (!key.IsScalar()) {
        ctx_.Add(key.Mark(), path_, "a key must be a plain name, got " + KindOf(key));
        continue;
      }
      const std::string name = key.Scalar();
      bool duplicate = false;
      for (const auto& e : entries_) {
        if (e.key == name) {
          ctx_.Add(
              key.Mark(), Join(path_, name),
              "duplicate key (first given on line " + std::to_string(LineOf(e.key_mark)) + ")");
          duplicate = true;
        }
      }
      if (!duplicate) entries_.push_back(Entry{name, key.Mark(), it->second, false});
    }
  }

  [[nodiscard]] bool valid() const { return valid_; }
  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] const YAML::Mark& mark() const { return mark_; }
  [[nodiscard]] std::string Path(std::string_view key) const { return Join(path_, key); }
  [[nodiscard]] bool Has(std::string_view key) const {
    for (const auto& e : entries_) {
      if (e.key == key) return true;
    }
    return false;
  }

  /// The value of `key`, if present (records its mark under its path).
  std::optional<YAML::Node> Get(std::string_view key) {
    for (auto& e : entries_) {
      if (e.key == key) {
        e.used = true;
        if (e.value.IsNull()) {  // `key:` with nothing after it; a null's mark is unreliable
          ctx_.marks.emplace(Path(key), e.key_mark);
          ctx_.Add(e.key_mark, Path(key), "no value given");
          return std::nullopt;
        }
        ctx_.marks.emplace(Path(key), e.key_mark);
        return e.value;
      }
    }
    return std::nullopt;
  }
  /// The value of `key`; reports it missing (at the mapping's line) if absent.
  std::optional<YAML::Node> Require(std::string_view key, const std::string& why = "") {
    auto v = Get(key);
    if (!v && valid_ && !Has(key)) {
      ctx_.Add(ctx_.MarkOf(path_), Path(key),
               "missing required key '" + std::string(key) + "'" + why);
    }
    return v;
  }

  /// Replaces the list of accepted keys (used for suggestions in Finish).
  void SetKnown(std::vector<std::string> known) { known_ = std::move(known); }

  /// Reports each of `keys` that is present and was not asked for as not applying to `why`
  /// (e.g. "jitter model 'none'"): a key of the block that the chosen variant does not read.
  void NotApplicable(const std::vector<std::string>& keys, const std::string& why) {
    for (auto& e : entries_) {
      if (e.used || std::find(keys.begin(), keys.end(), e.key) == keys.end()) continue;
      e.used = true;
      ctx_.Add(e.key_mark, Path(e.key), "key '" + e.key + "' does not apply to " + why);
    }
  }

  /// Takes `keys` as asked for without reading them (they cannot be judged, e.g. under an
  /// unknown variant that was reported already).
  void Ignore(const std::vector<std::string>& keys) {
    for (auto& e : entries_) {
      if (std::find(keys.begin(), keys.end(), e.key) != keys.end()) e.used = true;
    }
  }

  /// Reports every key that was not asked for, with the nearest accepted key (if one is close)
  /// and the list of accepted keys.
  void Finish() {
    if (!valid_) return;
    for (const auto& e : entries_) {
      if (e.used) continue;
      std::string msg = "unknown key '" + e.key + "'";
      std::string best;
      std::size_t best_d = 3;
      for (const auto& k : known_) {
        const std::size_t d = EditDistance(e.key, k);
        if (d < best_d) {
          best_d = d;
          best = k;
        }
      }
      if (!best.empty()) msg += " (did you mean '" + best + "'?)";
      if (!known_.empty()) msg += "; accepted here: " + CommaList(known_);
      ctx_.Add(e.key_mark, Path(e.key), msg);
    }
  }

  Ctx& ctx() { return ctx_; }

 private:
  struct Entry {
    std::string key;
    YAML::Mark key_mark;
    YAML::Node value;
    bool used;
  };
  Ctx& ctx_;
  std::string path_;
  std::vector<std::string> known_;
  YAML::Mark mark_;
  std::vector<Entry> entries_;
  bool valid_ = false;
};

// ---------------------------------------------------------------------------------------------
// Typed scalar and vector readers. Each reports its own problems and returns false on failure.

inline bool ReadDouble(Ctx& ctx, const YAML::Node& n, const std::string& path, double* out) {
  if (!n.IsScalar()) {
    ctx.Add(n.Mark(), path, "expected a number, got " + KindOf(n));
    return false;
  }
  if (n.Tag() == "!") {  // a quoted scalar: a string, even if it spells a number
    ctx.Add(n.Mark(), path, "expected a number, got the quoted string '" + n.Scalar() + "'");
    return false;
  }
  double v = 0.0;
  if (!YAML::convert<double>::decode(n, v)) {
    ctx.Add(n.Mark(), path, "expected a number, got '" + n.Scalar() + "'");
    return false;
  }
  if (!std::isfinite(v)) {
    ctx.Add(n.Mark(), path, "must be a finite number, got '" + n.Scalar() + "'");
    return false;
  }
  *out = v;
  return true;
}

inline bool ReadInteger(Ctx& ctx, const YAML::Node& n, const std::string& path, long long* out) {
  if (!n.IsScalar() || n.Tag() == "!") {
    ctx.Add(n.Mark(), path,
            "expected an integer, got " +
                (n.IsScalar() ? "the quoted string '" + n.Scalar() + "'" : KindOf(n)));
    return false;
  }
  long long v = 0;
  if (!YAML::convert<long long>::decode(n, v)) {
    ctx.Add(n.Mark(), path, "expected an integer, got '" + n.Scalar() + "'");
    return false;
  }
  *out = v;
  return true;
}

inline bool ReadInt(Ctx& ctx, const YAML::Node& n, const std::string& path, int* out) {
  long long v = 0;
  if (!ReadInteger(ctx, n, path, &v)) return false;
  if (v < -1000000000LL || v > 1000000000LL) {
    ctx.Add(n.Mark(), path, "integer out of range: " + n.Scalar());
    return false;
  }
  *out = static_cast<int>(v);
  return true;
}

inline bool ReadUint64(Ctx& ctx, const YAML::Node& n, const std::string& path, std::uint64_t* out) {
  if (!n.IsScalar() || n.Tag() == "!") {
    ctx.Add(n.Mark(), path, "expected a non-negative integer, got " + KindOf(n));
    return false;
  }
  const std::string& s = n.Scalar();
  std::uint64_t v = 0;
  const auto res = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || res.ec != std::errc() || res.ptr != s.data() + s.size()) {
    ctx.Add(n.Mark(), path, "expected a non-negative integer (0 .. 2^64-1), got '" + s + "'");
    return false;
  }
  *out = v;
  return true;
}

inline bool ReadString(Ctx& ctx, const YAML::Node& n, const std::string& path, std::string* out) {
  if (!n.IsScalar()) {
    ctx.Add(n.Mark(), path, "expected a string, got " + KindOf(n));
    return false;
  }
  *out = n.Scalar();
  return true;
}

inline bool ReadBool(Ctx& ctx, const YAML::Node& n, const std::string& path, bool* out) {
  bool v = false;
  if (!n.IsScalar() || n.Tag() == "!" || !YAML::convert<bool>::decode(n, v)) {
    ctx.Add(n.Mark(), path,
            "expected true or false, got " + (n.IsScalar() ? "'" + n.Scalar() + "'" : KindOf(n)));
    return false;
  }
  *out = v;
  return true;
}

template <int N>
inline bool ReadVector(Ctx& ctx, const YAML::Node& n, const std::string& path,
                       Eigen::Matrix<double, N, 1>* out) {
  if (!n.IsSequence()) {
    ctx.Add(n.Mark(), path,
            "expected a list of " + std::to_string(N) + " numbers, got " + KindOf(n));
    return false;
  }
  if (n.size() != static_cast<std::size_t>(N)) {
    ctx.Add(n.Mark(), path,
            "expected " + std::to_string(N) + " numbers, got " + std::to_string(n.size()));
    return false;
  }
  Eigen::Matrix<double, N, 1> v;
  bool ok = true;
  for (std::size_t i = 0; i < n.size(); ++i) {
    double x = 0.0;
    if (ReadDouble(ctx, n[i], Index(path, i), &x)) {
      v(static_cast<Eigen::Index>(i)) = x;
    } else {
      ok = false;
    }
  }
  if (ok) *out = v;
  return ok;
}

inline bool ReadValue(Ctx& c, const YAML::Node& n, const std::string& p, double* o) {
  return ReadDouble(c, n, p, o);
}
inline bool ReadValue(Ctx& c, const YAML::Node& n, const std::string& p, int* o) {
  return ReadInt(c, n, p, o);
}
inline bool ReadValue(Ctx& c, const YAML::Node& n, const std::string& p, std::uint64_t* o) {
  return ReadUint64(c, n, p, o);
}
inline bool ReadValue(Ctx& c, const YAML::Node& n, const std::string& p, std::string* o) {
  return ReadString(c, n, p, o);
}
inline bool ReadValue(Ctx& c, const YAML::Node& n, const std::string& p, bool* o) {
  return ReadBool(c, n, p, o);
}
inline bool ReadValue(Ctx& c, const YAML::Node& n, const std::string& p, Vec3* o) {
  return ReadVector<3>(c, n, p, o);
}
inline bool ReadValue(Ctx& c, const YAML::Node& n, const std::string& p, Vec6* o) {
  return ReadVector<6>(c, n, p, o);
}

inline bool ReadValue(Ctx& ctx, const YAML::Node& n, const std::string& path, Mat36* out) {
  if (!n.IsSequence() || n.size() != 3) {
    ctx.Add(n.Mark(), path,
            "expected 3 rows of 6 numbers, got " +
                (n.IsSequence() ? std::to_string(n.size()) + " rows" : KindOf(n)));
    return false;
  }
  Mat36 h;
  bool ok = true;
  for (std::size_t r = 0; r < 3; ++r) {
    Vec6 row;
    if (ReadVector<6>(ctx, n[r], Index(path, r), &row)) {
      h.row(static_cast<Eigen::Index>(r)) = row.transpose();
    } else {
      ok = false;
    }
  }
  if (ok) *out = h;
  return ok;
}

/// A range check: returns an error message, or nothing when the value is fine.
template <class T>
using Check = std::function<std::optional<std::string>(const T&)>;

/// Reads the value `n` at `path` into `*out` and checks it (left unchanged if invalid).
template <class T>
inline bool ReadChecked(Ctx& ctx, const YAML::Node& n, const std::string& path, T* out,
                        const Check<T>& check = {}) {
  T v{};
  if (!ReadValue(ctx, n, path, &v)) return false;
  if (check) {
    if (auto err = check(v)) {
      ctx.Add(n.Mark(), path, *err);
      return false;
    }
  }
  *out = v;
  return true;
}

/// Reads `key` of `m` into `*out` (left unchanged if absent or invalid). Returns true when the
/// key was present and valid. `why` is appended to the message of a missing required key.
template <class T>
inline bool Field(MapView& m, std::string_view key, T* out, bool required,
                  const Check<T>& check = {}, const std::string& why = "") {
  const auto node = required ? m.Require(key, why) : m.Get(key);
  return node && ReadChecked(m.ctx(), *node, m.Path(key), out, check);
}

/// The list at `key` of `m`: nothing when absent (reported if `required`), or (reported) when it
/// is not a list, or an empty one and `non_empty`. `what` names the items: "expected a list of
/// <what>, got ...".
inline std::optional<YAML::Node> ListField(MapView& m, std::string_view key,
                                           const std::string& what, bool required = false,
                                           bool non_empty = false) {
  auto node = required ? m.Require(key) : m.Get(key);
  if (!node) return std::nullopt;
  if (!node->IsSequence() || (non_empty && node->size() == 0)) {
    m.ctx().Add(node->Mark(), m.Path(key),
                "expected a list of " + what + ", got " +
                    (node->IsSequence() ? "an empty list" : KindOf(*node)));
    return std::nullopt;
  }
  return node;
}

/// An enum's names as written in files, in the order they are listed in messages.
template <class E>
using NameTable = std::vector<std::pair<std::string, E>>;

/// The name of `value` in `table` (every value of an enum has one).
template <class E>
inline const std::string& NameOf(const NameTable<E>& table, E value) {
  for (const auto& entry : table) {
    if (entry.second == value) return entry.first;
  }
  return table.front().first;
}

/// Reads a string key that must be one of the names of `table`.
template <class E>
inline bool EnumField(MapView& m, std::string_view key, E* out, bool required,
                      const NameTable<E>& table) {
  std::string s;
  const auto node = required ? m.Require(key) : m.Get(key);
  if (!node) return false;
  if (!ReadString(m.ctx(), *node, m.Path(key), &s)) return false;
  for (const auto& [name, value] : table) {
    if (name == s) {
      *out = value;
      return true;
    }
  }
  std::vector<std::string> names;
  for (const auto& entry : table) names.push_back(entry.first);
  m.ctx().Add(node->Mark(), m.Path(key),
              "unknown value '" + s + "'; expected one of: " + CommaList(names));
  return false;
}

// The bounds: "must be <rule>, got <value>".
inline const Check<double> kPositive = [](const double& v) -> std::optional<std::string> {
  if (v > 0.0) return std::nullopt;
  return "must be > 0, got " + Num(v);
};
inline const Check<double> kNonNegative = [](const double& v) -> std::optional<std::string> {
  if (v >= 0.0) return std::nullopt;
  return "must be >= 0, got " + Num(v);
};
/// A probability: [0, 1].
inline const Check<double> kUnitClosed = [](const double& v) -> std::optional<std::string> {
  if (v >= 0.0 && v <= 1.0) return std::nullopt;
  return "must be in [0, 1], got " + Num(v);
};
/// A correlation coefficient that keeps a process stationary: [0, 1).
inline const Check<double> kUnitOpen = [](const double& v) -> std::optional<std::string> {
  if (v >= 0.0 && v < 1.0) return std::nullopt;
  return "must be in [0, 1), got " + Num(v);
};
/// A probability that must not be 0: (0, 1].
inline const Check<double> kUnitPositive = [](const double& v) -> std::optional<std::string> {
  if (v > 0.0 && v <= 1.0) return std::nullopt;
  return "must be in (0, 1], got " + Num(v);
};
inline const Check<Vec3> kAllPositive = [](const Vec3& v) -> std::optional<std::string> {
  if ((v.array() > 0.0).all()) return std::nullopt;
  return "every component must be > 0, got " + NumList(v);
};
/// An integer in [lo, hi].
inline Check<int> IntRange(int lo, int hi = 1000000000) {
  return [lo, hi](const int& v) -> std::optional<std::string> {
    if (v < lo) return "must be >= " + std::to_string(lo) + ", got " + std::to_string(v);
    if (v > hi) return "must be <= " + std::to_string(hi) + ", got " + std::to_string(v);
    return std::nullopt;
  };
}

// ---------------------------------------------------------------------------------------------
// Documents and files.

/// Parses `text` as one YAML document; reports syntax errors, empty or multi-document input.
inline std::optional<YAML::Node> LoadDocument(Ctx& ctx, const std::string& text) {
  std::vector<YAML::Node> docs;
  try {
    docs = YAML::LoadAll(text);
  } catch (const YAML::Exception& e) {
    ctx.Add(e.mark, "", "YAML syntax error: " + e.msg);
    return std::nullopt;
  } catch (const std::exception& e) {
    ctx.Add(YAML::Mark::null_mark(), "", std::string("cannot parse YAML: ") + e.what());
    return std::nullopt;
  }
  if (docs.empty() || (docs.size() == 1 && docs[0].IsNull())) {
    ctx.Add(YAML::Mark::null_mark(), "", "the file is empty (expected a mapping)");
    return std::nullopt;
  }
  if (docs.size() > 1) {
    ctx.Add(docs[1].Mark(), "",
            "the file holds " + std::to_string(docs.size()) + " YAML documents; expected one");
    return std::nullopt;
  }
  ctx.marks.emplace("", docs[0].Mark());
  return docs[0];
}

inline std::optional<std::string> ReadFile(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return std::nullopt;
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return std::nullopt;
  return ss.str();
}

// ---------------------------------------------------------------------------------------------
// Writing: numbers as the reader reads them back.

inline YAML::Emitter& EmitNum(YAML::Emitter& out, double v) { return out << Num(v); }

template <class V>
inline void EmitList(YAML::Emitter& out, const V& v) {
  out << YAML::Flow << YAML::BeginSeq;
  for (Eigen::Index i = 0; i < v.size(); ++i) out << Num(v(i));
  out << YAML::EndSeq;
}

inline void EmitKeyNum(YAML::Emitter& out, const char* key, double v) {
  out << YAML::Key << key << YAML::Value;
  EmitNum(out, v);
}
template <class V>
inline void EmitKeyList(YAML::Emitter& out, const char* key, const V& v) {
  out << YAML::Key << key << YAML::Value;
  EmitList(out, v);
}

/// Reads and parses `path` as one YAML document, reporting an unreadable file, syntax errors
/// and empty or multi-document input in `ctx`.
inline std::optional<YAML::Node> LoadFile(Ctx& ctx, const std::string& path) {
  const auto text = ReadFile(path);
  if (!text) {
    ctx.Add(YAML::Mark::null_mark(), "", "cannot read the file");
    return std::nullopt;
  }
  return LoadDocument(ctx, *text);
}

}  // namespace auvsim::yaml
