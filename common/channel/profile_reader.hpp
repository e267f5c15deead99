// The profile vocabulary over the one strict reader (common/base/yaml_reader.hpp), shared by
// link_profile.cpp and medium_profile.cpp. Internal to common/channel.
//
// A block of a profile is a table of rows, one per key: the key, the struct member, its bound
// and its unit scale (file `_ms` -> member seconds, `_bytes` -> bits), and which variants of the
// block (jitter model, loss model, medium mode, MAC type) read it or require it. One table reads
// the block (ReadRows: every problem collected, keys of another variant reported as not
// applying) and writes it (WriteRows: yaml-cpp's emitter, numbers as yaml::Num), so a new field
// is its struct member and one row.
#pragma once

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/base/yaml_reader.hpp"
#include "common/channel/link_profile.hpp"

namespace auvsim::channel::detail {

using yaml::Check;
using yaml::Ctx;
using yaml::IntRange;
using yaml::kNonNegative;
using yaml::kPositive;
using yaml::kUnitClosed;
using yaml::kUnitOpen;
using yaml::MapView;
using yaml::NameOf;
using yaml::NameTable;
using yaml::Num;

/// Variants of a block as a bit set: Of(JitterModel::kUniform, JitterModel::kNormal).
template <class... E>
constexpr unsigned Of(E... variants) {
  return ((1U << static_cast<unsigned>(variants)) | ...);
}
inline constexpr unsigned kEvery = ~0U;

/// One key of a block of struct S.
template <class S>
struct Row {
  std::string key;
  /// Reads the key into `s`; `why` follows "missing required key 'k'" when it is required.
  std::function<bool(MapView& m, const std::string& key, bool required, const std::string& why,
                     S& s)>
      read;
  /// Writes `key: value` (nothing when `skip_zero` and the member is 0 or empty).
  std::function<void(YAML::Emitter& out, const std::string& key, const S& s, bool skip_zero)> write;
  unsigned applies = kEvery;  // the variants that read the key
  unsigned required = 0;      // the variants that require it
  bool skip_zero = false;     // 0 means "not set" (written only when set)

  /// Read only by these variants (the others report it as not applying).
  Row For(unsigned variants) && {
    applies = variants;
    return std::move(*this);
  }
  /// Required by these variants (all of them: Needed(kEvery)).
  Row Needed(unsigned variants = kEvery) && {
    required = variants;
    return std::move(*this);
  }
  /// Not written while 0 (a member whose 0 means "derive it", which the bound rejects).
  Row SkipZero() && {
    skip_zero = true;
    return std::move(*this);
  }
};

/// A number; the file holds member * scale (1000 for `_ms` keys of a member in seconds).
template <class S>
Row<S> Number(std::string key, double S::*member, Check<double> check = {}, double scale = 1.0) {
  Row<S> r;
  r.key = std::move(key);
  r.read = [=](MapView& m, const std::string& k, bool req, const std::string& why, S& s) {
    double x = 0.0;
    if (!yaml::Field<double>(m, k, &x, req, check, why)) return false;
    s.*member = scale == 1.0 ? x : x / scale;
    return true;
  };
  r.write = [=](YAML::Emitter& out, const std::string& k, const S& s, bool skip_zero) {
    if (!skip_zero || s.*member != 0.0) yaml::EmitKeyNum(out, k.c_str(), s.*member * scale);
  };
  return r;
}

/// A `_ms` key of a member in seconds.
template <class S>
Row<S> Millis(std::string key, double S::*member, Check<double> check = {}) {
  return Number(std::move(key), member, std::move(check), 1000.0);
}

/// An integer; the file holds member / scale (8 for a `_bytes` key of a member in bits).
template <class S>
Row<S> Integer(std::string key, int S::*member, Check<int> check, int scale = 1) {
  Row<S> r;
  r.key = std::move(key);
  r.read = [=](MapView& m, const std::string& k, bool req, const std::string& why, S& s) {
    int x = 0;
    if (!yaml::Field<int>(m, k, &x, req, check, why)) return false;
    s.*member = x * scale;
    return true;
  };
  r.write = [=](YAML::Emitter& out, const std::string& k, const S& s, bool skip_zero) {
    if (!skip_zero || s.*member != 0) out << YAML::Key << k << YAML::Value << s.*member / scale;
  };
  return r;
}

template <class S>
Row<S> Flag(std::string key, bool S::*member) {
  Row<S> r;
  r.key = std::move(key);
  r.read = [=](MapView& m, const std::string& k, bool req, const std::string& why, S& s) {
    return yaml::Field<bool>(m, k, &(s.*member), req, {}, why);
  };
  r.write = [=](YAML::Emitter& out, const std::string& k, const S& s, bool) {
    out << YAML::Key << k << YAML::Value << s.*member;
  };
  return r;
}

/// Free text, written double-quoted.
template <class S>
Row<S> Text(std::string key, std::string S::*member, Check<std::string> check = {}) {
  Row<S> r;
  r.key = std::move(key);
  r.read = [=](MapView& m, const std::string& k, bool req, const std::string& why, S& s) {
    return yaml::Field<std::string>(m, k, &(s.*member), req, check, why);
  };
  r.write = [=](YAML::Emitter& out, const std::string& k, const S& s, bool skip_zero) {
    if (skip_zero && (s.*member).empty()) return;
    out << YAML::Key << k << YAML::Value << YAML::DoubleQuoted << s.*member;
  };
  return r;
}

/// One of the names of `table`.
template <class S, class E>
Row<S> Choice(std::string key, E S::*member, const NameTable<E>& table) {
  Row<S> r;
  r.key = std::move(key);
  r.read = [member, &table](MapView& m, const std::string& k, bool req, const std::string&, S& s) {
    return yaml::EnumField(m, k, &(s.*member), req, table);
  };
  r.write = [member, &table](YAML::Emitter& out, const std::string& k, const S& s, bool) {
    out << YAML::Key << k << YAML::Value << NameOf(table, s.*member);
  };
  return r;
}

template <class S>
using Rows = std::vector<Row<S>>;

/// The keys of `rows` after `first` (the block's other keys): what a block accepts.
template <class S>
std::vector<std::string> KeysOf(const Rows<S>& rows, std::vector<std::string> first = {}) {
  for (const auto& r : rows) first.push_back(r.key);
  return first;
}

/// The keys a ReadRows read and found valid (for the checks that tie keys together).
struct Got {
  std::vector<std::string> keys;
  [[nodiscard]] bool operator()(const std::string& key) const {
    return std::find(keys.begin(), keys.end(), key) != keys.end();
  }
};

/// Reads the rows that apply to `variant` (of the block `what`, e.g. "jitter model 'uniform'";
/// empty: a block without variants) and reports present keys of the others as not applying.
template <class S>
Got ReadRows(MapView& m, const Rows<S>& rows, S& s, unsigned variant = 0,
             const std::string& what = "") {
  const unsigned bit = 1U << variant;
  const std::string why = what.empty() ? "" : " for " + what;
  Got got;
  std::vector<std::string> others;
  for (const auto& r : rows) {
    if ((r.applies & bit) == 0) {
      others.push_back(r.key);
    } else if (r.read(m, r.key, (r.required & bit) != 0, why, s)) {
      got.keys.push_back(r.key);
    }
  }
  if (!others.empty()) m.NotApplicable(others, what);
  return got;
}

/// The key that chooses a block's variant (`model`, `type`, `mode`) and what messages call it.
template <class S, class E>
struct Variant {
  const char* key;
  E S::*member;
  const NameTable<E>& names;
  const char* kind;  // e.g. "jitter model": "... for jitter model 'uniform'"

  [[nodiscard]] std::string What(const S& s) const {
    return std::string(kind) + " '" + NameOf(names, s.*member) + "'";
  }
};

/// Reads the variant (required), then the rows it reads. An unknown variant leaves the rows
/// unjudged (only keys of no row are reported, by Finish): nullopt.
template <class S, class E>
std::optional<Got> ReadVariant(MapView& m, const Variant<S, E>& v, const Rows<S>& rows, S& s) {
  if (!yaml::EnumField(m, v.key, &(s.*v.member), true, v.names)) {
    m.Ignore(KeysOf(rows));
    return std::nullopt;
  }
  return ReadRows(m, rows, s, static_cast<unsigned>(s.*v.member), v.What(s));
}

/// Writes the rows that apply to `variant`, in table order.
template <class S>
void WriteRows(YAML::Emitter& out, const Rows<S>& rows, const S& s, unsigned variant = 0) {
  for (const auto& r : rows) {
    if ((r.applies & (1U << variant)) != 0) r.write(out, r.key, s, r.skip_zero);
  }
}

/// Writes `key:` and the rows of `s` as a block map.
template <class S>
void WriteBlock(YAML::Emitter& out, const char* key, const Rows<S>& rows, const S& s) {
  out << YAML::Key << key << YAML::Value << YAML::BeginMap;
  WriteRows(out, rows, s);
  out << YAML::EndMap;
}

/// Writes `key:` as a block map: the variant, then the rows it reads.
template <class S, class E>
void WriteVariantBlock(YAML::Emitter& out, const char* key, const Variant<S, E>& v,
                       const Rows<S>& rows, const S& s) {
  out << YAML::Key << key << YAML::Value << YAML::BeginMap;
  out << YAML::Key << v.key << YAML::Value << NameOf(v.names, s.*v.member);
  WriteRows(out, rows, s, static_cast<unsigned>(s.*v.member));
  out << YAML::EndMap;
}

/// The mapping `key` of `parent` (absent, or not a mapping: nothing, the latter reported),
/// accepting `keys`.
inline std::optional<MapView> Block(MapView& parent, const char* key,
                                    std::vector<std::string> keys) {
  const auto node = parent.Get(key);
  if (!node) return std::nullopt;
  MapView m(parent.ctx(), *node, parent.Path(key), std::move(keys));
  if (!m.valid()) return std::nullopt;
  return m;
}

/// The `medium:` and `mac:` blocks of a profile root (medium_profile.cpp), with the checks that
/// tie them to the modem and physics blocks.
void ReadMediumBlocks(MapView& root, LinkProfile& p);

/// Emits the two blocks, as keys of the profile map being written, so that ReadMediumBlocks
/// reads them back (nothing without a medium).
void WriteMediumBlocks(YAML::Emitter& out, const LinkProfile& p);

}  // namespace auvsim::channel::detail
