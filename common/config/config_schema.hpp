// The scenario schema's vocabulary (internal to the scenario loader). A block of a scenario
// file is a table of keys, each declared once: its YAML name, the member it sets (a lens), its
// type and file unit, its bound, whether it is required, a line of documentation, and, for
// blocks with variants (leader_trajectory's type), which variants read it. Its default is the
// struct's. One table drives
//   reading   (ReadKeys / ReadBlock: the accepted-key list is the table's, so an unknown key is
//              still reported with file, key path, line and a suggestion),
//   the dump  (WriteKeys: numbers in file units that read back exactly),
//   comparing (DiffKeys: two scenarios key by key, so a new key is compared automatically),
//   the docs  (DocKeys: the key table of docs/reference.md).
// The scenario's tables are in config_schema_blocks.cpp, config_schema.cpp and (the vehicle)
// config_schema_vehicle.cpp; this file holds only the machinery.
#pragma once

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/config/config_detail.hpp"
#include "common/model/scenario.hpp"

namespace auvsim::config_detail {

// ---------------------------------------------------------------------------------------------
// File units.

/// The member holds file * factor, or file / factor when `divide` (step_ms: the paper's step is
/// 10 / 1000, which is not the same double as 10 * 0.001).
struct Unit {
  double factor = 1.0;
  bool divide = false;
};
inline constexpr Unit kAsIs{};
inline constexpr Unit kDegrees{kDegToRad, false};
inline constexpr Unit kMillis{1000.0, true};

inline double ToSi(double file, Unit u) { return u.divide ? file / u.factor : file * u.factor; }

/// The file value that reads back to exactly `si`: the plain conversion may land a few ulps
/// away from one, so the neighbours are tried.
inline double ToFile(double si, Unit u) {
  const double file = u.divide ? si * u.factor : si / u.factor;
  if (!std::isfinite(file)) return file;
  double up = file;
  double down = file;
  for (int i = 0; i < 64; ++i) {
    if (ToSi(up, u) == si) return up;
    if (ToSi(down, u) == si) return down;
    up = std::nextafter(up, HUGE_VAL);
    down = std::nextafter(down, -HUGE_VAL);
  }
  return file;
}

template <int N>
Eigen::Matrix<double, N, 1> ToSi(Eigen::Matrix<double, N, 1> v, Unit u) {
  for (Eigen::Index i = 0; i < N; ++i) v(i) = ToSi(v(i), u);
  return v;
}
template <int N>
Eigen::Matrix<double, N, 1> ToFile(Eigen::Matrix<double, N, 1> v, Unit u) {
  for (Eigen::Index i = 0; i < N; ++i) v(i) = ToFile(v(i), u);
  return v;
}
// Values without a unit.
template <class T>
T ToSi(const T& v, Unit) {
  return v;
}
template <class T>
T ToFile(const T& v, Unit) {
  return v;
}

// ---------------------------------------------------------------------------------------------
// Values: how each type is written, shown and named in the docs.

inline void EmitValue(YAML::Emitter& out, double v) { EmitNum(out, v); }
inline void EmitValue(YAML::Emitter& out, int v) { out << v; }
inline void EmitValue(YAML::Emitter& out, std::uint64_t v) { out << std::to_string(v); }
inline void EmitValue(YAML::Emitter& out, const std::string& v) { out << v; }
template <int N>
void EmitValue(YAML::Emitter& out, const Eigen::Matrix<double, N, 1>& v) {
  EmitList(out, v);
}
inline void EmitValue(YAML::Emitter& out, const Mat36& h) {
  out << YAML::Flow << YAML::BeginSeq;
  for (Eigen::Index r = 0; r < 3; ++r) EmitList(out, h.row(r));
  out << YAML::EndSeq;
}

inline std::string Show(double v) { return Num(v); }
inline std::string Show(int v) { return std::to_string(v); }
inline std::string Show(std::uint64_t v) { return std::to_string(v); }
inline std::string Show(const std::string& v) { return v; }
template <int N>
std::string Show(const Eigen::Matrix<double, N, 1>& v) {
  return NumList(v);
}
inline std::string Show(const Mat36& h) {
  std::string s = "[";
  for (Eigen::Index r = 0; r < 3; ++r) s += (r > 0 ? ", " : "") + NumList(h.row(r));
  return s + "]";
}

template <class T>
const char* TypeName() {
  if constexpr (std::is_same_v<T, double>) return "number";
  if constexpr (std::is_same_v<T, int>) return "integer";
  if constexpr (std::is_same_v<T, std::uint64_t>) return "integer, 0 .. 2^64-1";
  if constexpr (std::is_same_v<T, std::string>) return "text";
  if constexpr (std::is_same_v<T, Vec3>) return "[x, y, z]";
  if constexpr (std::is_same_v<T, Vec6>) return "6 numbers";
  if constexpr (std::is_same_v<T, Mat36>) return "3 rows of 6 numbers";
  return "value";
}

/// A check and how the docs state it ("> 0").
template <class T>
struct Bound {
  Check<T> check;
  std::string text;
};
inline Bound<double> Positive() { return {kPositive, "> 0"}; }
inline Bound<double> NonNegative() { return {kNonNegative, ">= 0"}; }
inline Bound<double> Within(double lo, double hi) {
  return {OpenRange(lo, hi), "(" + Num(lo) + ", " + Num(hi) + "]"};
}
inline Bound<Vec3> EachPositive() { return {kAllPositive, "each > 0"}; }
template <class T>
Bound<T> Any() {
  return {};
}

// ---------------------------------------------------------------------------------------------
// Keys and blocks.

/// Where two scenarios differ: the key path (with list indices) and both values as the file
/// would hold them.
struct Difference {
  std::string path;
  std::string a;
  std::string b;
};
using Differences = std::vector<Difference>;

/// One row of the key table.
struct DocRow {
  std::string key;
  std::string type;
  std::string fallback;  // the default, "required", or what its absence means
  std::string doc;
};

/// What a key's reader may need beyond its own mapping.
struct ReadEnv {
  std::string base_dir;                // where the scenario's relative paths resolve
  Scenario* scenario = nullptr;        // the scenario being read (the blocks read so far)
  VehicleSpec controller;              // the top-level controller: every vehicle starts from it
  bool vehicle_refs_ok = false;        // every vehicle's id and leader could be read
  std::vector<VehicleSpec> checkable;  // those vehicles (for the formation check)
  std::vector<std::size_t> checkable_index;  // and their places in the list
};

inline constexpr unsigned kEvery = ~0U;

/// Member access: a member, or a member of a member.
template <class S, class T>
using Lens = std::function<T&(S&)>;
template <class S, class T>
Lens<S, T> M(T S::*m) {
  return [m](S& s) -> T& { return s.*m; };
}
template <class S, class A, class T>
Lens<S, T> M(A S::*a, T A::*m) {
  return [a, m](S& s) -> T& { return (s.*a).*m; };
}
/// A lens only names a member, so reading through it from a const struct is safe.
template <class S, class T>
const T& Get(const Lens<S, T>& lens, const S& s) {
  return lens(const_cast<S&>(s));  // NOLINT(cppcoreguidelines-pro-type-const-cast)
}

/// The default of a block's struct: what an absent key means.
template <class S>
const S& Default() {
  static const S d{};
  return d;
}
/// A vector's default is zero (Eigen leaves a default-constructed one uninitialised).
template <>
inline const Vec3& Default<Vec3>() {
  static const Vec3 d = Vec3::Zero();
  return d;
}

/// One key of a block of struct S.
template <class S>
struct Key {
  using Reader = std::function<bool(MapView& m, const Key& k, bool required, S& s, ReadEnv& env)>;
  std::string name;
  std::string type;      // for the docs
  std::string bound;     // for the docs ("> 0")
  std::string fallback;  // for the docs: what absence means, when not the struct's default
  std::string doc;
  unsigned applies = kEvery;  // the variants of the block that read it
  unsigned needed = 0;        // the variants that require it
  int pass = 0;               // read after the keys of pass 0 (it needs them)
  Reader read;                // true: present and valid
  std::function<void(YAML::Emitter&, const S&)> write;  // the value; empty: written elsewhere
  std::function<bool(const S&)> when;                   // written only when this holds
  std::function<void(const S& a, const S& b, const std::string& path, Differences&)> diff;
  std::function<void(const S&, const std::string& path, Differences&)> off_default;  // lists
  std::function<std::string(const S&)> show;                                         // leaves
  std::function<void(const std::string& path, std::vector<DocRow>&)> docs;  // nested keys' rows

  Key Required(unsigned variants = kEvery) && {
    needed = variants;
    return std::move(*this);
  }
  Key For(unsigned variants) && {
    applies = variants;
    return std::move(*this);
  }
  Key Fallback(std::string text) && {
    fallback = std::move(text);
    return std::move(*this);
  }
  Key Pass(int p) && {
    pass = p;
    return std::move(*this);
  }
  Key When(std::function<bool(const S&)> w) && {
    when = std::move(w);
    return std::move(*this);
  }
  /// Written only when off its default (a block or value whose absence is the default).
  Key OmitDefault() && {
    when = [d = diff](const S& s) {
      Differences out;
      d(s, Default<S>(), "", out);
      return !out.empty();
    };
    return std::move(*this);
  }
  Key Reads(Reader r) && {
    read = std::move(r);
    return std::move(*this);
  }
  Key TypeText(std::string text) && {
    type = std::move(text);
    return std::move(*this);
  }
};

/// A block: its keys in file order, the names of its variants (if any) and the variant bit of a
/// value, and the checks that tie its keys together (run after the block was read).
template <class S>
struct Block {
  using Checker = std::function<void(MapView& m, const std::vector<std::string>& got, const S& s,
                                     ReadEnv& env)>;
  std::vector<Key<S>> keys = {};
  std::vector<std::string> variants = {};
  std::function<unsigned(const S&)> variant_of = {};
  std::vector<Checker> checks = {};

  [[nodiscard]] std::vector<std::string> Names(unsigned bit = kEvery,
                                               std::vector<std::string> first = {}) const {
    for (const auto& k : keys) {
      if ((k.applies & bit) != 0) first.push_back(k.name);
    }
    return first;
  }
  [[nodiscard]] unsigned BitOf(const S& s) const { return variant_of ? variant_of(s) : kEvery; }
};

/// Reads the keys of `b` that apply to `bit` (of the variant `what`, e.g. "type 'line'") and
/// reports present keys of the others as not applying. Returns the keys read and found valid.
template <class S>
std::vector<std::string> ReadKeys(MapView& m, const Block<S>& b, S& s, ReadEnv& env,
                                  unsigned bit = kEvery, const std::string& what = "") {
  std::vector<std::string> got;
  std::vector<std::string> others;
  for (const int pass : {0, 1}) {
    for (const auto& k : b.keys) {
      if (k.pass != pass) continue;
      if ((k.applies & bit) == 0) {
        others.push_back(k.name);
      } else if (k.read(m, k, (k.needed & bit) != 0, s, env)) {
        got.push_back(k.name);
      }
    }
  }
  if (!others.empty()) m.NotApplicable(others, what);
  return got;
}

/// Reads the mapping at `key` of `parent` as the block `b`, then its checks. False when absent
/// or not a mapping.
template <class S>
bool ReadBlock(MapView& parent, const std::string& key, const Block<S>& b, S& s, ReadEnv& env,
               bool required) {
  const auto node = required ? parent.Require(key) : parent.Get(key);
  if (!node) return false;
  MapView m(parent.ctx(), *node, parent.Path(key), b.Names());
  if (!m.valid()) return false;
  const auto got = ReadKeys(m, b, s, env);
  m.Finish();
  for (const auto& check : b.checks) check(m, got, s, env);
  return true;
}

template <class S>
bool Differs(const Key<S>& k, const S& a, const S& b) {
  Differences out;
  k.diff(a, b, "", out);
  return !out.empty();
}

/// Writes the keys of `s` (those of its variant; with `base`, only those that differ from it).
template <class S>
void WriteKeys(YAML::Emitter& out, const Block<S>& b, const S& s, const S* base = nullptr) {
  const unsigned bit = b.BitOf(s);
  for (const auto& k : b.keys) {
    if ((k.applies & bit) == 0 || !k.write) continue;
    if (base != nullptr && !Differs(k, s, *base)) continue;
    if (k.when && !k.when(s)) continue;
    out << YAML::Key << k.name << YAML::Value;
    k.write(out, s);
  }
}

/// Every key where `a` and `b` differ (the keys of either's variant).
template <class S>
void DiffKeys(const Block<S>& b, const S& x, const S& y, const std::string& path,
              Differences& out) {
  const unsigned bits = b.BitOf(x) | b.BitOf(y);
  for (const auto& k : b.keys) {
    if ((k.applies & bits) != 0) k.diff(x, y, Join(path, k.name), out);
  }
}

/// Every key of `s` that is off its default (list entries against a default entry).
template <class S>
void OffDefaultKeys(const Block<S>& b, const S& s, const std::string& path, Differences& out) {
  const unsigned bit = b.BitOf(s);
  for (const auto& k : b.keys) {
    if ((k.applies & bit) == 0) continue;
    if (k.off_default) {
      k.off_default(s, Join(path, k.name), out);
    } else {
      k.diff(s, Default<S>(), Join(path, k.name), out);
    }
  }
}

/// "line, lawnmower": the variants of `bits`.
inline std::string VariantNames(const std::vector<std::string>& variants, unsigned bits) {
  std::vector<std::string> names;
  for (std::size_t i = 0; i < variants.size(); ++i) {
    if ((bits >> i) & 1U) names.push_back(variants[i]);
  }
  return yaml::CommaList(names);
}

template <class S>
void DocKeys(const Block<S>& b, const std::string& path, std::vector<DocRow>& rows) {
  for (const auto& k : b.keys) {
    DocRow r{Join(path, k.name), k.type, k.fallback, k.doc};
    if (!k.bound.empty()) r.type += ", " + k.bound;
    if (r.fallback.empty() && k.needed != 0) r.fallback = "required";
    if (r.fallback.empty()) {
      r.fallback = k.show ? "`" + k.show(Default<S>()) + "`" : "absent: its keys' defaults";
    }
    if (k.applies != kEvery) r.doc += " (type " + VariantNames(b.variants, k.applies) + ")";
    const std::string at = r.key;  // rows grows below
    rows.push_back(std::move(r));
    if (k.docs) k.docs(at, rows);
  }
}

// ---------------------------------------------------------------------------------------------
// Key builders.

/// A key whose reading, writing and comparing the caller supplies.
template <class S>
Key<S> Custom(std::string name, std::string type, std::string doc) {
  Key<S> k;
  k.name = std::move(name);
  k.type = std::move(type);
  k.doc = std::move(doc);
  return k;
}
/// Compares nothing: a key whose values are compared elsewhere, or not part of the run.
template <class S>
void NoDiff(const S&, const S&, const std::string&, Differences&) {}

/// A value of type T at `lens`, in file unit `unit`.
template <class S, class T>
Key<S> Value(std::string name, Lens<S, T> lens, Bound<T> bound, std::string doc,
             Unit unit = kAsIs) {
  Key<S> k;
  k.name = std::move(name);
  k.type = TypeName<T>();
  k.bound = bound.text;
  k.doc = std::move(doc);
  k.read = [lens, check = bound.check, unit](MapView& m, const Key<S>& key, bool required, S& s,
                                             ReadEnv&) {
    T file{};
    if (!Field<T>(m, key.name, &file, required, check)) return false;
    lens(s) = ToSi(file, unit);
    return true;
  };
  k.write = [lens, unit](YAML::Emitter& out, const S& s) {
    EmitValue(out, ToFile(Get(lens, s), unit));
  };
  k.show = [lens, unit](const S& s) { return Show(ToFile(Get(lens, s), unit)); };
  k.diff = [lens, show = k.show](const S& a, const S& b, const std::string& path,
                                 Differences& out) {
    if (!(Get(lens, a) == Get(lens, b))) out.push_back({path, show(a), show(b)});
  };
  return k;
}

/// A value that may be absent (absent: written as nothing).
template <class S, class T>
Key<S> Maybe(std::string name, Lens<S, std::optional<T>> lens, Bound<T> bound, std::string doc) {
  Key<S> k;
  k.name = std::move(name);
  k.type = TypeName<T>();
  k.bound = bound.text;
  k.doc = std::move(doc);
  k.read = [lens, check = bound.check](MapView& m, const Key<S>& key, bool required, S& s,
                                       ReadEnv&) {
    T v{};
    if (!Field<T>(m, key.name, &v, required, check)) return false;
    lens(s) = v;
    return true;
  };
  k.write = [lens](YAML::Emitter& out, const S& s) { EmitValue(out, *Get(lens, s)); };
  k.when = [lens](const S& s) { return Get(lens, s).has_value(); };
  k.show = [lens](const S& s) {
    const auto& v = Get(lens, s);
    return v ? Show(*v) : std::string("absent");
  };
  k.diff = [lens, show = k.show](const S& a, const S& b, const std::string& path,
                                 Differences& out) {
    if (Get(lens, a) != Get(lens, b)) out.push_back({path, show(a), show(b)});
  };
  return k;
}

/// One of the names of `table`.
template <class S, class E>
Key<S> Choice(std::string name, Lens<S, E> lens, const NameTable<E>& table, std::string doc) {
  Key<S> k;
  k.name = std::move(name);
  std::vector<std::string> names;
  for (const auto& entry : table) names.push_back("`" + entry.first + "`");
  k.type = yaml::CommaList(names);
  k.doc = std::move(doc);
  k.read = [lens, &table](MapView& m, const Key<S>& key, bool required, S& s, ReadEnv&) {
    return EnumField(m, key.name, &lens(s), required, table);
  };
  k.write = [lens, &table](YAML::Emitter& out, const S& s) { out << NameOf(table, Get(lens, s)); };
  k.show = [lens, &table](const S& s) { return NameOf(table, Get(lens, s)); };
  k.diff = [lens, show = k.show](const S& a, const S& b, const std::string& path,
                                 Differences& out) {
    if (Get(lens, a) != Get(lens, b)) out.push_back({path, show(a), show(b)});
  };
  return k;
}

/// A nested mapping read as the block `block()` over the member at `lens`.
template <class S, class T>
Key<S> Sub(std::string name, Lens<S, T> lens, const Block<T>& (*block)(), std::string doc) {
  Key<S> k;
  k.name = std::move(name);
  k.type = "mapping";
  k.doc = std::move(doc);
  k.read = [lens, block](MapView& m, const Key<S>& key, bool required, S& s, ReadEnv& env) {
    return ReadBlock(m, key.name, block(), lens(s), env, required);
  };
  k.write = [lens, block](YAML::Emitter& out, const S& s) {
    out << YAML::BeginMap;
    WriteKeys(out, block(), Get(lens, s));
    out << YAML::EndMap;
  };
  k.diff = [lens, block](const S& a, const S& b, const std::string& path, Differences& out) {
    DiffKeys(block(), Get(lens, a), Get(lens, b), path, out);
  };
  k.off_default = [lens, block](const S& s, const std::string& path, Differences& out) {
    OffDefaultKeys(block(), Get(lens, s), path, out);
  };
  k.docs = [block](const std::string& path, std::vector<DocRow>& rows) {
    DocKeys(block(), path, rows);
  };
  return k;
}

/// A list of mappings, each read as the block `block()`.
template <class S, class T>
Key<S> List(std::string name, Lens<S, std::vector<T>> lens, const Block<T>& (*block)(),
            std::string doc) {
  Key<S> k;
  k.name = std::move(name);
  k.type = "list of mappings";
  k.doc = std::move(doc);
  k.write = [lens, block](YAML::Emitter& out, const S& s) {
    out << YAML::BeginSeq;
    for (const auto& e : Get(lens, s)) {
      out << YAML::BeginMap;
      WriteKeys(out, block(), e);
      out << YAML::EndMap;
    }
    out << YAML::EndSeq;
  };
  k.diff = [lens, block](const S& a, const S& b, const std::string& path, Differences& out) {
    const auto &x = Get(lens, a), &y = Get(lens, b);
    if (x.size() != y.size()) {
      out.push_back({path, std::to_string(x.size()) + " entries", std::to_string(y.size())});
      return;
    }
    for (std::size_t i = 0; i < x.size(); ++i) DiffKeys(block(), x[i], y[i], Index(path, i), out);
  };
  k.off_default = [lens, block](const S& s, const std::string& path, Differences& out) {
    const auto& list = Get(lens, s);
    for (std::size_t i = 0; i < list.size(); ++i)
      OffDefaultKeys(block(), list[i], Index(path, i), out);
  };
  k.docs = [block](const std::string& path, std::vector<DocRow>& rows) {
    DocKeys(block(), path + "[]", rows);
  };
  return k;
}

// ---------------------------------------------------------------------------------------------
// The scenario's blocks (config_schema.cpp) and what they call elsewhere.

const Block<Scenario>& ScenarioBlock();       // the top level
const Block<VehicleSpec>& ControllerBlock();  // `controller:` and each vehicle's own
const Block<TrajectorySpec>& TrajectoryBlock();
const Block<CommunicationSpec>& CommunicationBlock();
const Block<MetricsSpec>& MetricsBlock();
const Block<ActuatorSpec>& ActuatorsBlock();
const Block<CurrentSpec>& CurrentBlock();
const Block<NavigationSpec>& NavigationBlock();
/// Reads `leader_trajectory:`, whose type chooses the keys that apply.
bool ReadTrajectory(MapView& parent, const Key<Scenario>& k, bool required, Scenario& s,
                    ReadEnv& env);

/// Reads `vehicle_file` (relative to `base_dir`) or the inline `vehicle` of `m`: exactly one.
void ReadVehicleSource(MapView& m, const std::string& base_dir, Scenario* s);
/// The top level's cross-key checks: rates and duration against the step, the transient
/// against the duration, the autopilot's vehicle and mission, the formation (config.cpp).
void CheckScenario(MapView& m, const std::vector<std::string>& got, const Scenario& s,
                   ReadEnv& env);
/// The vehicle (config_schema_vehicle.cpp): a vehicle file's keys, which the inline `vehicle:`
/// shares (ReadVehicle reads either).
const Block<VehicleParams>& VehicleBlock();

}  // namespace auvsim::config_detail
